// The integrators: invariants of the free system, the energy balance with inputs, the
// manifold constraints over long runs, the measured order of convergence, and
// agreement between the two methods.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "multilift/model/actuation.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

double constraint_violation(const State& x) {
  double worst = 0.0;
  for (std::size_t i = 0; i < x.n(); ++i) {
    worst = std::max({worst, std::abs(x.q(i).norm() - 1.0), std::abs(x.q(i).dot(x.omega(i))),
                      orthogonality_error(x.R(i))});
  }
  return worst;
}

}  // namespace

// Every method of the registry, so that a new one is tested without being listed here.
class BothMethods : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Integrators, BothMethods, ::testing::ValuesIn(integrator_names()),
                         [](const auto& info) { return info.param; });

TEST_P(BothMethods, FreeSystemConservesInternalEnergyAndAngularMomentum) {
  // No inputs: the system falls freely, and in the centre-of-mass frame it is an
  // isolated multibody system. n = 4, links and bodies spinning (|ω| up to ~3 rad/s,
  // |Ω| up to ~5 rad/s), 10 s at h = 1e-3. A 4th-order method drifts by about
  // (|ω|h)⁴·|ω|T ≈ 1e-10 here; the bound is 1e-9 relative.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  const State x0 = spinning_state(n);
  ConstantLoop zero(model, Inputs(n));
  const double h = 1e-3;
  const State x = integrate(model, x0, zero.field, GetParam(), h, 10000);
  const double T0 = internal_kinetic_energy(model, x0), T1 = internal_kinetic_energy(model, x);
  EXPECT_LT(std::abs(T1 - T0) / T0, 1e-9) << "T0 = " << T0 << ", T1 = " << T1;
  const Vec3 H0 = angular_momentum_about_com(model, x0), H1 = angular_momentum_about_com(model, x);
  EXPECT_LT((H1 - H0).norm() / H0.norm(), 1e-9);
  // The centre of mass falls on the parabola of uniform gravity.
  const double t = 10.0;
  const Vec3 r_cm = centre_of_mass(model, x0) + centre_of_mass_velocity(model, x0) * t +
                    0.5 * model.g() * t * t * e3;
  EXPECT_LT((centre_of_mass(model, x) - r_cm).norm(), 1e-9 * r_cm.norm());
  // Total energy, on the scale of the energy exchanged with gravity.
  const double E0 = energy(model, x0).total(), E1 = energy(model, x).total();
  EXPECT_LT(std::abs(E1 - E0), 1e-9 * (energy(model, x).kinetic));
}

TEST_P(BothMethods, EnergyChangeEqualsWorkOfTheInputs) {
  // Constant thrusts, moments and external forces: E(T) - E(0) = ∫ P dt. The integral
  // is taken by composite Simpson over the step points (error O(h⁴)), 2 s at 1e-3.
  const std::size_t n = 3;
  const Model model = heterogeneous_model(n);
  const Busy b = busy_inputs(model);
  ConstantLoop src(model, b);
  auto integ = make_integrator(GetParam(), model.space_ptr());
  State x = spinning_state(n);
  const double h = 1e-3;
  const std::size_t N = 2000;
  std::vector<double> P(N + 1);
  const double E0 = energy(model, x).total();
  double scale = 0.0;
  for (std::size_t k = 0; k <= N; ++k) {
    P[k] = input_power(model, x, b.u, b.F);
    scale += std::abs(P[k]) * h;
    if (k < N) integ->step(static_cast<double>(k) * h, h, x, src.field);
  }
  double W = P[0] + P[N];
  for (std::size_t k = 1; k < N; ++k) W += (k % 2 ? 4.0 : 2.0) * P[k];
  W *= h / 3.0;
  const double dE = energy(model, x).total() - E0;
  EXPECT_GT(std::abs(dE), 1.0);  // the inputs really do work
  EXPECT_NEAR(dE, W, 1e-9 * scale) << "work " << W << " J";
}

TEST(Rkmk4, StaysOnTheManifoldForAMillionSteps) {
  // |q_i| = 1, q_i·ω_i = 0 and R_iᵀR_i = I hold by the group action; only rounding
  // accumulates, as a random walk of ~1e-16 per step: ~1e-13 after 1e6 steps.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  State x = spinning_state(n);
  ConstantLoop zero(model, Inputs(n));
  auto integ = make_integrator("rkmk4", model.space_ptr());
  const double h = 1e-3;
  for (std::size_t k = 0; k < 1000000; ++k)
    integ->step(static_cast<double>(k) * h, h, x, zero.field);
  EXPECT_LT(constraint_violation(x), 1e-12);
  for (std::size_t i = 0; i < n; ++i) EXPECT_GT(x.R(i).determinant(), 0.0);
}

TEST(Rk4, ProjectionKeepsTheConstraints) {
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  ConstantLoop zero(model, Inputs(n));
  const State x = integrate(model, spinning_state(n), zero.field, "rk4", 1e-3, 10000);
  EXPECT_LT(constraint_violation(x), 1e-14);
}

TEST_P(BothMethods, KeepsTheConstraints) {
  // By the group action or by projection, every method stays on the manifold to
  // rounding: 1e4 steps of ~1e-16 each stay far below 1e-12.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  ConstantLoop zero(model, Inputs(n));
  const State x = integrate(model, spinning_state(n), zero.field, GetParam(), 1e-3, 10000);
  EXPECT_LT(constraint_violation(x), 1e-12);
}

// Halving h from each of `steps` (runs over 1 s) must divide the error by 2^(p ± 0.2),
// p the order the registry states. The error is measured against a run 16 times finer
// than the finest, whose own error is 16^p ≥ 6.5e4 times smaller for p = 4 and so does
// not bias the estimate.
static void expect_order(const std::string& method, std::size_t n,
                         std::initializer_list<std::size_t> steps) {
  int p = 0;
  for (const IntegratorType& t : integrator_types())
    if (method == t.name) p = t.order;
  const Model model = heterogeneous_model(n);
  ConstantLoop src(model, busy_inputs(model));
  const State x0 = spinning_state(n, 0.5);
  const auto run = [&](std::size_t N) {
    return integrate(model, x0, src.field, method, 1.0 / N, N);
  };
  const State ref = run(16 * *std::max_element(steps.begin(), steps.end()));
  std::vector<double> err;
  for (std::size_t N : steps) err.push_back(distance(run(N), ref));
  for (std::size_t k = 0; k + 1 < err.size(); ++k) {
    const double order = std::log2(err[k] / err[k + 1]);
    EXPECT_GT(order, p - 0.2) << method << ", n = " << n << ", errors " << err[k] << " -> "
                              << err[k + 1];
    EXPECT_LT(order, p + 0.2) << method << ", n = " << n << ", errors " << err[k] << " -> "
                              << err[k + 1];
  }
}

TEST_P(BothMethods, ConvergesWithItsOrder) {
  // Smooth cases with every coupling active: thrusts, moments and external forces,
  // spinning links and tumbling bodies, heterogeneous vehicles. With n = 3 the links
  // exchange energy quickly (errors of order 1 at h = 0.1), so its asymptotic range
  // starts at smaller steps than for a single vehicle.
  expect_order(GetParam(), 1, {20, 40, 80, 160});
  expect_order(GetParam(), 3, {160, 320, 640});
}

TEST_P(BothMethods, ConvergesWithItsOrderWithRotorStates) {
  // The same measurement on a space with more factors: two of three vehicles have
  // lagged rotors (R⁴ each, τ = 0.05 s), starting at zero thrust so that the lag is
  // active throughout. The busy inputs stay inside the rotors' limits, so the field
  // is smooth and the order must be that of the method.
  ModelParameters p = heterogeneous_model(3).parameters();
  RotorParameters r;
  r.thrust_max = 6.0;
  r.time_constant = 0.05;
  p.vehicles[0].rotors = r;
  r.time_constant = 0.08;
  p.vehicles[2].rotors = r;
  const Model model(p);
  ASSERT_EQ(model.space().coordinates(), StateSpace::standard(3)->coordinates() + 8);
  ConstantLoop src(model, busy_inputs(model));
  State x0(model.space_ptr());
  const State spin = spinning_state(3, 0.5);
  std::copy(spin.data(), spin.data() + spin.space().coordinates(), x0.data());
  const auto run = [&](std::size_t N) {
    return integrate(model, x0, src.field, GetParam(), 1.0 / N, N);
  };
  const auto coordinate_distance = [](const State& a, const State& b) {
    double d = 0.0;
    for (std::size_t k = 0; k < a.space().coordinates(); ++k)
      d += std::abs(a.data()[k] - b.data()[k]);
    return d;
  };
  int order = 0;
  for (const IntegratorType& t : integrator_types())
    if (GetParam() == t.name) order = t.order;
  const State ref = run(16 * 640);
  std::vector<double> err;
  for (std::size_t N : {160, 320, 640}) err.push_back(coordinate_distance(run(N), ref));
  for (std::size_t k = 0; k + 1 < err.size(); ++k) {
    EXPECT_GT(std::log2(err[k] / err[k + 1]), order - 0.2) << err[k] << " -> " << err[k + 1];
    EXPECT_LT(std::log2(err[k] / err[k + 1]), order + 0.2) << err[k] << " -> " << err[k + 1];
  }
  // The rotors' thrusts are those of the exact solution of their linear lag.
  const State x = run(640);
  const Vec4 Tc = model.rotors(0)
                      ->mix(busy_inputs(model).u.vehicles[0].f, busy_inputs(model).u.vehicles[0].M)
                      .T;
  EXPECT_LT((rotor_thrusts(model, x, 0) - Tc * (1.0 - std::exp(-1.0 / 0.05))).norm(), 1e-9);
}

TEST_P(BothMethods, AgreesWithRkmk4AtASmallStep) {
  // Both are 4th order with error constants of order one: at h = 1e-4 over 1 s each
  // is within ~1e-13 of the exact flow, so they must agree to 1e-10.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  ConstantLoop src(model, busy_inputs(model));
  const State x0 = spinning_state(n);
  const State a = integrate(model, x0, src.field, "rkmk4", 1e-4, 10000);
  const State b = integrate(model, x0, src.field, GetParam(), 1e-4, 10000);
  EXPECT_LT(distance(a, b), 1e-10);
}

TEST(Integrators, UnknownNameIsRejected) {
  const Model model = heterogeneous_model(1);
  EXPECT_THROW(make_integrator("euler", model.space_ptr()), std::invalid_argument);
  EXPECT_EQ(integrator_names().front(), "rkmk4");
}

TEST(Integrators, AStateOfAnotherSpaceIsRejected) {
  const Model model = heterogeneous_model(2);
  ConstantLoop zero(model, Inputs(2));
  for (const IntegratorType& t : integrator_types()) {
    auto integ = t.make(model.space_ptr());
    State other(3);
    EXPECT_THROW(integ->step(0.0, 1e-3, other, zero.field), std::invalid_argument) << t.name;
  }
}

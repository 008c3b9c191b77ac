// The integrators: invariants of the free system, the energy balance with inputs, the
// manifold constraints over long runs, the measured order of convergence, and
// agreement between the methods. Every check runs for every method of the registry and
// every bound on a truncation error follows the order p the registry states for the
// method (integrator_types()), so a method of any order is tested without a change
// here: a 1st-order Lie–Euler method, registered in this binary only, runs through
// the same checks as the 4th-order ones of the library.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

#include "multilift/model/actuation.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

// Lie–Euler: every factor moves by its group action along the field frozen at the start
// of the step, x1 = exp(h ξ(x0))·x0 (docs/model.md §7 for the algebra elements). Order 1,
// and on the manifold by construction like rkmk4.
class LieEuler final : public Integrator {
 public:
  explicit LieEuler(std::shared_ptr<const StateSpace> space)
      : space_(std::move(space)), x0_(space_), xi_(space_->algebra()) {}

  std::string name() const override { return "lie_euler"; }

  void step(double t, double h, State& x, VectorField& field) override {
    if (x.space().coordinates() != space_->coordinates() ||
        x.space().blocks().size() != space_->blocks().size())
      throw std::invalid_argument("the state is not of the space the integrator was made for");
    x0_ = x;
    field.evaluate(t, x0_, xi_.data());
    for (const FactorBlock& b : space_->blocks())
      if (b.factor->completes_algebra())
        b.factor->complete_algebra(b.count, x0_.data() + b.x, xi_.data() + b.a);
    for (double& v : xi_) v *= h;
    for (const FactorBlock& b : space_->blocks())
      b.factor->act(b.count, xi_.data() + b.a, x0_.data() + b.x, x.data() + b.x);
  }

 private:
  std::shared_ptr<const StateSpace> space_;
  State x0_;
  std::vector<double> xi_;
};

// Registered before the tests are listed (gtest evaluates the parameters of the suites
// below in InitGoogleTest, after static initialisation).
const bool lie_euler_registered = [] {
  register_integrator({"lie_euler",
                       "Lie-Euler (tests only): every factor moves by exp(h xi(x_n)), order 1", 1,
                       [](std::shared_ptr<const StateSpace> space) -> std::unique_ptr<Integrator> {
                         return std::make_unique<LieEuler>(std::move(space));
                       }});
  return true;
}();

int order_of(const std::string& method) {
  for (const IntegratorType& t : integrator_types())
    if (method == t.name) return t.order;
  ADD_FAILURE() << "no integrator " << method;
  return 0;
}

// The truncation error of a method of order p, relative to the scale of what is
// measured: (λh)^p, λh the angle the fastest motion turns through in a step. A method of
// order p has a local error c·(λh)^(p+1) per step, c its error constant (½ for Euler,
// 1/120 to 1/2880 for the RK4 family): the bounds below multiply this by what the
// errors add up to over a run and leave c ≤ 1.
double truncation(double lambda_h, int p) {
  return std::pow(lambda_h, p);
}

// The rates of spinning_state(n, rate): |ω_i| ≤ 2√3·rate ≈ 3.5·rate, |Ω_i| ≤ 3√3·rate ≈
// 5.2·rate rad/s, the fastest motion of the test problems.
constexpr double rate_scale = 5.0;  // rad/s at rate = 1

double constraint_violation(const State& x) {
  double worst = 0.0;
  for (std::size_t i = 0; i < x.n(); ++i) {
    worst = std::max({worst, std::abs(x.q(i).norm() - 1.0), std::abs(x.q(i).dot(x.omega(i))),
                      orthogonality_error(x.R(i))});
  }
  return worst;
}

// The size of a state in the measure of distance() (support.hpp): its distance from
// zero in every coordinate.
double size_of(const State& x) {
  State zero = x;
  std::fill(zero.data(), zero.data() + zero.space().coordinates(), 0.0);
  return distance(x, zero);
}

}  // namespace

// Every method of the registry, so that a new one is tested without being listed here.
class EveryMethod : public ::testing::TestWithParam<std::string> {
 protected:
  int order() const { return order_of(GetParam()); }
};
INSTANTIATE_TEST_SUITE_P(Integrators, EveryMethod, ::testing::ValuesIn(integrator_names()),
                         [](const auto& info) { return info.param; });

TEST_P(EveryMethod, FreeSystemConservesInternalEnergyAndAngularMomentum) {
  // No inputs: the system falls freely, and in the centre-of-mass frame it is an
  // isolated multibody system. n = 4, links and bodies spinning (|ω| up to ~3.5 rad/s,
  // |Ω| up to ~5 rad/s), 10 s at h = 1e-3. The invariants drift by (λh)^p relative, λ
  // = 5 rad/s: 6.3e-10 for p = 4 (measured: 1.5e-13 for rkmk4 and rk4, at the level of
  // rounding), 5e-3 for p = 1 (measured: Lie-Euler's internal energy 2.8e-3, halving with
  // h). Rounding adds ~10ε per step as a random walk over 1e4 steps, 2e-13: 1e-12.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  const State x0 = spinning_state(n);
  ConstantLoop zero(model, Inputs(n));
  const double h = 1e-3;
  const double bound = truncation(rate_scale * h, order()) + 1e-12;
  const State x = integrate(model, x0, zero.field, GetParam(), h, 10000);
  const double T0 = internal_kinetic_energy(model, x0), T1 = internal_kinetic_energy(model, x);
  EXPECT_LT(std::abs(T1 - T0) / T0, bound) << "T0 = " << T0 << ", T1 = " << T1;
  const Vec3 H0 = angular_momentum_about_com(model, x0), H1 = angular_momentum_about_com(model, x);
  EXPECT_LT((H1 - H0).norm() / H0.norm(), bound);
  // The centre of mass falls on the parabola of uniform gravity.
  const double t = 10.0;
  const Vec3 r_cm = centre_of_mass(model, x0) + centre_of_mass_velocity(model, x0) * t +
                    0.5 * model.g() * t * t * e3;
  EXPECT_LT((centre_of_mass(model, x) - r_cm).norm(), bound * r_cm.norm());
  // Total energy, on the scale of the energy exchanged with gravity.
  const double E0 = energy(model, x0).total(), E1 = energy(model, x).total();
  EXPECT_LT(std::abs(E1 - E0), bound * (energy(model, x).kinetic));
}

TEST_P(EveryMethod, EnergyChangeEqualsWorkOfTheInputs) {
  // Constant thrusts, moments and external forces: E(T) - E(0) = ∫ P dt. The integral
  // is taken by composite Simpson over the step points, 2 s at h = 1e-3, whose error is
  // h⁴/180·T·|P''''| ≲ (λh)⁴/180 of the scale Σ|P|h. The method's error is 1.5 (λh)^p of
  // it, λ = 5 rad/s: 9.4e-10 for p = 4 (measured: rkmk4 2.9e-12, rk4 2.0e-10), 7.5e-3 for
  // p = 1 (measured: Lie-Euler 4.2e-3).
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
  const double lh = rate_scale * h;
  EXPECT_NEAR(dE, W, (1.5 * truncation(lh, order()) + truncation(lh, 4) / 180.0) * scale)
      << "work " << W << " J";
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

TEST_P(EveryMethod, KeepsTheConstraints) {
  // By the group action or by projection, every method stays on the manifold to
  // rounding, whatever its order: 1e4 steps of ~1e-16 each stay far below 1e-12.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  ConstantLoop zero(model, Inputs(n));
  const State x = integrate(model, spinning_state(n), zero.field, GetParam(), 1e-3, 10000);
  EXPECT_LT(constraint_violation(x), 1e-12);
}

// Halving h from each of `steps` (runs over 1 s) must divide the error by 2^(p ± 0.2),
// p the order the registry states. The error is measured against a run 16 times finer
// than the finest, whose own error is 16^p times smaller: it biases the measured order
// of the last pair by at most log2((32^p - 1)/(16^p - 1)) - p, 0.047 for p = 1 and
// less for higher orders, within the band.
void expect_order(const std::string& method, std::size_t n, const State& x0, const Model& model,
                  VectorField& field, std::initializer_list<std::size_t> steps,
                  double (*measure)(const State&, const State&)) {
  const int p = order_of(method);
  const auto run = [&](std::size_t N) { return integrate(model, x0, field, method, 1.0 / N, N); };
  const State ref = run(16 * *std::max_element(steps.begin(), steps.end()));
  std::vector<double> err;
  for (std::size_t N : steps) err.push_back(measure(run(N), ref));
  for (std::size_t k = 0; k + 1 < err.size(); ++k) {
    const double order = std::log2(err[k] / err[k + 1]);
    EXPECT_GT(order, p - 0.2) << method << ", n = " << n << ", errors " << err[k] << " -> "
                              << err[k + 1];
    EXPECT_LT(order, p + 0.2) << method << ", n = " << n << ", errors " << err[k] << " -> "
                              << err[k + 1];
  }
}

TEST_P(EveryMethod, ConvergesWithItsOrder) {
  // Smooth cases with every coupling active: thrusts, moments and external forces,
  // spinning links and tumbling bodies, heterogeneous vehicles. With n = 3 the links
  // exchange energy quickly (errors of order 1 at h = 0.1), so its asymptotic range
  // starts at smaller steps than for a single vehicle. Measured orders: 3.91–4.00 for
  // rkmk4 and rk4, 1.03–1.11 for Lie-Euler.
  for (std::size_t n : {1, 3}) {
    const Model model = heterogeneous_model(n);
    ConstantLoop src(model, busy_inputs(model));
    const State x0 = spinning_state(n, 0.5);
    if (n == 1)
      expect_order(GetParam(), n, x0, model, src.field, {20, 40, 80, 160}, distance);
    else
      expect_order(GetParam(), n, x0, model, src.field, {160, 320, 640}, distance);
  }
}

TEST_P(EveryMethod, ConvergesWithItsOrderWithRotorStates) {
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
  const auto coordinate_distance = [](const State& a, const State& b) {
    double d = 0.0;
    for (std::size_t k = 0; k < a.space().coordinates(); ++k)
      d += std::abs(a.data()[k] - b.data()[k]);
    return d;
  };
  expect_order(GetParam(), 3, x0, model, src.field, {160, 320, 640}, coordinate_distance);
  // The rotors' thrusts are those of the exact solution of their linear lag, Ṫ = (T_c -
  // T)/τ from T = 0: a method of order p multiplies T - T_c by e^(-h/τ)(1 + c(h/τ)^(p+1))
  // per step, so after T/h steps its relative error is c (T/τ)(h/τ)^p and, as T - T_c
  // itself, of size |T_c| e^(-T/τ). At h = 1/640 s, c ≤ 1: 2.2e-13 for p = 4 (measured
  // 1.9e-15), 7.1e-9 for p = 1 (measured: Lie-Euler 3.1e-9). Rounding of thrusts of a few
  // newtons: 1e-14.
  const double h = 1.0 / 640, tau = 0.05, T = 1.0;
  const State x = integrate(model, x0, src.field, GetParam(), h, 640);
  const Vec4 Tc = model.rotors(0)
                      ->mix(busy_inputs(model).u.vehicles[0].f, busy_inputs(model).u.vehicles[0].M)
                      .T;
  const double bound = Tc.norm() * std::exp(-T / tau) * (T / tau) * truncation(h / tau, order());
  EXPECT_LT((rotor_thrusts(model, x, 0) - Tc * (1.0 - std::exp(-T / tau))).norm(), bound + 1e-14);
}

TEST_P(EveryMethod, AgreesWithRkmk4AtASmallStep) {
  // At h = 1e-4 over T = 1 s each method is within |x|·λT·(λh)^p of the exact flow (the
  // local errors of 1/h steps, each c·(λh)^(p+1) of |x|, c ≤ 1): |x| = 25 in distance(),
  // λ = 5 rad/s. Rounding over 1e4 steps makes two methods differ by up to ~1e-11 however
  // small their truncation (measured: rk4 against rkmk4 6.7e-13, rkmk4 at 1e-4 against
  // itself at 1e-5 9e-12): 5e-11. For p = 4 the bound is 6.6e-11; for p = 1 it is 0.063
  // (measured: Lie-Euler 0.045).
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  ConstantLoop src(model, busy_inputs(model));
  const State x0 = spinning_state(n);
  const double h = 1e-4, T = 1.0;
  const State a = integrate(model, x0, src.field, "rkmk4", h, 10000);
  const State b = integrate(model, x0, src.field, GetParam(), h, 10000);
  const double lh = rate_scale * h, scale = size_of(x0) * rate_scale * T;
  EXPECT_LT(distance(a, b),
            scale * (truncation(lh, order_of("rkmk4")) + truncation(lh, order())) + 5e-11);
}

TEST(Integrators, UnknownNameIsRejected) {
  const Model model = heterogeneous_model(1);
  EXPECT_THROW(make_integrator("no_such_method", model.space_ptr()), std::invalid_argument);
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

TEST(Integrators, RegisteredMethodIsListedAndMadeByName) {
  // lie_euler, registered above, after the built-in methods.
  ASSERT_TRUE(lie_euler_registered);
  const std::vector<std::string> names = integrator_names();
  ASSERT_GE(names.size(), 3u);
  EXPECT_EQ(names.back(), "lie_euler");
  EXPECT_EQ(order_of("lie_euler"), 1);
  const Model model = heterogeneous_model(1);
  EXPECT_EQ(make_integrator("lie_euler", model.space_ptr())->name(), "lie_euler");
}

TEST(Integrators, RegisteringATakenNameOrNoFactoryIsRejected) {
  const std::size_t before = integrator_types().size();
  EXPECT_THROW(register_integrator({"rkmk4", "again", 4, integrator_types().front().make}),
               std::invalid_argument);
  EXPECT_THROW(register_integrator({"lie_euler", "again", 1, integrator_types().back().make}),
               std::invalid_argument);
  EXPECT_THROW(register_integrator({"unmade", "no factory", 1, nullptr}), std::invalid_argument);
  EXPECT_EQ(integrator_types().size(), before);
}

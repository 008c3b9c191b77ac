// The equations of motion (5)–(7) checked against physics they must obey, computed
// independently of them: Newton's law for every body with the link forces along the
// links, Euler's equation, the energy balance, momentum balance, a static equilibrium.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstring>
#include <random>

#include "../src/model/inverse_times.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

// d/dt of every embedded coordinate given the accelerations, laid out as a state.
State rate_of(const State& x, const Accelerations& a) {
  State d(x.n());
  d.y() = x.y_dot();
  d.y_dot() = a.y_ddot;
  for (std::size_t i = 0; i < x.n(); ++i) {
    d.q(i) = x.omega(i).cross(x.q(i));
    d.omega(i) = a.omega_dot[i];
    d.R(i) = x.R(i) * hat(x.Omega(i));
    d.Omega(i) = a.Omega_dot[i];
  }
  return d;
}

// ẍ_i = ÿ - l_i q̈_i with q̈_i = ω̇_i × q_i + ω_i × (ω_i × q_i), from (1).
Vec3 vehicle_acceleration(const Model& model, const State& x, const Accelerations& a,
                          std::size_t i) {
  const Vec3 q = x.q(i), w = x.omega(i);
  const Vec3 q_ddot = a.omega_dot[i].cross(q) + w.cross(w.cross(q));
  return a.y_ddot - model.l(i) * q_ddot;
}

State axpy(const State& x, double s, const State& d) {
  State r = x;
  for (std::size_t k = 0; k < r.size(); ++k) r.data()[k] += s * d.data()[k];
  return r;
}

}  // namespace

TEST(Dynamics, NewtonAndEulerHoldForEveryBody) {
  for (std::size_t n : {1u, 2u, 5u}) {
    const Model model = heterogeneous_model(n);
    const State x = spinning_state(n);
    const auto [u, F] = busy_inputs(model);
    Accelerations a(n);
    forward_dynamics(model, x, u, F, a);
    const double g = model.g();
    Vec3 load_force = F.load;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 q = x.q(i), Omega = x.Omega(i);
      const Vec3 x_ddot = vehicle_acceleration(model, x, a, i);
      // Vehicle i: thrust, external force, gravity, and the link pulling it toward
      // the load with the tension t_i.
      const Vec3 lhs = model.m(i) * (x_ddot - g * e3);
      const Vec3 rhs = thrust_vector(x, i, u.vehicles[i]) + F.vehicles[i] + a.tension[i] * q;
      EXPECT_LT((lhs - rhs).norm(), 1e-12 * (1.0 + rhs.norm())) << "vehicle " << i + 1;
      EXPECT_NEAR(a.omega_dot[i].dot(q), 0.0, 1e-13);  // ω̇ stays tangent
      const Mat3& J = model.J(i);
      EXPECT_LT((J * a.Omega_dot[i] + Omega.cross(J * Omega) - u.vehicles[i].M).norm(), 1e-14);
      load_force -= a.tension[i] * q;
    }
    EXPECT_LT((model.m_y() * (a.y_ddot - g * e3) - load_force).norm(), 1e-12) << n;
  }
}

TEST(Dynamics, HangingEquilibriumIsStaticWithTensionEqualToTheLoadWeight) {
  ModelParameters p;
  p.m_y = 0.4;
  p.vehicles.push_back({0.755, Vec3(0.082, 0.0845, 0.1377).asDiagonal(), 0.6, {}, {}});
  const Model model(p);
  State x(1);  // q = e3 (load straight below), R = I
  Inputs u(1);
  u.vehicles[0].f = (0.755 + 0.4) * 9.81;
  Accelerations a(1);
  forward_dynamics(model, x, u, ExternalForces(1), a);
  // ÿ = M_q⁻¹(...) + g e3 cancels two terms of size g: allow a few ulps of g.
  const double tol = 8 * 2.22e-16 * 9.81;
  EXPECT_LT(a.y_ddot.norm(), tol);
  EXPECT_LT(a.omega_dot[0].norm(), tol);
  EXPECT_NEAR(a.tension[0], 0.4 * 9.81, 1e-14);
}

TEST(Dynamics, EnergyRateEqualsInputPower) {
  // dE/dt along the flow by a 4th-order central difference of E along the tangent.
  // E is smooth in the embedded coordinates; with s = 1e-3 the truncation error is
  // O(s⁴)·E⁽⁵⁾ ≈ 1e-12 and rounding ε|E|/s ≈ 1e-12.
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  const State x = spinning_state(n);
  const auto [u, F] = busy_inputs(model);
  Accelerations a(n);
  forward_dynamics(model, x, u, F, a);
  const State d = rate_of(x, a);
  const double s = 1e-3;
  const auto E = [&](double k) { return energy(model, axpy(x, k * s, d)).total(); };
  const double dE = (-E(2) + 8 * E(1) - 8 * E(-1) + E(-2)) / (12 * s);
  const double P = input_power(model, x, u, F);
  EXPECT_NEAR(dE, P, 1e-9 * (1.0 + std::abs(P)));
}

TEST(Dynamics, MomentumChangesOnlyByExternalForces) {
  // Link forces are internal and cancel: Ṗ = M g e3 + F_load + Σ (u_i + F_i).
  const std::size_t n = 3;
  const Model model = heterogeneous_model(n);
  const State x = spinning_state(n);
  const auto [u, F_ext] = busy_inputs(model);
  Accelerations a(n);
  forward_dynamics(model, x, u, F_ext, a);
  Vec3 P_dot = model.m_y() * a.y_ddot, F = model.total_mass() * model.g() * e3 + F_ext.load;
  for (std::size_t i = 0; i < n; ++i) {
    P_dot += model.m(i) * vehicle_acceleration(model, x, a, i);
    F += thrust_vector(x, i, u.vehicles[i]) + F_ext.vehicles[i];
  }
  EXPECT_LT((P_dot - F).norm(), 1e-12 * F.norm());
}

TEST(Dynamics, InternalKineticEnergyIsKoenigsDecomposition) {
  const std::size_t n = 4;
  const Model model = heterogeneous_model(n);
  const State x = spinning_state(n);
  const double T = energy(model, x).kinetic;
  const double T_cm = 0.5 * model.total_mass() * centre_of_mass_velocity(model, x).squaredNorm();
  EXPECT_NEAR(internal_kinetic_energy(model, x), T - T_cm, 1e-13 * T);
}

TEST(Dynamics, ModelRejectsUnphysicalParameters) {
  ModelParameters p;
  p.m_y = 0.4;
  p.vehicles.push_back({0.755, Mat3::Identity(), 0.6, {}, {}});
  EXPECT_NO_THROW(Model{p});
  auto bad = p;
  bad.vehicles[0].m = 0.0;
  EXPECT_THROW(Model{bad}, std::invalid_argument);
  bad = p;
  bad.vehicles[0].l = -1.0;
  EXPECT_THROW(Model{bad}, std::invalid_argument);
  bad = p;
  bad.vehicles[0].J(0, 0) = -1.0;
  EXPECT_THROW(Model{bad}, std::invalid_argument);
  bad = p;
  bad.vehicles[0].J(0, 1) = 0.5;
  EXPECT_THROW(Model{bad}, std::invalid_argument);
  bad = p;
  bad.vehicles.clear();
  EXPECT_THROW(Model{bad}, std::invalid_argument);
}

// The energies and a vehicle's kinematics read the state with the model's masses and
// lengths: energy(model of 4, state of 1) gave 4.905 J, vehicle_position of vehicle 7 of
// a team of 2 crashed.
TEST(Dynamics, EnergiesAndVehicleKinematicsRejectAStateOrVehicleOfAnotherTeam) {
  const Model model = heterogeneous_model(3);
  const State x = spinning_state(3);
  EXPECT_NO_THROW((void)energy(model, x));
  EXPECT_THROW((void)energy(model, State(2)), std::invalid_argument);
  EXPECT_THROW((void)internal_kinetic_energy(model, State(4)), std::invalid_argument);
  EXPECT_NO_THROW((void)vehicle_position(model, x, 2));
  EXPECT_THROW((void)vehicle_position(model, x, 3), std::invalid_argument);
  EXPECT_THROW((void)vehicle_velocity(model, State(1), 0), std::invalid_argument);
  EXPECT_THROW((void)attachment_position(model, x, 7), std::invalid_argument);
  EXPECT_THROW((void)attachment_velocity(model, State(4), 0), std::invalid_argument);
}

TEST(Dynamics, WrongSizesAreRejectedNotRead) {
  const Model model = heterogeneous_model(3);
  const State x = spinning_state(3);
  Accelerations a(3);
  EXPECT_THROW(forward_dynamics(model, x, Inputs(), ExternalForces(3), a), std::invalid_argument);
  EXPECT_THROW(forward_dynamics(model, x, Inputs(3), ExternalForces(), a), std::invalid_argument);
  EXPECT_THROW(forward_dynamics(model, State(2), Inputs(3), ExternalForces(3), a),
               std::invalid_argument);
  Accelerations empty;
  EXPECT_THROW(forward_dynamics(model, x, Inputs(3), ExternalForces(3), empty),
               std::invalid_argument);
}

TEST(Dynamics, InverseTimesIsEigensInverseTimesToTheBit) {
  // (5) is solved by src/model/inverse_times.hpp, written to round as M.inverse() * r
  // does, so that trajectories stay those of the Eigen expression it replaced.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int draw = 0; draw < 10000; ++draw) {
    Mat3 M;
    for (int k = 0; k < 9; ++k) M(k) = U(rng);
    M += (draw % 3) * Mat3::Identity();  // near singular, then well conditioned
    const Vec3 r(U(rng), U(rng), U(rng));
    const Vec3 expected = M.inverse() * r, got = detail::inverse_times(M, r);
    EXPECT_EQ(std::memcmp(expected.data(), got.data(), sizeof expected), 0) << "draw " << draw;
  }
}

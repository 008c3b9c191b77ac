// A rigid-body load carried at attachment points (docs/model.md §15): the reduced
// equations against an independent Newton–Euler solve with the links' length
// constraints and their multipliers, the balance laws of the whole system, the statics
// of a hovering team, the impulse when cables snap taut, and the point load as the
// special case ρ_i = 0.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "multilift/geometry/so3.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/model/link_problems.hpp"
#include "multilift/sim/simulator.hpp"
#include "scenario_run.hpp"
#include "support.hpp"

namespace multilift {
namespace {

using testing::draw3;

struct Draws {
  std::mt19937 rng;
  std::uniform_real_distribution<double> U{-1.0, 1.0};
  explicit Draws(unsigned seed) : rng(seed) {}
  double operator()() { return U(rng); }
  Vec3 vec(double scale = 1.0) { return scale * draw3(*this); }
  Mat3 rotation(double angle = 3.0) { return exp_so3(vec(angle / std::sqrt(3.0))); }
  Mat3 inertia(const Vec3& principal) {
    const Mat3 Q = rotation();
    const Mat3 J = Q * principal.asDiagonal() * Q.transpose();
    return 0.5 * (J + J.transpose());
  }
};

// n vehicles of different masses, lengths and full inertias at attachment points spread
// over a body of about 1 m, under a load with a full inertia; links of `link` type.
Model rigid_model(std::size_t n, unsigned seed, const std::string& link = "rigid",
                  double restitution = 0.0) {
  Draws d(seed);
  ModelParameters p;
  p.m_y = 0.6 + 0.2 * d();
  p.g = 9.81;
  p.rigid_body = true;
  p.J_0 = d.inertia(Vec3(0.05, 0.08, 0.11));
  for (std::size_t i = 0; i < n; ++i) {
    VehicleParameters v;
    v.m = 0.755 + 0.2 * d();
    v.l = 0.8 + 0.3 * d();
    v.J = d.inertia(Vec3(0.0820, 0.0845, 0.1377));
    v.rho = d.vec(0.5);
    v.link.type = link;
    v.link.restitution = restitution;
    if (link == "elastic") v.link.stiffness = 200.0, v.link.damping = 2.0;
    p.vehicles.push_back(v);
  }
  return Model(p);
}

// A state with every body moving and turning; links anywhere in the upper half-space
// around their attachment point.
State rigid_state(const Model& model, unsigned seed) {
  Draws d(seed);
  State x(model.space_ptr());
  x.y() = d.vec();
  x.y_dot() = d.vec();
  x.R0() = d.rotation();
  x.Omega0() = d.vec(2.0);
  for (std::size_t i = 0; i < model.n(); ++i) {
    x.q(i) = (e3 + 0.9 * d.vec()).normalized();
    const Vec3 w = d.vec(2.0);
    x.omega(i) = w - x.q(i).dot(w) * x.q(i);
    x.R(i) = d.rotation();
    x.Omega(i) = d.vec(3.0);
  }
  return x;
}

testing::Busy busy(const Model& model, unsigned seed) {
  testing::Busy b = testing::busy_inputs(model, seed);
  Draws d(seed + 1000);
  b.F.load_moment = d.vec(0.2);
  return b;
}

// The Newton–Euler solve: accelerations of the load (ẍ_0, Ω̇_0) and of each vehicle (ẍ_i)
// and a multiplier λ_i per held link, from the bodies' own equations
//   m_0 ẍ_0 = m_0 g e3 + F_0 + Σ λ_i d_i,   J_0 Ω̇_0 = M_0 - Ω_0 × J_0 Ω_0 + Σ λ_i ρ_i × R_0ᵀ d_i,
//   m_i ẍ_i = m_i g e3 + u_i - λ_i d_i,
// and the second derivative of each constraint ½(|d_i|² - l_i²) = 0, d_i = p_i - x_i:
//   d_i·(p̈_i - ẍ_i) + |ḋ_i|² = 0, p̈_i = ẍ_0 + R_0 (Ω̇_0 × ρ_i) + R_0 (Ω_0 × (Ω_0 × ρ_i)).
// All in the bodies' coordinates, with no reduction: a dense KKT system. A free link (an
// elastic cable) is no constraint: its pull T acts along d/|d| on the vehicle and
// against it at p_i on the load.
struct NewtonEuler {
  Vec3 x0_ddot, W0_dot;
  std::vector<Vec3> x_ddot;
  std::vector<double> tension;  // T_i = -λ_i l_i: the force on the vehicle is -λ_i d_i
};

NewtonEuler newton_euler(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F) {
  const std::size_t n = model.n();
  const Mat3 R0 = x.R0();
  const Vec3 W0 = x.Omega0();
  std::vector<Vec3> d(n), d_dot(n), pos(n);
  std::vector<std::size_t> held;
  std::vector<double> pull(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 rho = model.rho(i);
    const Vec3 p = x.y() + R0 * rho, p_dot = x.y_dot() + R0 * W0.cross(rho);
    if (link_free(model, x, i)) {
      const Vec3 r = free_r(model, x, i), r_dot = free_r_dot(model, x, i);
      d[i] = r;
      d_dot[i] = r_dot;
      pull[i] = model.link(i).pull(x.mode(model.link_mode(i)), r.norm(), r.dot(r_dot) / r.norm());
    } else {
      held.push_back(i);
      d[i] = model.l(i) * x.q(i);
      d_dot[i] = model.l(i) * x.omega(i).cross(x.q(i));
    }
    pos[i] = p - d[i];
    (void)p_dot;
  }
  const Eigen::Index nv = 6 + 3 * static_cast<Eigen::Index>(n);
  const Eigen::Index m = static_cast<Eigen::Index>(held.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + m, nv + m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nv + m);
  K.block<3, 3>(0, 0) = model.m_y() * Mat3::Identity();
  K.block<3, 3>(3, 3) = model.J_0();
  b.segment<3>(0) = model.m_y() * model.g() * e3 + F.load;
  b.segment<3>(3) = F.load_moment - W0.cross(model.J_0() * W0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Index o = 6 + 3 * static_cast<Eigen::Index>(i);
    K.block<3, 3>(o, o) = model.m(i) * Mat3::Identity();
    b.segment<3>(o) = model.m(i) * model.g() * e3 + thrust_vector(x, i, u.vehicles[i]) +
                      F.vehicles[i];
    if (pull[i] != 0.0) {
      const Vec3 f = pull[i] * d[i].normalized();  // on the vehicle, toward p_i
      b.segment<3>(o) += f;
      b.segment<3>(0) -= f;
      b.segment<3>(3) += model.rho(i).cross(R0.transpose() * -f);
    }
  }
  for (Eigen::Index r = 0; r < m; ++r) {
    const std::size_t i = held[r];
    const Eigen::Index o = 6 + 3 * static_cast<Eigen::Index>(i);
    const Vec3 rho = model.rho(i);
    Eigen::VectorXd G = Eigen::VectorXd::Zero(nv);  // ∂/∂(ẍ_0, Ω̇_0, ẍ_j) of d_i·(p̈_i - ẍ_i)
    G.segment<3>(0) = d[i];
    G.segment<3>(3) = rho.cross(R0.transpose() * d[i]);
    G.segment<3>(o) = -d[i];
    K.block(0, nv + r, nv, 1) = -G;  // M a - Gᵀλ = f
    K.block(nv + r, 0, 1, nv) = G.transpose();
    b(nv + r) = -d_dot[i].squaredNorm() - d[i].dot(R0 * W0.cross(W0.cross(rho)));
  }
  const Eigen::VectorXd z = K.fullPivLu().solve(b);
  NewtonEuler out;
  out.x0_ddot = z.segment<3>(0);
  out.W0_dot = z.segment<3>(3);
  out.tension.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    out.x_ddot.push_back(z.segment<3>(6 + 3 * static_cast<Eigen::Index>(i)));
    out.tension[i] = pull[i];
  }
  for (Eigen::Index r = 0; r < m; ++r) out.tension[held[r]] = -z(nv + r) * model.l(held[r]);
  return out;
}

// ẍ_i from the reduced accelerations: p̈_i - l_i (ω̇_i × q_i + ω_i × (ω_i × q_i)), or
// p̈_i - r̈_i for a free link.
Vec3 vehicle_acceleration(const Model& model, const State& x, const Accelerations& a,
                          std::size_t i, const Vec3& r_ddot = Vec3::Zero()) {
  const Mat3 R0 = x.R0();
  const Vec3 W0 = x.Omega0(), rho = model.rho(i);
  const Vec3 p_ddot = a.y_ddot + R0 * a.Omega0_dot.cross(rho) + R0 * W0.cross(W0.cross(rho));
  if (link_free(model, x, i)) return p_ddot - r_ddot;
  const Vec3 q = x.q(i), w = x.omega(i);
  return p_ddot - model.l(i) * (a.omega_dot[i].cross(q) + w.cross(w.cross(q)));
}

// The largest difference between the reduced and the Newton–Euler accelerations and
// tensions, relative to the largest of them.
double disagreement(const Model& model, const State& x, const testing::Busy& b) {
  const std::size_t n = model.n();
  Accelerations a(n);
  forward_dynamics(model, x, b.u, b.F, a);
  // A free link's r̈: from the field, in the block's second half.
  std::vector<double> f(model.space().algebra());
  vector_field(model, x, b.u, b.F, f.data());
  const NewtonEuler ne = newton_euler(model, x, b.u, b.F);
  double scale = ne.x0_ddot.norm() + ne.W0_dot.norm(), diff = 0.0;
  diff = std::max(diff, (a.y_ddot - ne.x0_ddot).norm());
  diff = std::max(diff, (a.Omega0_dot - ne.W0_dot).norm());
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r_ddot =
        model.free_flight(i) ? Vec3(Eigen::Map<const Vec3>(f.data() + model.link_a(i) + 3))
                             : Vec3::Zero();
    diff = std::max(diff, (vehicle_acceleration(model, x, a, i, r_ddot) - ne.x_ddot[i]).norm());
    diff = std::max(diff, std::abs(a.tension[i] - ne.tension[i]));
    scale = std::max(scale, ne.x_ddot[i].norm() + std::abs(ne.tension[i]));
  }
  return diff / scale;
}

TEST(RigidBody, ReducedEquationsAgreeWithNewtonEulerWithMultipliers) {
  // 1,000 random states and inputs over n = 3, 4, 6. Both sides solve a well-conditioned
  // linear system in double precision (the reduced one 6×6, the Newton–Euler one of
  // size 6 + 4n); their results agree to a few hundred ulps of the largest acceleration,
  // so 1e-10 relative leaves a margin of 100 and would catch any wrong term (a dropped
  // coupling moves results by O(1)).
  double worst = 0.0;
  for (unsigned k = 0; k < 1000; ++k) {
    const std::size_t n = k % 3 == 0 ? 3 : k % 3 == 1 ? 4 : 6;
    const Model model = rigid_model(n, 10 + k);
    const State x = rigid_state(model, 5000 + k);
    worst = std::max(worst, disagreement(model, x, busy(model, 9000 + k)));
  }
  EXPECT_LT(worst, 1e-10);
  std::printf("largest relative disagreement over 1000 states: %.3g\n", worst);
}

// Elastic links pulling at their attachment points, beside rods: the pull's moment on the
// load and the free vehicles' accelerations.
TEST(RigidBody, ElasticLinksPullAtTheirAttachmentPoints) {
  double worst = 0.0;
  for (unsigned k = 0; k < 200; ++k) {
    Draws d(700 + k);
    ModelParameters p = rigid_model(4, 20 + k).parameters();
    p.vehicles[1].link = {"elastic", 0.0, 150.0, 3.0};
    p.vehicles[3].link = {"elastic", 0.0, 80.0, 0.0};
    const Model model(p);
    State x = rigid_state(model, 6000 + k);
    for (std::size_t i : {1u, 3u}) {
      double* c = x.data() + model.link_x(i);
      const Vec3 q = x.q(i);
      Eigen::Map<Vec3>{c} = model.l(i) * (1.05 + 0.04 * d()) * q;  // stretched: pulling
      Eigen::Map<Vec3>{c + 3} = d.vec(0.3);
      x.set_mode(model.link_mode(i), 2);
      x.omega(i).setZero();
    }
    worst = std::max(worst, disagreement(model, x, busy(model, 9500 + k)));
  }
  EXPECT_LT(worst, 1e-10);  // as above
}

// Each body's own equations, in the reduced solution: the load's Newton and Euler
// equations with the link forces T_i q_i at p_i, the vehicles' with -T_i q_i.
TEST(RigidBody, TotalMomentumChangesOnlyByExternalForcesAndMoments) {
  const Model model = rigid_model(4, 3);
  const State x = rigid_state(model, 4);
  const testing::Busy b = busy(model, 5);
  Accelerations a(4);
  forward_dynamics(model, x, b.u, b.F, a);
  // Ṗ = M g e3 + F_0 + Σ (u_i + F_i); Ḣ_O about the origin = Σ r × f + R_0 M_0.
  Vec3 P_dot = model.m_y() * a.y_ddot, F = model.total_mass() * model.g() * e3 + b.F.load;
  const Mat3 R0 = x.R0();
  const Vec3 W0 = x.Omega0();
  // d/dt (R_0 J_0 Ω_0) = R_0 (Ω̂_0 J_0 Ω_0 + J_0 Ω̇_0)
  Vec3 H_dot = model.m_y() * x.y().cross(a.y_ddot) +
               R0 * (W0.cross(model.J_0() * W0) + model.J_0() * a.Omega0_dot);
  Vec3 torque = x.y().cross(model.m_y() * model.g() * e3 + b.F.load) + R0 * b.F.load_moment;
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3 xi = vehicle_position(model, x, i), acc = vehicle_acceleration(model, x, a, i);
    const Vec3 f = model.m(i) * model.g() * e3 + thrust_vector(x, i, b.u.vehicles[i]) +
                   b.F.vehicles[i];
    P_dot += model.m(i) * acc;
    F += f - model.m(i) * model.g() * e3;
    H_dot += model.m(i) * xi.cross(acc);  // the vehicles' spin R_i J_i Ω_i has M_i
    torque += xi.cross(f);
  }
  EXPECT_LT((P_dot - F).norm(), 1e-12 * F.norm());
  // The vehicles' own spin changes by R_i M_i (Euler's equation, (7)), apart from this sum.
  EXPECT_LT((H_dot - torque).norm(), 1e-12 * (torque.norm() + H_dot.norm()));
}

// A field over the integrators' layout with constant inputs, external forces and moment.
class ConstantField final : public VectorField {
 public:
  ConstantField(const Model& m, testing::Busy b) : m_(m), b_(std::move(b)) {}
  void evaluate(double, const State& x, double* f) override {
    vector_field(m_, x, b_.u, b_.F, f);
  }

 private:
  const Model& m_;
  testing::Busy b_;
};

TEST(RigidBody, EnergyRateEqualsInputPower) {
  // dE/dt along the flow by a 4th-order central difference of E along the tangent ẋ
  // (every block's time derivative, from its factor). With s = 1e-3 the truncation
  // error is O(s⁴) E⁽⁵⁾ ≈ 1e-12 and rounding ε|E|/s ≈ 1e-12 (as test_dynamics).
  for (std::size_t n : {3u, 4u, 6u}) {
    const Model model = rigid_model(n, 30 + n);
    const State x = rigid_state(model, 40 + n);
    const testing::Busy b = busy(model, 50 + n);
    std::vector<double> f(model.space().algebra());
    vector_field(model, x, b.u, b.F, f.data());
    State dx(model.space_ptr());
    for (const FactorBlock& blk : model.space().blocks())
      blk.factor->to_derivative(blk.count, x.data() + blk.x, f.data() + blk.a, dx.data() + blk.x);
    const double s = 1e-3;
    const auto E = [&](double k) {
      State y = x;
      for (std::size_t c = 0; c < y.size(); ++c) y.data()[c] += k * s * dx.data()[c];
      return energy(model, y).total();
    };
    const double dE = (-E(2) + 8 * E(1) - 8 * E(-1) + E(-2)) / (12 * s);
    const double P = input_power(model, x, b.u, b.F);
    EXPECT_NEAR(dE, P, 1e-9 * (1.0 + std::abs(P))) << "n = " << n;
  }
}

// Free motion: no gravity, no thrust, no moments. Momentum, angular momentum about the
// centre of mass and energy are then constant; integrated by rkmk4, their drift falls
// with the step as h⁴.
TEST(RigidBody, FreeMotionConservesMomentumAngularMomentumAndEnergy) {
  ModelParameters p = rigid_model(4, 60).parameters();
  p.g = 0.0;
  const Model model(p);
  const State x0 = rigid_state(model, 61);
  testing::Busy none{Inputs(4), ExternalForces(4)};
  const auto drift = [&](double h) {
    ConstantField field(model, none);
    auto integ = make_integrator("rkmk4", model.space_ptr());
    State x = x0;
    const Vec3 P0 = model.total_mass() * centre_of_mass_velocity(model, x0);
    const Vec3 H0 = angular_momentum_about_com(model, x0);
    const double E0 = energy(model, x0).total();
    const std::size_t steps = static_cast<std::size_t>(std::lround(1.0 / h));
    for (std::size_t k = 0; k < steps; ++k) integ->step(static_cast<double>(k) * h, h, x, field);
    const Vec3 P = model.total_mass() * centre_of_mass_velocity(model, x);
    return std::array<double, 3>{(P - P0).norm() / (1.0 + P0.norm()),
                                 (angular_momentum_about_com(model, x) - H0).norm() / H0.norm(),
                                 std::abs(energy(model, x).total() - E0) / E0};
  };
  const auto coarse = drift(4e-3), fine = drift(2e-3);
  for (int k = 0; k < 3; ++k) {
    // A fourth-order method: halving h divides the drift by 16; 10 allows for the
    // next order's share at h = 4 ms, where the drift is still far above rounding.
    EXPECT_LT(fine[k], 1e-6) << k;
    if (coarse[k] > 1e-12) {
      EXPECT_GT(coarse[k] / fine[k], 10.0) << k;
    }
  }
  std::printf("drift at 4 ms / 2 ms: P %.2e / %.2e, H %.2e / %.2e, E %.2e / %.2e\n", coarse[0],
              fine[0], coarse[1], fine[1], coarse[2], fine[2]);
}

// The minimum-norm distribution of the load's weight over the attachment points,
// μ̄ = Pᵀ (P Pᵀ)⁻¹ [R_0ᵀ (-m_0 g e3); 0], P = [I … I; ρ̂_1 … ρ̂_n], held by links along
// q_i = -μ_i/|μ_i| (μ_i = R_0 μ̄_i) with vehicles whose thrust balances their weight and
// the link's pull: the system is at rest and each tension is |μ_i| > 0.
TEST(RigidBody, HoverStaticsCarryTheMinimumNormAllocationOfTheWeight) {
  for (std::size_t n : {3u, 4u, 6u}) {
    ModelParameters p = rigid_model(n, 70 + n).parameters();
    Draws d(80 + n);
    for (std::size_t i = 0; i < n; ++i) {  // around a plate, all with positive shares
      const double a = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n) + 0.2 * d();
      p.vehicles[i].rho = Vec3(0.6 * std::cos(a), 0.4 * std::sin(a), 0.05 * d());
    }
    const Model model(p);
    State x(model.space_ptr());
    x.R0() = d.rotation(0.3);
    Eigen::MatrixXd P(6, 3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      P.block<3, 3>(0, 3 * i) = Mat3::Identity();
      P.block<3, 3>(3, 3 * i) = hat(model.rho(i));
    }
    Eigen::VectorXd w(6);
    w << x.R0().transpose() * (-model.m_y() * model.g() * e3), Vec3::Zero();
    const Eigen::VectorXd mu_bar = P.transpose() * (P * P.transpose()).ldlt().solve(w);
    Inputs u(n);
    std::vector<double> T(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 mu = x.R0() * mu_bar.segment<3>(3 * i);
      T[i] = mu.norm();
      x.q(i) = -mu / T[i];
      x.R(i) = d.rotation();
      u.vehicles[i].thrust_is_vector = true;
      u.vehicles[i].u = -model.m(i) * model.g() * e3 + mu;  // m_i g e3 + u_i + T_i q_i = 0
    }
    Accelerations a(n);
    forward_dynamics(model, x, u, ExternalForces(n), a);
    // Rounding of sums of O(m g) terms: a few ulps of g.
    const double tol = 1e-13 * model.g();
    EXPECT_LT(a.y_ddot.norm(), tol) << n;
    EXPECT_LT(a.Omega0_dot.norm(), tol) << n;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_LT(a.omega_dot[i].norm(), tol) << n;
      EXPECT_GT(T[i], 0.0);
      EXPECT_NEAR(a.tension[i], T[i], 1e-12 * T[i]) << n << " " << i;
    }
  }
}

// Linear momentum and angular momentum about the origin of every body, summed.
std::pair<Vec3, Vec3> momenta(const Model& model, const State& x) {
  Vec3 P = model.m_y() * x.y_dot();
  Vec3 H = model.m_y() * x.y().cross(x.y_dot()) + x.R0() * (model.J_0() * x.Omega0());
  for (std::size_t i = 0; i < model.n(); ++i) {
    const Vec3 v = vehicle_velocity(model, x, i);
    P += model.m(i) * v;
    H += model.m(i) * vehicle_position(model, x, i).cross(v) + x.R(i) * (model.J(i) * x.Omega(i));
  }
  return {P, H};
}

// A cable of a state where it is slack at its length and lengthening: its vehicle moved
// off by `speed` along q, relative to the attachment point's velocity.
void slack_at_length(const Model& model, State& x, std::size_t i, double speed, Draws& d) {
  const Vec3 q = x.q(i);
  const Vec3 across = d.vec(0.5);
  double* c = x.data() + model.link_x(i);
  Eigen::Map<Vec3>{c} = model.l(i) * q;
  Eigen::Map<Vec3>{c + 3} = speed * q + (across - across.dot(q) * q);
  x.set_mode(model.link_mode(i), slack_mode);
  x.omega(i).setZero();
}

TEST(RigidBody, TauteningImpulseConservesMomentumAndLeavesNoLinkLengthening) {
  // 300 instants: n = 4 cables, one or two snapping taut, the rest taut or slack, e in
  // {0, 0.5}. Momentum is conserved to rounding (1e-12 of its size); every cable held
  // after the instant has a lengthening rate of at most rounding (1e-12 m/s), and with
  // e = 0 a cable that snapped and stays taut has rate 0.
  for (unsigned k = 0; k < 300; ++k) {
    Draws d(1200 + k);
    const double e = k % 2 ? 0.5 : 0.0;
    const Model model = rigid_model(4, 100 + k, "cable", e);
    State x = rigid_state(model, 2000 + k);
    std::vector<char> snapping(4, 0);
    for (std::size_t i = 0; i < 4; ++i) {
      const int role = (k + i) % 4;  // 0: snapping, 1: slack apart, 2–3: taut
      if (role == 0 || (role == 1 && k % 3 == 0)) {
        slack_at_length(model, x, i, 1.0 + d(), d);
        snapping[i] = role == 0;
      } else if (role == 1) {
        slack_at_length(model, x, i, 0.0, d);
        double* c = x.data() + model.link_x(i);
        Eigen::Map<Vec3>{c} *= 0.8;  // shorter than its length: apart
      }
    }
    const auto [P0, H0] = momenta(model, x);
    apply_tautening(model, x, snapping);
    const auto [P1, H1] = momenta(model, x);
    EXPECT_LT((P1 - P0).norm(), 1e-12 * (1.0 + P0.norm())) << k;
    EXPECT_LT((H1 - H0).norm(), 1e-12 * (1.0 + H0.norm())) << k;
    for (std::size_t i = 0; i < 4; ++i) {
      if (link_free(model, x, i)) continue;
      const double rate = x.q(i).dot(attachment_velocity(model, x, i) - vehicle_velocity(model, x, i));
      EXPECT_LT(rate, 1e-12) << k << " " << i;
      if (e == 0.0 && snapping[i]) {
        EXPECT_NEAR(rate, 0.0, 1e-12) << k << " " << i;
      }
    }
  }
}

TEST(RigidBody, APerfectlyElasticSnapOfOneCableKeepsTheKineticEnergy) {
  // e = 1 with one cable snapping and the others slack and apart: Newton's restitution
  // on a single contact conserves kinetic energy (to rounding, 1e-12 relative).
  for (unsigned k = 0; k < 100; ++k) {
    Draws d(3300 + k);
    const Model model = rigid_model(3, 300 + k, "cable", 1.0);
    State x = rigid_state(model, 3400 + k);
    for (std::size_t i = 0; i < 3; ++i) {
      slack_at_length(model, x, i, i == 0 ? 1.0 + d() : 0.0, d);
      if (i != 0) Eigen::Map<Vec3>{x.data() + model.link_x(i)} *= 0.7;
    }
    const double T0 = energy(model, x).kinetic;
    const Tautening t = apply_tautening(model, x, {1, 0, 0});
    EXPECT_GT(t.impulse[0], 0.0);
    EXPECT_NEAR(energy(model, x).kinetic, T0, 1e-12 * T0) << k;
  }
}

// ρ_i = 0: the load's translation and every vehicle move as with the point load, and
// the load turns as a free rigid body, through the paper's closed loop.
TEST(RigidBody, AttachmentsAtTheCentreFlyThePointLoadAndSpinFreely) {
  const std::vector<std::string> rigid = {"duration=3", "payload.type=rigid-body",
                                          "payload.inertia=[0.012, 0.02, 0.03]",
                                          "payload.body_rate=[1.5, -0.7, 2.0]"};
  const auto point = testing::run_scenario("paper-relative-n4", {"duration=3"});
  const auto body = testing::run_scenario("paper-relative-n4", rigid);
  ASSERT_EQ(point.rows.size(), body.rows.size());
  double worst = 0.0;
  std::string where;
  for (std::size_t k = 0; k < point.rows.size(); ++k)
    for (std::size_t c = 0; c < point.columns.size(); ++c) {
      // The energies hold the load's spin ½ Ω_0ᵀ J_0 Ω_0 as well: checked below.
      if (point.columns[c] == "energy" || point.columns[c] == "kinetic_internal") continue;
      const double a = point.rows[k][c], b = body.at(k, point.columns[c]);
      const double r = std::abs(a - b) / std::max(1.0, std::abs(a));
      if (r > worst) worst = r, where = point.columns[c] + " at t = " + std::to_string(point.t(k));
    }
  std::printf("largest relative difference from the point load: %.3g (%s)\n", worst,
              where.c_str());
  // The 6×6 solve and the 3×3 inverse round differently (1e-16 per evaluation); the
  // paper's closed loop is contracting, so 3,000 steps leave them within 1e-12.
  EXPECT_LT(worst, 1e-12);
  // A free body: T = ½ Ωᵀ J Ω and |J Ω| constant (body frame: |R_0 J_0 Ω_0| = |J_0 Ω_0|),
  // to rkmk4's error at 1 ms and |Ω| ≈ 2.6 rad/s: (hΩ)⁴ ≈ 5e-11 per unit time.
  const Vec3 J(0.012, 0.02, 0.03);
  const auto rot = [&](std::size_t k) {
    const Vec3 W = body.vec(k, "W0");
    return std::pair{0.5 * W.dot(J.cwiseProduct(W)), J.cwiseProduct(W).norm()};
  };
  const auto [T0, L0] = rot(0);
  const auto [T1, L1] = rot(body.rows.size() - 1);
  EXPECT_NEAR(T1, T0, 1e-9 * T0);
  EXPECT_NEAR(L1, L0, 1e-9 * L0);
  for (std::size_t k = 0; k < body.rows.size(); k += 100) {
    const Vec3 W = body.vec(k, "W0");
    EXPECT_NEAR(body.at(k, "energy") - point.at(k, "energy"), 0.5 * W.dot(J.cwiseProduct(W)),
                1e-12 * (1.0 + std::abs(point.at(k, "energy"))));
  }
}

// A box at rest, tilted, with zero thrust: every body falls freely with g and nothing
// turns, so its lowest corner reaches the ground at sqrt(2 Δz/g), Δz from that corner
// (not from the centre, nor from the attachment points on the top face).
TEST(RigidBody, ATiltedBoxReachesTheGroundWithItsLowestCorner) {
  const std::string yaml =
      "name: box-drop\n"
      "duration: 3\n"
      "payload: {type: rigid-body, mass: 1.0, shape: {box: [0.8, 0.5, 0.3]},\n"
      "          attitude: [[0.8660254037844387, 0, 0.5], [0, 1, 0], [-0.5, 0, 0.8660254037844387]]}\n"
      "vehicles:\n"
      "  - {mass: 0.5, inertia: [0.01, 0.01, 0.02], link_length: 1, attachment: [0.4, 0.25, -0.15]}\n"
      "  - {mass: 0.5, inertia: [0.01, 0.01, 0.02], link_length: 1, attachment: [-0.4, 0.25, -0.15]}\n"
      "  - {mass: 0.5, inertia: [0.01, 0.01, 0.02], link_length: 1, attachment: [0, -0.25, -0.15]}\n"
      "controller: {type: open-loop, thrust: [0, 0, 0]}\n"
      "environment: {ground: {z: 2.0}}\n";
  const Scenario s = parse_scenario(yaml, "box-drop.yaml");
  Simulator sim(s);
  ASSERT_TRUE(sim.run());
  // The lowest corner: the largest z of R_0 (±0.4, ±0.25, ±0.15), 0.4·0.5 + 0.15·0.866.
  const double corner = 0.4 * 0.5 + 0.15 * 0.8660254037844387;
  const double t_c = std::sqrt(2.0 * (2.0 - corner) / s.gravity);
  const FlightOutcome f = sim.flight();
  EXPECT_EQ(f.result, FlightResult::crashed) << f.reason;
  EXPECT_NE(f.reason.find("the load reached the ground"), std::string::npos) << f.reason;
  // Bracketed to 1e-13 s (hybrid_step.cpp), as the point load's contact.
  EXPECT_NEAR(f.t, t_c, 1e-10);
  // A start with a corner on the ground is refused, though the centre is above it.
  EXPECT_THROW(Simulator(parse_scenario(yaml, "box-drop.yaml", {"environment.ground.z=0.3"})),
               SpecError);
}

// No silent surprise: a formation law on a rigid body held away from its centre says
// that it flies it as a point; at the centre (the point load's case) it says nothing.
TEST(RigidBody, AFormationLawOnABodyHeldOffItsCentreWarns) {
  const std::vector<std::string> body = {"duration=0.05", "payload.type=rigid-body",
                                         "payload.inertia=[0.01, 0.01, 0.02]"};
  const auto says = [](const Simulator& sim) {
    for (const std::string& w : sim.warnings())
      if (w.find("flies the rigid-body load as a point") != std::string::npos) return true;
    return false;
  };
  auto off = body;
  off.push_back("vehicles.1.attachment=[0.1, 0, 0]");
  Simulator at_centre(load_scenario_file(testing::scenario_path("paper-relative-n4"), body));
  Simulator held_off(load_scenario_file(testing::scenario_path("paper-relative-n4"), off));
  ASSERT_TRUE(at_centre.run());
  ASSERT_TRUE(held_off.run());
  EXPECT_FALSE(says(at_centre));
  EXPECT_TRUE(says(held_off));
}

}  // namespace
}  // namespace multilift

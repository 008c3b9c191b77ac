// Rotors: the allocation A against the geometry it comes from, the mixer's priorities
// and limits, the motor lag against its exact solution, and what the Simulator logs
// (docs/model.md §8).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "multilift/model/actuation.hpp"
#include "multilift/model/rotors.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/format.hpp"
#include "support.hpp"

namespace multilift {
namespace {

RotorParameters typical(RotorParameters::Layout layout = RotorParameters::Layout::x) {
  RotorParameters p;
  p.layout = layout;
  p.arm_length = 0.2;
  p.thrust_min = 0.5;
  p.thrust_max = 6.0;
  p.torque_coefficient = 0.016;
  return p;
}

Vec4 wrench(double f, const Vec3& M) {
  return Vec4(f, M.x(), M.y(), M.z());
}

TEST(Rotors, AllocationIsTheSumOfTheRotorsForcesAndTorques) {
  // f = Σ T_k and M = Σ r_k × (-T_k e3) + s_k c_τ T_k e3, from each rotor's position,
  // built here from the geometry rather than from the formula in rotors.cpp.
  for (const auto layout : {RotorParameters::Layout::x, RotorParameters::Layout::plus}) {
    const RotorParameters p = typical(layout);
    const Rotors r(p);
    const double first = layout == RotorParameters::Layout::x ? 45.0 : 0.0;
    for (int k = 0; k < 4; ++k) {
      const double a = (first + 90.0 * k) * std::numbers::pi / 180.0;
      const Vec3 rk = p.arm_length * Vec3(std::cos(a), std::sin(a), 0.0);
      const Vec3 M = rk.cross(-e3) + (k % 2 == 0 ? 1.0 : -1.0) * p.torque_coefficient * e3;
      EXPECT_DOUBLE_EQ(r.allocation()(0, k), 1.0);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.allocation()(1 + c, k), M[c], 1e-15);
    }
    EXPECT_LT((r.allocation() * r.inverse() - Mat4::Identity()).norm(), 1e-12);
  }
}

TEST(Rotors, MixingThenUnmixingIsTheIdentityWithinTheLimits) {
  // Commands drawn as A T for T inside the limits are reproduced exactly: the error is
  // rounding in a 4×4 solve, ~1e-15 relative to thrusts of a few newtons.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.5, 6.0);
  for (const auto layout : {RotorParameters::Layout::x, RotorParameters::Layout::plus}) {
    const Rotors r(typical(layout));
    for (int trial = 0; trial < 1000; ++trial) {
      // Drawn last coordinate first, as GCC evaluates the arguments (support.hpp, draw3).
      const double T3 = U(rng), T2 = U(rng), T1 = U(rng), T0 = U(rng);
      const Vec4 T(T0, T1, T2, T3);
      const Vec4 w = r.allocation() * T;
      const Mix m = r.mix(w[0], w.tail<3>());
      EXPECT_LT((wrench(m.f, m.M) - w).norm(), 1e-12);
      EXPECT_LT((m.T - T).norm(), 1e-12);
    }
  }
}

TEST(Rotors, ThrustsNeverLeaveTheirLimits) {
  std::mt19937 rng(6);
  std::normal_distribution<double> N(0.0, 1.0);
  const RotorParameters p = typical();
  const Rotors r(p);
  for (int trial = 0; trial < 20000; ++trial) {
    const double scale = std::pow(10.0, 3.0 * std::abs(N(rng)));      // up to ~1e9
    const Vec3 M_c = scale * testing::draw3([&] { return N(rng); });  // the second argument first
    const Mix m = r.mix(12.0 + scale * N(rng), M_c);
    EXPECT_GE(m.T.minCoeff(), p.thrust_min);
    EXPECT_LE(m.T.maxCoeff(), p.thrust_max);
    double f;
    Vec3 M;
    r.unmix(m.T, f, M);
    EXPECT_EQ(f, m.f);
    EXPECT_EQ(M, m.M);
  }
}

// The largest yaw moment the rotors give, with everything else as in the mix: found
// by bisection over commands, independently of the mixer's algebra.
TEST(Rotors, YawIsGivenUpFirst) {
  const RotorParameters p = typical();
  const Rotors r(p);
  // Thrust and roll/pitch that fit, with a yaw that does not.
  const Vec3 M(0.3, -0.2, 5.0);
  const Mix m = r.mix(14.0, M);
  EXPECT_TRUE(m.saturated);
  EXPECT_NEAR(m.f, 14.0, 1e-12);
  EXPECT_NEAR(m.M.x(), 0.3, 1e-12);
  EXPECT_NEAR(m.M.y(), -0.2, 1e-12);
  EXPECT_GT(m.M.z(), 0.0);
  EXPECT_LT(m.M.z(), 5.0);
  // The yaw kept is the most that fits: a little more puts a rotor outside.
  const Vec4 more = r.inverse() * wrench(14.0, Vec3(0.3, -0.2, m.M.z() * (1.0 + 1e-9)));
  EXPECT_TRUE(more.minCoeff() < p.thrust_min || more.maxCoeff() > p.thrust_max);
  // A rotor is at a limit.
  EXPECT_TRUE((m.T.array() <= p.thrust_min + 1e-12).any() ||
              (m.T.array() >= p.thrust_max - 1e-12).any());
}

TEST(Rotors, RollAndPitchComeBeforeThrust) {
  const RotorParameters p = typical();
  const Rotors r(p);
  // Near full thrust, roll needs room at the top: the thrust gives way, roll stays.
  const Mix high = r.mix(23.0, Vec3(0.8, 0.0, 0.0));
  EXPECT_NEAR(high.M.x(), 0.8, 1e-12);
  EXPECT_NEAR(high.M.y(), 0.0, 1e-12);
  EXPECT_LT(high.f, 23.0);
  // The thrust moved no more than it had to: the top rotor is at the limit, and any
  // higher collective thrust with this roll puts it above.
  EXPECT_NEAR(high.T.maxCoeff(), p.thrust_max, 1e-12);
  const Vec4 above = r.inverse() * wrench(high.f + 1e-9, Vec3(0.8, 0.0, 0.0));
  EXPECT_GT(above.maxCoeff(), p.thrust_max);
  // A negative thrust command: the rotors stay at least at thrust_min, roll kept.
  const Mix low = r.mix(-3.0, Vec3(0.0, 0.4, 0.0));
  EXPECT_NEAR(low.M.y(), 0.4, 1e-12);
  EXPECT_NEAR(low.T.minCoeff(), p.thrust_min, 1e-12);
  // More roll and pitch than the rotors can give at all: the thrust is kept, the
  // direction of (M_x, M_y) too, and its size is the largest that fits around the
  // thrust (3 N per rotor: 2.5 N down to thrust_min, 3 N up to thrust_max).
  const Vec3 big(40.0, -30.0, 0.0);
  const Mix over = r.mix(12.0, big);
  const Eigen::Vector2d got = over.M.head<2>(), want = big.head<2>();
  EXPECT_NEAR(over.f, 12.0, 1e-12);
  EXPECT_NEAR(got.normalized().dot(want.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(over.T.minCoeff(), p.thrust_min, 1e-12);
  // Any larger roll/pitch in that direction, at that thrust, leaves the limits.
  const Vec4 larger = r.inverse() * wrench(12.0, Vec3(over.M.x(), over.M.y(), 0.0) * (1 + 1e-9));
  EXPECT_LT(larger.minCoeff(), p.thrust_min);
}

TEST(Rotors, WithoutTorqueCoefficientYawIsIgnored) {
  RotorParameters p = typical();
  p.torque_coefficient = 0.0;
  const Rotors r(p);
  const Mix m = r.mix(12.0, Vec3(0.1, 0.2, 0.7));
  EXPECT_NEAR(m.f, 12.0, 1e-12);
  EXPECT_NEAR(m.M.x(), 0.1, 1e-12);
  EXPECT_NEAR(m.M.y(), 0.2, 1e-12);
  EXPECT_EQ(m.M.z(), 0.0);
}

TEST(Rotors, UnphysicalParametersAreRejected) {
  const auto rejects = [](auto change) {
    RotorParameters p = typical();
    change(p);
    EXPECT_THROW(Rotors{p}, std::invalid_argument);
  };
  rejects([](RotorParameters& p) { p.arm_length = 0.0; });
  rejects([](RotorParameters& p) { p.thrust_min = -1.0; });
  rejects([](RotorParameters& p) { p.thrust_max = p.thrust_min; });
  rejects([](RotorParameters& p) { p.torque_coefficient = -0.01; });
  rejects([](RotorParameters& p) { p.time_constant = std::nan(""); });
}

// A model of two vehicles, the second with lagged rotors, hanging from a free load.
std::shared_ptr<const Model> lagged_model(double tau) {
  ModelParameters p = testing::heterogeneous_model(2).parameters();
  RotorParameters r = typical();
  r.time_constant = tau;
  p.vehicles[1].rotors = r;
  return std::make_shared<Model>(p);
}

TEST(MotorLag, AddsFourStatesPerLaggedVehicle) {
  const auto model = lagged_model(0.03);
  EXPECT_EQ(model->space().coordinates(), StateSpace::standard(2)->coordinates() + 4);
  EXPECT_EQ(model->rotor_x(0), Model::npos);
  EXPECT_NE(model->rotor_x(1), Model::npos);
  EXPECT_EQ(lagged_model(0.0)->space().coordinates(), StateSpace::standard(2)->coordinates());
}

TEST(MotorLag, AStepCommandRisesAsOneMinusExp) {
  // From rest (T = 0) a constant command T_c gives T(t) = T_c (1 - exp(-t/τ)) exactly.
  // RK4's error on ẏ = -y/τ over the run is at most about (h/τ)⁴/120 · T_c / e: with
  // h = 1e-4 s and τ = 0.03 s that is ~4e-13 N, far inside the 1e-9 N asked.
  const double tau = 0.03;
  const auto model = lagged_model(tau);
  Inputs u(2);
  u.vehicles[1].f = 10.0;
  u.vehicles[1].M = Vec3(0.05, -0.02, 0.01);
  const Vec4 Tc = model->rotors(1)->mix(10.0, u.vehicles[1].M).T;
  for (const char* method : {"rkmk4", "rk4"}) {
    State x0(model->space_ptr());
    x0.y() = Vec3::Zero();
    Simulator sim(model, std::make_unique<testing::ConstantInputs>(u), x0, method, {0.2, 1e-4, 1});
    double worst = 0.0;
    while (sim.steps() < sim.scenario_steps()) {
      ASSERT_TRUE(sim.step());
      const Vec4 T = rotor_thrusts(*model, sim.state(), 1);
      const Vec4 exact = Tc * (1.0 - std::exp(-sim.time() / tau));
      worst = std::max(worst, (T - exact).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-9) << method;
    RecordProperty(std::string("worst_") + method, sci_text(worst));
  }
}

TEST(MotorLag, TheThrustThatActsIsTheRotorsState) {
  const auto model = lagged_model(0.05);
  State x(model->space_ptr());
  Eigen::Map<Vec4>(x.data() + model->rotor_x(1)) = Vec4(1.0, 2.0, 3.0, 4.0);
  Inputs u(2);
  u.vehicles[1].f = 8.0;
  Actuation act(2);
  std::vector<double> field(model->space().algebra(), 0.0);
  actuate(*model, x, u, act, field.data());
  double f;
  Vec3 M;
  model->rotors(1)->unmix(Vec4(1.0, 2.0, 3.0, 4.0), f, M);
  EXPECT_EQ(act.applied.vehicles[1].f, f);
  EXPECT_EQ(act.applied.vehicles[1].M, M);
  const Vec4 Tc = model->rotors(1)->mix(8.0, Vec3::Zero()).T;
  const Vec4 rate = Eigen::Map<const Vec4>(field.data() + model->rotor_a(1));
  EXPECT_LT((rate - (Tc - Vec4(1.0, 2.0, 3.0, 4.0)) / 0.05).norm(), 1e-14);
  // Vehicle 0 has no rotors: its command acts as it is.
  EXPECT_EQ(act.applied.vehicles[0].f, u.vehicles[0].f);
}

TEST(MotorLag, TheSimplifiedModelLimitsOnlyTheMagnitude) {
  ModelParameters p = testing::heterogeneous_model(1).parameters();
  p.vehicles[0].rotors = typical();
  const Model model(p);
  Inputs u(1);
  u.vehicles[0].thrust_is_vector = true;
  u.vehicles[0].u = Vec3(30.0, 0.0, -40.0);  // |u| = 50 N > 4 · 6 N
  Actuation act(1);
  actuate(model, State(model.space_ptr()), u, act, nullptr);
  EXPECT_NEAR(act.applied.vehicles[0].u.norm(), 24.0, 1e-12);
  EXPECT_NEAR(act.applied.vehicles[0].u.normalized().dot(u.vehicles[0].u.normalized()), 1.0, 1e-15);
  EXPECT_TRUE(act.saturated[0]);
  u.vehicles[0].u = Vec3(0.0, 0.0, -10.0);  // inside [4 · 0.5, 4 · 6]
  actuate(model, State(model.space_ptr()), u, act, nullptr);
  EXPECT_EQ(act.applied.vehicles[0].u, u.vehicles[0].u);
  EXPECT_FALSE(act.saturated[0]);
}

TEST(Rotors, TheLargestMomentIsTheLargestWithinTheLimits) {
  // In both layouts opposite pairs of rotors at T_max and T_min make |M| = √2 d
  // (T_max - T_min) about a diagonal axis (their yaw torques cancel); with c_τ small
  // beside d no corner makes more. No thrusts drawn within the limits exceed it.
  for (const auto layout : {RotorParameters::Layout::x, RotorParameters::Layout::plus}) {
    const RotorParameters p = typical(layout);
    const Rotors r(p);
    EXPECT_NEAR(r.largest_moment(), std::sqrt(2.0) * p.arm_length * (p.thrust_max - p.thrust_min),
                1e-12);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> T(p.thrust_min, p.thrust_max);
    for (int trial = 0; trial < 2000; ++trial) {
      double f;
      Vec3 M;
      r.unmix(Vec4(T(rng), T(rng), T(rng), T(rng)), f, M);
      EXPECT_LE(M.norm(), r.largest_moment());
    }
  }
}

}  // namespace
}  // namespace multilift

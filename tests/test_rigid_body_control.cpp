// The full-pose controller of a rigid-body load (docs/model.md §16): its feedforward
// terms against finite differences along its own closed loop, convergence of a triangle
// on three vehicles and a box on four from offset and tilted starts, and the settings
// it refuses.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "scenario_run.hpp"
#include "rigid_start.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

// A triangle (n = 3: the vertices of an equilateral plate of side 0.6 m) or a box
// (n = 4: the corners of its 0.8 × 0.5 m top face, 0.1 m above the centre); vehicles of
// the paper's mass and inertia, links of different lengths.
Model carried(std::size_t n) {
  ModelParameters p;
  p.m_y = n == 3 ? 0.6 : 0.8;
  p.rigid_body = true;
  p.J_0 = n == 3 ? Mat3(Vec3(0.009, 0.009, 0.018).asDiagonal())
                 : Mat3(Vec3(0.02, 0.045, 0.058).asDiagonal());
  const double l[4] = {0.9, 1.1, 1.0, 1.2};
  for (std::size_t i = 0; i < n; ++i) {
    VehicleParameters v;
    v.m = 0.755;
    v.J = Vec3(0.0820, 0.0845, 0.1377).asDiagonal();
    v.l = l[i];
    if (n == 3) {
      const double a = 2.0 * std::numbers::pi * static_cast<double>(i) / 3.0;
      v.rho = 0.6 / std::sqrt(3.0) * Vec3(std::cos(a), std::sin(a), 0.0);
    } else {
      v.rho = Vec3(i < 2 ? 0.4 : -0.4, i % 3 == 0 ? 0.25 : -0.25, -0.1);
    }
    p.vehicles.push_back(v);
  }
  return Model(p);
}

ControllerConfig rigid_config(std::size_t n) {
  ControllerConfig c;
  c.formation = Formation::rigid_body;
  c.b1.assign(n, e1);
  return c;
}


}  // namespace

// docs/model.md §16: ω_id, ω̇_id, Ω_ci and Ω̇_ci are the time derivatives along the law's own
// closed loop, that of the simplified model (u_i applied as the thrust vector). Simulate
// it on the rigid-body plant (the paper's trajectory, from the tilted start) and compare
// each term at t0 = 0.6 s with 4th-order central differences of the lower-order terms,
// Δ = 2e-3 s: truncation Δ⁴ f⁽⁵⁾/30 and rounding 1e-16/Δ both stay below 1e-8 relative,
// as in test_controller.cpp; the bound is 1e-6. The triangle and the box level (R_0d = I),
// and the triangle with R_0d(t) tilted and turning (its derivatives enter (16.1), (16.3)).
TEST(RigidBodyControl, FeedforwardMatchesFiniteDifferencesAlongTheClosedLoop) {
  for (int variant = 0; variant < 3; ++variant) {
    const std::size_t n = variant == 1 ? 4 : 3;
    const Model model = carried(n);
    ControllerConfig c = rigid_config(n);
    c.b1_rate = -0.4;  // b_1i(t) turning: its derivatives enter Ω_c and Ω̇_c
    c.model = AttitudeModel::simplified;
    std::unique_ptr<Reference> paper = paper_reference();
    if (variant == 2) paper->set_attitude(LoadAttitude(exp_so3(Vec3(0.25, -0.1, 0.6)), 0.7));
    auto reference = std::shared_ptr<const Reference>(std::move(paper));
    GeometricController loop(model, c, reference);
    ControllerConfig c_full = c;
    c_full.model = AttitudeModel::full;
    GeometricController full(model, c_full, reference);
    const double h = 1e-4, t0 = 0.6, delta = 2e-3;
    const std::vector<ControlOutput> out =  // at t0 + (j - 2) Δ
        outputs_around(model, loop, full, tilted_start(model), h, t0, 20);
    // The load is still turning and off its reference at t0: the load's terms enter.
    ASSERT_GT(out[2].e_R0.norm(), 1e-3) << n;
    ASSERT_GT(out[2].e_Omega0.norm(), 1e-3) << n;
    for (std::size_t i = 0; i < n; ++i) {
      const VehicleControl& v = out[2].vehicles[i];
      const FeedforwardDifferences d = feedforward_differences(out, i, delta);
      EXPECT_LT(d.omega_d, 1e-6) << "ω_d, n " << n << " vehicle " << i;
      EXPECT_LT(d.omega_d_dot, 1e-6) << "ω̇_d, n " << n << " vehicle " << i;
      EXPECT_LT(d.Omega_c, 1e-6) << "Ω_c, n " << n << " vehicle " << i;
      EXPECT_LT(d.Omega_c_dot, 1e-6) << "Ω̇_c, n " << n << " vehicle " << i;
      // The terms are not trivially small here: the comparison means something.
      EXPECT_GT(v.omega_d_dot.norm(), 1e-2);
      EXPECT_GT(v.Omega_c_dot.norm(), 1e-2);
    }
  }
}

// At rest on the reference with the links along q_id and u_i applied, nothing moves: the
// distribution (16.4) carries the weight with no moment, and (16.6) holds each vehicle.
TEST(RigidBodyControl, HoverOnTheReferenceIsAnEquilibrium) {
  for (std::size_t n : {3u, 4u}) {
    const Model model = carried(n);
    auto reference = std::make_shared<HoverReference>(Vec3::Zero());
    ControllerConfig c = rigid_config(n);
    c.model = AttitudeModel::simplified;
    GeometricController law(model, c, reference);
    State x(model.space_ptr());
    ControlOutput out;
    law.compute(0.0, x, out);
    for (std::size_t i = 0; i < n; ++i) x.q(i) = out.vehicles[i].q_d;
    law.compute(0.0, x, out);
    // F_d is the weight, upward, at hover (e3 down).
    EXPECT_LT((out.F_d + model.m_y() * model.g() * e3).norm(), 1e-12);
    Inputs u(n);
    law.evaluate(0.0, x, u);
    Accelerations a(n);
    forward_dynamics(model, x, u, ExternalForces(n), a);
    // Sums of O(m g) terms: a few ulps of g.
    const double tol = 1e-13 * model.g();
    EXPECT_LT(a.y_ddot.norm(), tol) << n;
    EXPECT_LT(a.Omega0_dot.norm(), tol) << n;
    for (std::size_t i = 0; i < n; ++i) EXPECT_LT(a.omega_dot[i].norm(), tol) << n;
  }
}

// A desired attitude tilted by 0.3 rad and turning about e3 at 0.4 rad/s, reached from
// the tilted start: the load's pose errors fall to the integrator's (2e-12 as run; the
// decay as in the next test), bound 1e-8.
TEST(RigidBodyControl, ATurningTiltedAttitudeIsTracked) {
  const Model model = carried(3);
  auto reference = std::make_shared<HoverReference>(Vec3::Zero());
  const Mat3 R = exp_so3(Vec3(0.3, 0.0, 0.0));
  reference->set_attitude(LoadAttitude(R, 0.4));
  ControllerConfig c = rigid_config(3);
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3;
  const int steps = 25000;
  for (int k = 0; k < steps; ++k) integ->step(k * h, h, x, closed);
  ControlOutput out;
  law.compute(steps * h, x, out);
  std::printf("|e_x| %.2e, |e_R0| %.2e, |e_W0| %.2e\n", out.e_y.norm(), out.e_R0.norm(),
              out.e_Omega0.norm());
  EXPECT_LT(out.e_y.norm(), 1e-8);
  EXPECT_LT(out.e_R0.norm(), 1e-8);
  EXPECT_LT(out.e_Omega0.norm(), 1e-8);
  // R_0 is R_0d(t) itself, and turns at 0.4 rad/s about e3.
  const Mat3 Rz = exp_so3(Vec3(0.0, 0.0, 0.4 * steps * h));
  EXPECT_LT((x.R0() - Rz * R).norm(), 1e-8);
  EXPECT_LT((x.R0() * x.Omega0() - 0.4 * e3).norm(), 1e-8);
}

// The full model (vehicles with attitude, ε = 0.2) from the tilted start to a hover
// reference: position, attitude and the links converge. The closed loop is exponentially
// stable near the equilibrium, so its errors fall to rounding, and rkmk4's error at 1 ms
// vanishes with the motion. The slowest mode is the box's yaw under the default gains,
// sqrt(k_R0/J_zz) = 1.9 rad/s at ζ = 0.46, decaying at ζω ≈ 0.86/s: after 25 s,
// e^(-21) ≈ 5e-10 of its 0.5 rad start, 2e-10 as run; the bound 1e-8 leaves a factor 50.
TEST(RigidBodyControl, TriangleAndBoxConvergeInPositionAndAttitude) {
  for (std::size_t n : {3u, 4u}) {
    const Model model = carried(n);
    auto reference = std::make_shared<HoverReference>(Vec3::Zero());
    const ControllerConfig c = rigid_config(n);
    GeometricController law(model, c, reference);
    ClosedLoop closed(model, law);
    auto integ = make_integrator("rkmk4", model.space_ptr());
    State x = tilted_start(model);
    const double h = 1e-3;
    const int steps = 25000;
    double peak_attitude = 0.0;
    for (int k = 0; k < steps; ++k) {
      integ->step(k * h, h, x, closed);
      peak_attitude = std::max(peak_attitude, vee(0.5 * (x.R0() - x.R0().transpose())).norm());
    }
    ControlOutput out;
    law.compute(steps * h, x, out);
    std::printf("n = %zu: |e_x| %.2e, |e_v| %.2e, |e_R0| %.2e, |e_W0| %.2e, peak |e_R0| %.2f\n", n,
                out.e_y.norm(), out.e_ydot.norm(), out.e_R0.norm(), out.e_Omega0.norm(),
                peak_attitude);
    EXPECT_LT(out.e_y.norm(), 1e-8) << n;
    EXPECT_LT(out.e_ydot.norm(), 1e-8) << n;
    EXPECT_LT(out.e_R0.norm(), 1e-8) << n;
    EXPECT_LT(out.e_Omega0.norm(), 1e-8) << n;
    // R_0 → I itself, not only its error vector (which also vanishes at 180°).
    EXPECT_LT((x.R0() - Mat3::Identity()).norm(), 1e-8) << n;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_LT(out.vehicles[i].e_q.norm(), 1e-8) << n << " " << i;
      EXPECT_LT(out.vehicles[i].e_omega.norm(), 1e-8) << n << " " << i;
    }
  }
}

namespace {

std::string refused(const std::vector<std::string>& sets) {
  try {
    (void)load_scenario_file(scenario_path("rigid-triangle-n3"), sets);
  } catch (const SpecError& e) {
    return e.key() + ": " + e.message();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RigidBodyControl, AttachmentsOnALineAndPointLoadsAreRefused) {
  EXPECT_EQ(refused({}), "");  // the shipped scenario itself loads
  // Three attachments on one line: no moment about it.
  const std::string line =
      refused({"vehicles.1.attachment=[0.3, 0, 0]", "vehicles.2.attachment=[-0.3, 0, 0]",
               "vehicles.3.attachment=[0, 0, 0]"});
  EXPECT_NE(line.find("vehicles.3.attachment"), std::string::npos) << line;
  EXPECT_NE(line.find("on one line"), std::string::npos) << line;
  // All at the centre.
  const std::string point =
      refused({"vehicles.1.attachment=[0, 0, 0]", "vehicles.2.attachment=[0, 0, 0]",
               "vehicles.3.attachment=[0, 0, 0]"});
  EXPECT_NE(point.find("vehicles.3.attachment"), std::string::npos) << point;
  EXPECT_NE(point.find("at one point"), std::string::npos) << point;
  // A point load.
  std::string load;
  try {
    (void)parse_scenario(
        "duration: 1\n"
        "payload: {mass: 0.6}\n"
        "vehicles:\n"
        "  - {mass: 0.755, inertia: [0.082, 0.0845, 0.1377], link_length: 1}\n"
        "  - {mass: 0.755, inertia: [0.082, 0.0845, 0.1377], link_length: 1}\n"
        "  - {mass: 0.755, inertia: [0.082, 0.0845, 0.1377], link_length: 1}\n"
        "controller: {type: rigid-body}\n",
        "point.yaml");
  } catch (const SpecError& e) {
    load = e.key() + ": " + e.message();
  } catch (const std::exception& e) {
    load = e.what();
  }
  EXPECT_NE(load.find("controller.type"), std::string::npos) << load;
  EXPECT_NE(load.find("payload.type: rigid-body"), std::string::npos) << load;
  // The same in code, from the model.
  ModelParameters p = carried(3).parameters();
  for (auto& v : p.vehicles) v.rho.y() = 0.0;
  const Model flat(p);
  auto reference = std::make_shared<HoverReference>(Vec3::Zero());
  try {
    GeometricController law(flat, rigid_config(3), reference);
    ADD_FAILURE() << "collinear attachments accepted";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "vehicles.3.attachment");
  }
  ModelParameters q = p;
  q.rigid_body = false;
  q.J_0 = Mat3::Zero();
  for (auto& v : q.vehicles) v.rho = Vec3::Zero();
  EXPECT_THROW(GeometricController(Model(q), rigid_config(3), reference), SpecError);
}

// The shipped scenario converges: the load's pose within 1e-6 at 20 s (1e-12 as run:
// the decay of TriangleAndBoxConverge..., at the scenario's gains).
TEST(RigidBodyControl, TheShippedTriangleSettles) {
  const ScenarioRun r = run_scenario("rigid-triangle-n3");
  ASSERT_FALSE(r.rows.empty());
  const std::size_t last = r.rows.size() - 1;
  EXPECT_LT(r.at(last, "e_y"), 1e-6);
  EXPECT_LT(r.vec(last, "eR0").norm(), 1e-6);
  EXPECT_LT(r.vec(last, "eW0").norm(), 1e-6);
  EXPECT_GT(r.vec(0, "eR0").norm(), 0.1);  // it started tilted
}

// Tracking a moving reference (a circle of 1 m at 0.6 rad/s) with the full model: the
// exact feedforward lets the errors fall to the integrator's, 8e-13 m in position as run
// (rkmk4 at 1 ms on the vehicles' fast attitude loop leaves 1e-9 rad/s in e_Ω): the bound
// 1e-9 leaves a factor 1000. Without it (feedforward: none) the load lags by 0.46 m.
TEST(RigidBodyControl, ExactFeedforwardTracksACircleToTheIntegratorsError) {
  const std::vector<std::string> circle = {
      "reference={type: circle, radius: 1.0, angular_rate: 0.6, ramp: 3}", "duration=30"};
  const ScenarioRun exact = run_scenario("rigid-triangle-n3", circle);
  const std::size_t last = exact.rows.size() - 1;
  EXPECT_LT(exact.at(last, "e_y"), 1e-9);
  EXPECT_LT(exact.vec(last, "eR0").norm(), 1e-9);
  EXPECT_LT(exact.vec(last, "eW0").norm(), 1e-9);
  std::vector<std::string> none = circle;
  none.push_back("controller.feedforward=none");
  const ScenarioRun dropped = run_scenario("rigid-triangle-n3", none);
  EXPECT_GT(dropped.at(dropped.rows.size() - 1, "e_y"), 1e-2);
}

namespace multilift {
namespace {

using testing::ScenarioRun;
using testing::run_scenario;

// The largest of a column over every logged row, and the largest |eR0|.
double largest(const ScenarioRun& r, const std::string& column) {
  double m = 0.0;
  for (std::size_t k = 0; k < r.rows.size(); ++k) m = std::max(m, std::abs(r.at(k, column)));
  return m;
}
double smallest_tension(const ScenarioRun& r, std::size_t n) {
  double m = INFINITY;
  for (std::size_t k = 0; k < r.rows.size(); ++k)
    for (std::size_t i = 1; i <= n; ++i) m = std::min(m, r.at(k, "tension" + std::to_string(i)));
  return m;
}

// The shipped scenarios on cables: each keeps every cable taut (no slack row, tensions
// above 1 N, the load's weight shared), and ends on its reference in position and
// attitude. The bounds are those of the claims in the scenarios' comments: on the
// reference to 1e-8 (the converged errors are rounding, 1e-13, and the slowest mode, the
// yaw of the six-vehicle box under its gains, has decayed to 1e-7 rad or better).
TEST(RigidBodyControl, TheShippedCableScenariosKeepTheirCablesTautAndSettle) {
  struct Case {
    const char* name;
    std::size_t n;
    double attitude;  // bound on |eR0| at the end
  };
  for (const Case c : {Case{"rigid-triangle-n3-cables-waypoints", 3, 1e-8},
                       Case{"rigid-box-n4-cables-yaw", 4, 1e-8},
                       Case{"rigid-box-n6-cables-circle", 6, 1e-6}}) {
    const ScenarioRun r = run_scenario(c.name);
    ASSERT_TRUE(r.outcome.ok) << c.name << ": " << r.outcome.error;
    const std::size_t last = r.rows.size() - 1;
    for (std::size_t i = 1; i <= c.n; ++i)
      EXPECT_EQ(largest(r, "slack" + std::to_string(i)), 0.0) << c.name << " cable " << i;
    EXPECT_GT(smallest_tension(r, c.n), 1.0) << c.name;
    EXPECT_LT(r.at(last, "e_y"), 1e-8) << c.name;
    EXPECT_LT(r.vec(last, "eR0").norm(), c.attitude) << c.name;
  }
  // Exact feedforward along the waypoints: on the path from the start, to rounding, in
  // position and in the yaw the points give (the largest |e_y| over the run is 2e-14 m,
  // of |e_R0| 7e-14 as run; 1e-10 leaves a wide margin), and the load did turn.
  const ScenarioRun wp = run_scenario("rigid-triangle-n3-cables-waypoints");
  EXPECT_LT(largest(wp, "e_y"), 1e-10);
  double attitude_error = 0.0, yaw = 0.0;
  for (std::size_t k = 0; k < wp.rows.size(); ++k) {
    attitude_error = std::max(attitude_error, wp.vec(k, "eR0").norm());
    yaw = std::max(yaw, std::atan2(wp.at(k, "R0_21"), wp.at(k, "R0_11")));
  }
  EXPECT_LT(attitude_error, 1e-10);
  EXPECT_GT(yaw, 0.5);  // toward the second point's 0.8 rad
  // It ends at the last point, at its yaw (the duration covers the whole path).
  const std::size_t end = wp.rows.size() - 1;
  EXPECT_LT((wp.vec(end, "y") - Vec3(6.0, 0.0, -0.5)).norm(), 1e-8);
  EXPECT_NEAR(std::atan2(wp.at(end, "R0_21"), wp.at(end, "R0_11")), 0.5, 1e-8);
}

// The paper's start with a square plate: a violent transient, then the reference.
TEST(RigidBodyControl, ThePapersVehiclesSettleTheirPlateOnThePapersReference) {
  const ScenarioRun r = run_scenario("rigid-plate-paper-n4");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const std::size_t last = r.rows.size() - 1;
  EXPECT_GT(largest(r, "e_y"), 0.5);  // it starts 1 m off the reference
  EXPECT_LT(r.at(last, "e_y"), 1e-8);
  // The yaw is still decaying at 10 s (3.8e-5 rad as run, by half every 0.9 s or so).
  EXPECT_LT(r.vec(last, "eR0").norm(), 1e-4);
}

}  // namespace
}  // namespace multilift

namespace {

// carried(n) with the integral terms' states in its state space (§17).
Model carried_with_integral(std::size_t n, const ControllerConfig& c) {
  ModelParameters p = carried(n).parameters();
  p.controller_blocks = controller_blocks(c, n);
  return Model(p);
}

struct IntegralRun {
  State x;
  ControlOutput out;
};

// The triangle or the box from the tilted start, hovering at the origin against a
// constant force and moment on the load (and forces on the vehicles), for `seconds`.
IntegralRun hover_against(std::size_t n, const ControllerConfig& c, const Vec3& force,
                          const Vec3& moment, const std::vector<Vec3>& on_vehicles,
                          double seconds) {
  const Model model = carried_with_integral(n, c);
  auto reference = std::make_shared<HoverReference>(Vec3::Zero());
  GeometricController law(model, c, reference);
  DisturbancePipeline forces(n);
  forces.add(std::make_unique<ConstantForces>(force, on_vehicles, moment));
  ClosedLoop closed(model, law, &forces);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x(model.space_ptr());
  const State start = tilted_start(carried(n));
  std::copy(start.data(), start.data() + start.space().coordinates(), x.data());
  const double h = 2e-3;
  const int steps = static_cast<int>(std::lround(seconds / h));
  for (int k = 0; k < steps; ++k) integ->step(k * h, h, x, closed);
  IntegralRun r{x, {}};
  law.compute(steps * h, x, r.out);
  return r;
}

}  // namespace

// docs/model.md §17: the integral terms' signs. A constant force Δ_y on the load
// (inertial) and a constant moment Δ_R0 on it (body frame): with the estimates, the load
// settles at the reference with R_0 = I and the estimates converge to Δ_y and Δ_R0. The
// estimates are the controller's states, integrated with the plant (ClosedLoop). The
// gains are the defaults (§17). Measured, the slowest mode is the load attitude's
// integral, decaying at about 0.033/s (4.7e-6 N m off at 300 s, 3.2e-8 at 450 s): after
// 450 s the estimates are within 1e-7 of the disturbance, and the bound is the 1e-6 of
// docs/model.md §17, a factor 30 above what is measured.
TEST(RigidBodyControl, IntegralTermsConvergeToAConstantForceAndMoment) {
  for (std::size_t n : {3u}) {
    ControllerConfig c = rigid_config(n);
    c.has_integral = true;
    const Vec3 force(0.8, -0.5, 0.6), moment(0.05, -0.04, 0.03);
    const IntegralRun r =
        hover_against(n, c, force, moment, std::vector<Vec3>(n, Vec3::Zero()), 450.0);
    const ControlOutput& out = r.out;
    std::printf("n = %zu: |e_x| %.2e, |e_R0| %.2e, |Dhat_y - D| %.2e, |Dhat_R0 - D| %.2e\n", n,
                out.e_y.norm(), out.e_R0.norm(), (out.Dhat_y - force).norm(),
                (out.Dhat_R0 - moment).norm());
    EXPECT_LT(out.e_y.norm(), 1e-8) << n;
    EXPECT_LT((r.x.R0() - Mat3::Identity()).norm(), 1e-6) << n;
    EXPECT_LT((out.Dhat_y - force).norm(), 1e-6) << n;
    EXPECT_LT((out.Dhat_R0 - moment).norm(), 1e-6) << n;
    // The links' estimates take no part at rest: no force acts on the vehicles.
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 q = r.x.q(i), D = out.vehicles[i].Dhat;
      EXPECT_LT((D - D.dot(q) * q).norm(), 1e-6) << n << " vehicle " << i + 1;
    }
  }
}

// Without the integral terms the same force and moment leave the load off the
// reference, by far more than the bound above: what the terms remove.
TEST(RigidBodyControl, WithoutIntegralTermsAConstantForceLeavesAnOffset) {
  const std::size_t n = 3;
  ControllerConfig c = rigid_config(n);
  const Vec3 force(0.8, -0.5, 0.6), moment(0.05, -0.04, 0.03);
  const IntegralRun r =
      hover_against(n, c, force, moment, std::vector<Vec3>(n, Vec3::Zero()), 40.0);
  std::printf("without: |e_x| %.3f m, |e_R0| %.3f\n", r.out.e_y.norm(), r.out.e_R0.norm());
  EXPECT_GT(r.out.e_y.norm(), 1e-2);
  EXPECT_GT(r.out.e_R0.norm(), 1e-2);
}

// (17.4) The bound: a force beyond `limit` is estimated only up to it, and the estimate
// stays there (the outward part of its rate removed), however long it runs.
TEST(RigidBodyControl, AnIntegralEstimateStopsAtItsLimit) {
  const std::size_t n = 3;
  ControllerConfig c = rigid_config(n);
  c.has_integral = true;
  c.integral.limit = 0.5;
  const Vec3 force(0.8, -0.5, 0.6);
  const IntegralRun r =
      hover_against(n, c, force, Vec3::Zero(), std::vector<Vec3>(n, Vec3::Zero()), 60.0);
  std::printf("|Dhat_y| %.6f N against the bound 0.5 N, |e_x| %.3f m\n", r.out.Dhat_y.norm(),
              r.out.e_y.norm());
  // Within a step the estimate may pass the bound by what one step adds before the
  // projection acts at the next evaluation: h |rate| below 1e-3 · 1 N.
  EXPECT_LE(r.out.Dhat_y.norm(), 0.5 + 1e-3);
  EXPECT_GT(r.out.Dhat_y.norm(), 0.5 - 1e-3);
  EXPECT_GT(r.out.e_y.norm(), 1e-3);  // the rest is left as an offset
}

// The keys end to end: the shipped triangle with `controller.integral` (defaults) against
// `payload.external_force`, its law sampled at 100 Hz and held (the estimates' rates held
// with the inputs, §17) and its state measured with noise (which leaves the law's own
// states alone): the log carries the estimates, which start at 0 and approach the force,
// to 1e-2 of it by 60 s as run; the bound, a tenth, is far from the start (1). (With a
// moment as well, this triangle's gains, k_R0 = 0.1, leave its yaw and the yaw estimate
// swinging, §17.)
TEST(RigidBodyControl, IntegralTermsRunFromTheScenarioKeysWithAHoldAndSensing) {
  const ScenarioRun r = run_scenario(
      "rigid-triangle-n3", {"duration=60", "controller.integral.limit=0", "controller.rate=100",
                            "payload.external_force=[0.3, -0.2, 0.4]", "sensing.noise.y=1e-4",
                            "sensing.seed=3"});
  ASSERT_FALSE(r.rows.empty());
  const std::size_t last = r.rows.size() - 1;
  EXPECT_EQ(r.vec(0, "Dhat_y").norm(), 0.0);
  EXPECT_EQ(r.vec(0, "Dhat_R0").norm(), 0.0);
  const Vec3 force(0.3, -0.2, 0.4);
  std::printf("at 60 s: |Dhat_y - D| %.2e N, |Dhat_R0| %.2e N m, |e_x| %.2e m\n",
              (r.vec(last, "Dhat_y") - force).norm(), r.vec(last, "Dhat_R0").norm(),
              r.at(last, "e_y"));
  EXPECT_LT((r.vec(last, "Dhat_y") - force).norm(), force.norm() / 10.0);
  for (std::size_t i = 1; i <= 3; ++i)
    EXPECT_NO_THROW((void)r.column("Dhat" + std::to_string(i) + "_x")) << i;
}

// Sensing a rigid-body load (docs/model.md §11): noise on R_0 and Ω_0 reaches the law,
// whose errors then stay at the noise's level instead of falling to the integrator's
// (1e-12 noise-free as run); with the same seed the run repeats to the bit. On a point
// load the keys are refused.
TEST(RigidBodyControl, SensingNoiseOnTheLoadsAttitudeReachesTheLaw) {
  const std::vector<std::string> held = {"controller.rate=100", "sensing.seed=5"};
  std::vector<std::string> noisy = held;
  noisy.push_back("sensing.noise.R0=1e-3");
  noisy.push_back("sensing.noise.Omega0=1e-3");
  const ScenarioRun quiet = run_scenario("rigid-triangle-n3", held);
  const ScenarioRun a = run_scenario("rigid-triangle-n3", noisy);
  const ScenarioRun b = run_scenario("rigid-triangle-n3", noisy);
  const std::size_t last = a.rows.size() - 1;
  const double q = quiet.vec(last, "eR0").norm(), n = a.vec(last, "eR0").norm();
  std::printf("|e_R0| at 20 s: %.2e noise-free, %.2e with 1e-3 rad noise\n", q, n);
  EXPECT_LT(q, 1e-8);
  // The logged errors are recomputed at the true state; the noise moves the state the
  // law steers, by a fraction of σ at least (1e-5 of the 1e-3 here is far below it).
  EXPECT_GT(n, 1e-5);
  EXPECT_LT(n, 1e-1);
  EXPECT_EQ(a.rows, b.rows);
  try {
    (void)load_scenario_file(scenario_path("paper-relative-n4"),
                             {"controller.rate=100", "sensing.noise.R0=1e-3"});
    ADD_FAILURE() << "a point load's R0 noise was taken";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("sensing.noise.R0: applies to a rigid-body load only"),
              std::string::npos)
        << e.what();
  }
}

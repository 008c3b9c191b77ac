// Attitude gains sized to the vehicle (docs/model.md, "Attitude gains sized to the
// vehicle"): the closed attitude loop has the natural frequency and damping asked for,
// each vehicle of a team gets its own gains, and `auto` asks a 30° error for exactly the
// moment the rotors make.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"

using namespace multilift;

namespace {

const double pi = std::numbers::pi;

Mat3 about(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

std::string rows(const Mat3& R) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "[[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]]",
                R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return buf;
}

// One vehicle over a load at hover (link vertical, so R_c = I with b_1 = e1), its
// attitude R(0) off by `R0`, with `controller` lines after `type: relative`.
std::string one_vehicle(const std::string& inertia, const Mat3& R0, const std::string& controller,
                        double duration = 1.0) {
  return "name: attitude-step\nduration: " + std::to_string(duration) +
         "\nintegrator: {method: rkmk4, step: 1.0e-4}\n"
         "payload: {mass: 0.4}\n"
         "vehicles:\n"
         "  - mass: 0.755\n"
         "    inertia: " + inertia + "\n"
         "    link_length: 1.0\n"
         "    attitude: " + rows(R0) + "\n"
         "controller:\n  type: relative\n" + controller;
}

// The extrema of a sampled signal, refined by the parabola through each sample that is
// an extremum and its two neighbours: (time, value).
std::vector<std::pair<double, double>> extrema(const std::vector<double>& t,
                                               const std::vector<double>& x) {
  std::vector<std::pair<double, double>> out;
  for (std::size_t k = 1; k + 1 < x.size(); ++k) {
    const bool max = x[k] > x[k - 1] && x[k] >= x[k + 1];
    const bool min = x[k] < x[k - 1] && x[k] <= x[k + 1];
    if (!max && !min) continue;
    const double h = t[k + 1] - t[k];
    const double a = 0.5 * (x[k + 1] + x[k - 1]) - x[k], b = 0.5 * (x[k + 1] - x[k - 1]);
    const double s = -b / (2.0 * a);  // the vertex, in steps from t[k]
    out.emplace_back(t[k] + s * h, x[k] + b * s + a * s * s);
  }
  return out;
}

struct Measured {
  double natural_frequency, damping;
};

// ω_n and ζ of the response of e_R about `axis`: successive extrema of
// A e^{-ζ ω_n t} cos(ω_d t + φ) are π/ω_d apart and shrink by e^{-ζ ω_n π/ω_d}, so with
// δ their log ratio, ζ = δ / sqrt(π² + δ²) and ω_n = ω_d / sqrt(1 - ζ²).
Measured measure(const std::string& yaml, const Vec3& axis, std::size_t peaks) {
  const Scenario s = parse_scenario(yaml, "attitude-step.yaml");
  Simulator sim(s);
  GeometricController law(sim.model(), *geometric_config(s.controller),
                          make_reference(s.reference));
  ControlOutput out;
  std::vector<double> t, e;
  const double h = s.integrator.step;
  while (true) {
    law.compute(sim.time(), sim.state(), out);
    t.push_back(sim.time());
    e.push_back(out.vehicles[0].e_R.dot(axis));
    if (sim.time() > s.duration - 0.5 * h) break;
    if (!sim.step()) {
      ADD_FAILURE() << sim.error();
      break;
    }
  }
  const auto x = extrema(t, e);
  EXPECT_GE(x.size(), peaks + 1);
  if (x.size() < peaks + 1) return {0.0, 0.0};
  const double half_period = (x[peaks].first - x[0].first) / static_cast<double>(peaks);
  const double delta = std::log(std::abs(x[0].second / x[peaks].second)) / peaks;
  const double zeta = delta / std::sqrt(pi * pi + delta * delta);
  return {pi / half_period / std::sqrt(1.0 - zeta * zeta), zeta};
}

}  // namespace

// The loop (30) closes, at small angles and with the feedforward exact, as
// J ë = -(k_R/ε²) e - (k_Ω/ε) ė: sized as k_R = ε² ω_n² J_max, k_Ω = 2 ζ ε ω_n J_max, the
// axis of J_max has ω_n and ζ. The paper's vehicle's largest inertia is about b3 (yaw),
// where an error leaves the thrust direction, hence the links, untouched: the response
// is the linear one but for the sine of e_R (a relative 1e-7 at 1e-3 rad) and the
// integrator's error ((ω_n h)⁴ ≈ 1e-10 at h = 1e-4 s); the extrema, refined by
// parabolas over steps of ω_n h = 3e-3 rad, place the time to ~1e-7 s. 1e-5 bounds them all.
TEST(AttitudeGains, YawLoopHasTheAskedNaturalFrequencyAndDamping) {
  for (const double zeta : {0.15, 0.4}) {
    const Measured m = measure(
        one_vehicle("[0.0820, 0.0845, 0.1377]", about(e3, 1e-3),
                    "  gains: {attitude: {natural_frequency: 30, damping: " +
                        std::to_string(zeta) + "}}\n"),
        e3, 4);
    std::printf("yaw: asked 30 rad/s, damping %g; measured %.9g rad/s, %.9g\n", zeta,
                m.natural_frequency, m.damping);
    EXPECT_NEAR(m.natural_frequency / 30.0, 1.0, 1e-5) << "zeta " << zeta;
    EXPECT_NEAR(m.damping / zeta, 1.0, 1e-5) << "zeta " << zeta;
  }
}

// Where the largest inertia is about a tilting axis (b1), the tilt turns the thrust and
// the link answers, and R_c with it. The feedforward Ω_c, Ω̇_c follows u_i along the
// simplified model's loop, where the thrust is u_i itself, so it misses that answer:
// R_c turns at a rate c θ the law does not see, ė_R = e_Ω - c θ, which takes c/(2 ω_n)
// off ζ (and moves ω_n by a relative O(c/ω_n) as well). Measured at ω_n = 30, 60 and
// 120 rad/s, (ζ - ζ_measured) ω_n stays one rate c (about 10 rad/s here, the links'
// own loop), to 10 %, and ω_n approaches the asked one as c/ω_n falls: the sizing is
// that of the decoupled loop, which the coupling leaves as ω_n grows.
TEST(AttitudeGains, RollLoopApproachesTheAskedOneAsItOutrunsTheLinks) {
  std::vector<double> c, off;
  for (const double w : {30.0, 60.0, 120.0}) {
    const Measured m = measure(
        one_vehicle("[0.14, 0.08, 0.1]", about(e1, 1e-3),
                    "  gains: {attitude: {natural_frequency: " + std::to_string(w) +
                        ", damping: 0.2}}\n"),
        e1, 4);
    std::printf("roll: asked %g rad/s, damping 0.2; measured %.6g rad/s, %.6g\n", w,
                m.natural_frequency, m.damping);
    c.push_back((0.2 - m.damping) * w);
    off.push_back(std::abs(m.natural_frequency / w - 1.0));
  }
  for (std::size_t k = 1; k < c.size(); ++k) {
    EXPECT_NEAR(c[k] / c[0], 1.0, 0.1);
    EXPECT_LT(off[k], off[k - 1]);
  }
  EXPECT_GT(c[0], 0.0);
  EXPECT_LT(off[0], 0.05);
}

// The paper's gains (k_R = 9, k_Ω = 3 at ε = 0.2) are the sizing of the paper's vehicle
// (J_max = 0.1377 kg m²) at ω_n = sqrt(k_R/(ε² J_max)) = 40.4 rad/s and
// ζ = k_Ω/(2 ε ω_n J_max) = 1.35: sized back, they come out to rounding.
TEST(AttitudeGains, ThePaperGainsAreASizingOfThePaperVehicle) {
  ControllerConfig c;
  const double J_max = 0.1377, eps = c.gains.epsilon;
  const double w = std::sqrt(9.0 / (eps * eps * J_max)), zeta = 3.0 / (2.0 * eps * w * J_max);
  c.gains.has_attitude = true;
  c.gains.attitude = {false, w, zeta};
  const auto g =
      attitude_gains(c, {Vec3(0.0820, 0.0845, J_max).asDiagonal()}, {VehicleAuthority{}});
  ASSERT_EQ(g.size(), 1u);
  EXPECT_NEAR(g[0].k_R, 9.0, 1e-14 * 9.0);
  EXPECT_NEAR(g[0].k_Omega, 3.0, 1e-14 * 3.0);
  EXPECT_DOUBLE_EQ(g[0].J_max, J_max);
  EXPECT_EQ(g[0].source, "controller.gains.attitude");
}

namespace {

// (30) from the terms the law reports and the state, with the gains given.
Vec3 moment_of(const VehicleControl& v, const Mat3& R, const Vec3& Omega, const Mat3& J,
               double k_R, double k_Omega, double eps) {
  const Vec3 Omega_c_body = R.transpose() * v.R_c * v.Omega_c;
  return -(k_R / (eps * eps)) * v.e_R - (k_Omega / eps) * v.e_Omega + Omega.cross(J * Omega) -
         J * (Omega.cross(Omega_c_body) - R.transpose() * v.R_c * v.Omega_c_dot);
}

void expect_moments(const Scenario& s, const std::vector<std::pair<double, double>>& gains) {
  Simulator sim(s);
  const ControllerConfig& c = *geometric_config(s.controller);
  GeometricController law(sim.model(), c, make_reference(s.reference));
  ControlOutput out;
  law.compute(0.0, sim.state(), out);
  const State& x = sim.state();
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const VehicleControl& v = out.vehicles[i];
    const Vec3 M = moment_of(v, x.R(i), x.Omega(i), sim.model().J(i), gains[i].first,
                             gains[i].second, c.gains.epsilon);
    // The same terms in another order: rounding, relative to the largest term.
    const double scale = std::max({(gains[i].first / 0.04) * v.e_R.norm(), M.norm(), 1e-3});
    EXPECT_LT((v.M - M).norm(), 1e-12 * scale) << "vehicle " << i + 1 << ": " << v.M.transpose()
                                               << " against " << M.transpose();
    EXPECT_GT(v.M.norm(), 1e-3) << "vehicle " << i + 1;  // a state with a moment to check
  }
}

}  // namespace

// Three unlike vehicles: the first sized by controller.gains.attitude, the second with
// its own k_R, k_Omega, the third with its own sizing. At a state with attitude errors
// and body rates, each commanded moment is (30) with that vehicle's gains (in SSE2
// builds vehicle 3 sits in a pair of its own, in AVX builds all three in one group).
TEST(AttitudeGains, EachVehicleOfAnUnlikeTeamGetsItsOwnGains) {
  const std::string yaml =
      "name: unlike\nduration: 0.01\n"
      "payload: {mass: 0.4}\n"
      "vehicles:\n"
      "  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0,\n"
      "     link_direction: {theta: 0, phi: 35}, body_rate: [0.2, -0.1, 0.3],\n"
      "     attitude: " + rows(about(Vec3(1, 2, 0), 0.3)) + "}\n"
      "  - {mass: 0.6, inertia: [0.012, 0.012, 0.02], link_length: 0.8,\n"
      "     link_direction: {theta: 120, phi: 25}, body_rate: [-0.4, 0.1, 0.0],\n"
      "     attitude: " + rows(about(Vec3(0, 1, 1), -0.2)) + ",\n"
      "     gains: {k_R: 0.05, k_Omega: 0.02}}\n"
      "  - {mass: 0.9, inertia: [0.03, 0.05, 0.04], link_length: 1.2,\n"
      "     link_direction: {theta: 240, phi: 30}, body_rate: [0.1, 0.5, -0.2],\n"
      "     attitude: " + rows(about(Vec3(1, 0, 1), 0.25)) + ",\n"
      "     gains: {attitude: {natural_frequency: 12, damping: 0.9}}}\n"
      "controller:\n  type: relative\n"
      "  gains: {attitude: {natural_frequency: 20, damping: 0.7}}\n"
      "  formation:\n"
      "    - {theta: 0, phi: 30}\n    - {theta: 120, phi: 30}\n    - {theta: 240, phi: 30}\n";
  const Scenario s = parse_scenario(yaml, "unlike.yaml");
  const double eps = geometric_config(s.controller)->gains.epsilon;
  expect_moments(s, {{eps * eps * 400.0 * 0.1377, 2.0 * 0.7 * eps * 20.0 * 0.1377},
                     {0.05, 0.02},
                     {eps * eps * 144.0 * 0.05, 2.0 * 0.9 * eps * 12.0 * 0.05}});
}

// The rigid-body controller takes the same per-vehicle gains (its attitude law is
// (27)-(30) as well).
TEST(AttitudeGains, TheRigidBodyControllerTakesPerVehicleGains) {
  const Scenario s = load_scenario_file(
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/rigid-triangle-n3.yaml",
      {"vehicles.2.gains={k_R: 1.5, k_Omega: 0.7}",
       "vehicles.3.gains={attitude: {natural_frequency: 25, damping: 0.6}}"});
  const ControllerConfig& c = *geometric_config(s.controller);
  const double eps = c.gains.epsilon, J3 = s.vehicles[2].inertia.diagonal().maxCoeff();
  ASSERT_TRUE(s.vehicles[2].inertia.isDiagonal());
  expect_moments(s, {{c.gains.k_R, c.gains.k_Omega},
                     {1.5, 0.7},
                     {eps * eps * 625.0 * J3, 2.0 * 0.6 * eps * 25.0 * J3}});
}

// auto: a 30° attitude error at rest (Ω = 0, and no feedforward, so Ω_c = Ω̇_c = 0) asks
// (30) for M = -(k_R/ε²) e_R with |e_R| = sin 30°: exactly the largest moment the rotors
// make at every thrust from f_h cos 30° to the hover thrust f_h = (m_i + m_y/n) g (the f
// of (29) at a 30° error is between, f_h cos 30° where b3 is 30° off), to rounding, about
// any axis; and the rotors make it, with that thrust, within their limits. Before, the sizing took
// f_h alone: the command of the 30° error was beyond what the rotors make at f_h cos 30°, and the
// mixer saturated.
TEST(AttitudeGains, AutoAsksThirtyDegreesForTheRotorsLargestMoment) {
  const std::string rotors =
      "{layout: x, arm_length: 0.15, thrust_min: 0.2, thrust_max: 9.0, torque_coefficient: "
      "0.016}";
  for (const Vec3& axis : {Vec3(e1), Vec3(e3), Vec3(1, -2, 0.5)}) {
    std::string yaml = one_vehicle("[0.012, 0.014, 0.02]", about(axis, pi / 6.0),
                                   "  feedforward: none\n"
                                   "  gains: {attitude: {natural_frequency: auto, damping: 0.7}}\n",
                                   0.01);
    yaml.replace(yaml.find("    link_length"), 0, "    rotors: " + rotors + "\n");
    const Scenario s = parse_scenario(yaml, "auto.yaml");
    Simulator sim(s);
    GeometricController law(sim.model(), *geometric_config(s.controller),
                            make_reference(s.reference));
    ControlOutput out;
    law.compute(0.0, sim.state(), out);
    const double f_h = (0.755 + 0.4) * 9.81, f_30 = f_h * std::cos(pi / 6.0);
    const Rotors& rotors = *sim.model().rotors(0);
    const double can = rotors.largest_moment_at(f_30);
    // d = min(9 - f/4, f/4 - 0.2) of the 8.8 N range, least at f = f_h cos 30°.
    EXPECT_LT(can, rotors.largest_moment_at(f_h));
    EXPECT_NEAR(can / rotors.largest_moment(), (f_30 / 4.0 - 0.2) / 4.4, 1e-14);
    EXPECT_NEAR(out.vehicles[0].e_R.norm(), 0.5, 1e-15);
    // f = f_h cos(angle of b3 from b3d): f_h cos 30° about e1, f_h about e3 (yaw).
    EXPECT_GE(out.vehicles[0].f, f_30 * (1.0 - 1e-12)) << axis.transpose();
    EXPECT_LE(out.vehicles[0].f, f_h * (1.0 + 1e-12)) << axis.transpose();
    EXPECT_NEAR(out.vehicles[0].M.norm() / can, 1.0, 1e-14) << axis.transpose();
    // Within the limits about the strongest axis (roll here, of the x layout); about
    // yaw and the diagonal, weaker, the mixer gives up yaw first (docs/model.md §3).
    if (axis == Vec3(e1)) {
      // (less 1e-12 of the moment: exactly at the bound, rounding may touch a limit)
      const auto mix = rotors.mix(out.vehicles[0].f, out.vehicles[0].M * (1.0 - 1e-12));
      EXPECT_FALSE(mix.saturated) << axis.transpose() << ": " << mix.T.transpose();
    }
    const auto g = vehicle_attitude_gains(s.controller, sim.model());
    EXPECT_TRUE(g[0].automatic);
    EXPECT_NEAR(g[0].natural_frequency, std::sqrt(2.0 * can / 0.02), 1e-12);
  }
}

namespace {

double figure(const RunOutcome& o, const std::string& name) {
  for (const auto& [k, v] : o.diagnostics)
    if (k == name) return v;
  ADD_FAILURE() << "no figure " << name;
  return 0.0;
}

}  // namespace

// tests/data/light-rotors-n3.yaml: on the default gains (225 N m/rad for J = 0.012 kg m²,
// ω_n = 137 rad/s) a rotor is at a limit for 11-24 % of the run; sized with `auto`
// (M_h = 0.546 N m at the thrusts from a 30° error to the hover thrust of 6.87 N,
// ω_n = sqrt(2 M_h / 0.012) = 9.54 rad/s), for less than 5 % (the robust-control issue's
// target), every vehicle.
TEST(AttitudeGains, AutoGainsKeepTheLightVehiclesRotorsOffTheirLimits) {
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/light-rotors-n3.yaml";
  Simulator before(load_scenario_file(file));
  ASSERT_TRUE(before.run(nullptr));
  Simulator after(load_scenario_file(
      file, {"controller.gains.attitude={natural_frequency: auto, damping: 0.7}"}));
  ASSERT_TRUE(after.run(nullptr));
  const double duration = after.outcome().t_final;
  for (std::size_t i = 1; i <= 3; ++i) {
    const std::string k = "saturation_time" + std::to_string(i);
    const double was = figure(before.outcome(), k), is = figure(after.outcome(), k);
    std::printf("vehicle %zu: a rotor at a limit %.1f %% of the run on the default gains, "
                "%.1f %% with auto\n",
                i, 100.0 * was / duration, 100.0 * is / duration);
    EXPECT_GT(was, 0.1 * duration);
    EXPECT_LT(is, 0.05 * duration);
  }
}

// A motor lag τ bounds the loop the sizing may ask for: J s² (τ s + 1) + (k_Ω/ε) s + k_R/ε²
// is stable (Routh) only for ω_n < 2 ζ/τ (docs/model.md, "Attitude gains sized to the
// vehicle"). Above it each vehicle so sized gets a warning naming the key and the bound;
// below it, or where the rotors have no lag or the vehicle no rotors, none. The rotors of
// rotors-relative-n4 lag by τ = 0.03 s: at ζ = 0.7 the bound is 46.67 rad/s.
TEST(AttitudeGains, AnAttitudeLoopFasterThanTheRotorsLagIsWarnedOf) {
  const std::string file =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/rotors-relative-n4.yaml";
  const auto warnings = [&](std::vector<std::string> sets) {
    const Scenario s = load_scenario_file(file, sets);
    const Simulator sim(s);
    return attitude_gain_warnings(s.controller, sim.model());
  };
  const auto sized = [](double w) {
    return "controller.gains={k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, epsilon: 0.2, "
           "attitude: {natural_frequency: " + std::to_string(w) + ", damping: 0.7}}";
  };
  // The shipped gains, k_R and k_Omega (a 15 rad/s loop about roll): nothing to say.
  EXPECT_TRUE(warnings({}).empty());
  const std::vector<std::string> fast = warnings({sized(50.0)});
  ASSERT_EQ(fast.size(), 4u);
  EXPECT_EQ(fast[1],
            "vehicle 2: controller.gains.attitude asks for an attitude loop of natural_frequency "
            "50 rad/s, above the 2 damping / time_constant = 46.6667 rad/s that its rotors' lag "
            "(vehicles.2.rotors.time_constant = 0.03 s) can follow: the lagged loop is unstable "
            "(docs/model.md, \"Attitude gains sized to the vehicle\"); lower natural_frequency "
            "or raise damping");
  EXPECT_TRUE(warnings({sized(46.0)}).empty());
  // Vehicle 2 without lag, vehicle 3 without rotors: not warned of.
  const std::vector<std::string> some =
      warnings({sized(50.0), "vehicles.2.rotors.time_constant=0", "vehicles.3.rotors=null"});
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].rfind("vehicle 1: ", 0), 0u) << some[0];
  EXPECT_EQ(some[1].rfind("vehicle 4: ", 0), 0u) << some[1];
  // A vehicle's own k_R or k_Omega over the controller's sizing: the loop checked is the
  // one they make. Vehicle 2's k_R = 0.5 under a 60 rad/s sizing makes a slow, heavily
  // damped loop (about 9.5 rad/s, ζ ≈ 4.4: bound 294 rad/s), not warned of, while the
  // others are; its k_Omega = 0.05 under a 30 rad/s sizing (not warned of itself) leaves
  // ζ ≈ 0.03, whose bound is about 2 rad/s: warned of, and alone.
  const std::vector<std::string> slow = warnings({sized(60.0), "vehicles.2.gains={k_R: 0.5}"});
  ASSERT_EQ(slow.size(), 3u);
  for (const std::string& w : slow) EXPECT_NE(w.rfind("vehicle 2: ", 0), 0u) << w;
  const std::vector<std::string> light =
      warnings({sized(30.0), "vehicles.2.gains={k_Omega: 0.05}"});
  ASSERT_EQ(light.size(), 1u);
  EXPECT_EQ(light[0].rfind("vehicle 2: vehicles.2.gains.k_Omega, controller.gains.attitude asks "
                           "for an attitude loop of natural_frequency 30 rad/s, above the 2 "
                           "damping / time_constant = 2.0",
                           0),
            0u)
      << light[0];
  // `auto` with the thrust of a 30° error near a rotor's limit: little moment is left
  // about it, and the loop sized from it is slower than the links' own (sqrt(k_q) =
  // 3.46 rad/s here): said. Each rotor hovers at f_h/4 = (0.755 + 0.4/4) 9.81/4 =
  // 2.0968 N, and at a 30° error f_h cos 30°/4 = 1.8159 N; a lower limit of 1.81 N leaves
  // vehicle 2 about 0.006 N of it. The shipped rotors (limits 0 and 6 N) leave far more
  // (auto gives 3.86 rad/s): nothing said.
  const std::string automatic =
      "controller.gains={k_y: 12, k_ydot: 5, k_q: 12, k_omega: 5, epsilon: 0.2, "
      "attitude: {natural_frequency: auto, damping: 0.7}}";
  const auto slow_loops = [&](std::vector<std::string> sets) {
    std::vector<std::string> said;
    for (const std::string& w : warnings(sets))
      if (w.find("natural_frequency auto gives") != std::string::npos) said.push_back(w);
    return said;
  };
  EXPECT_TRUE(slow_loops({automatic}).empty());
  const std::vector<std::string> marginal =
      slow_loops({automatic, "vehicles.2.rotors.thrust_min=1.81"});
  ASSERT_EQ(marginal.size(), 1u);
  EXPECT_EQ(marginal[0].rfind("vehicle 2: controller.gains.attitude natural_frequency auto gives "
                              "an attitude loop of ",
                              0),
            0u)
      << marginal[0];
  EXPECT_NE(marginal[0].find("rad/s, slower than the link loop, sqrt(k_q) = 3.4641 rad/s"),
            std::string::npos)
      << marginal[0];
  // One vehicle's own sizing, named by its key.
  const std::vector<std::string> own =
      warnings({"vehicles.4.gains={attitude: {natural_frequency: 60, damping: 0.7}}"});
  ASSERT_EQ(own.size(), 1u);
  EXPECT_EQ(own[0].rfind("vehicle 4: vehicles.4.gains.attitude asks for an attitude loop of "
                         "natural_frequency 60 rad/s",
                         0),
            0u)
      << own[0];
}

// `auto` is checked with what the law believes, as it sizes: the realistic scenario
// believes its 0.4 kg load is 0.32 kg (controller.estimates), so a vehicle whose rotors
// hold 4 x 2.07 N holds its believed hover thrust (0.755 + 0.32/4) 9.81 = 8.19 N but not
// the true 8.39 N. Accepted, and sized from the believed 8.19 N; before, the read-time
// check took the true masses and refused what the law would size.
TEST(AttitudeGains, AutoIsCheckedWithTheMassesTheLawBelieves) {
  const std::string file =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/realistic-relative-n4.yaml";
  const std::vector<std::string> sets = {
      "controller.gains.k_R=null", "controller.gains.k_Omega=null",
      "controller.gains.attitude={natural_frequency: auto, damping: 0.7}",
      "vehicles.1.rotors.thrust_max=2.07"};
  const Scenario s = load_scenario_file(file, sets);
  Simulator sim(s);
  const auto g = vehicle_attitude_gains(s.controller, sim.model());
  ASSERT_EQ(g.size(), 4u);
  EXPECT_NEAR(g[0].hover_thrust, (0.755 + 0.32 / 4.0) * 9.81, 1e-12);
  EXPECT_GT(g[0].largest_moment, 0.0);
  // Below what the believed hover thrust needs (4 x 2.04 = 8.16 < 8.19 N): refused.
  std::vector<std::string> weak = sets;
  weak.back() = "vehicles.1.rotors.thrust_max=2.04";
  EXPECT_THROW((void)load_scenario_file(file, weak), ScenarioError);
}

// controller.model: simplified applies u_i as the thrust vector: the attitude law
// (27)-(30) is never evaluated, so k_R, k_Omega and epsilon change nothing. A run with
// other values is the same to the bit (what makes the warning true), and the warning
// names the values given other than their defaults; the defaults, which every resolved
// scenario writes back, are not warned of.
TEST(AttitudeGains, GainsTheSimplifiedModelDoesNotUseAreSaid) {
  const std::string file =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4-simplified.yaml";
  const std::vector<std::string> others = {"controller.gains.k_R=1",
                                           "controller.gains.epsilon=0.9"};
  const Scenario plain = load_scenario_file(file), changed = load_scenario_file(file, others);
  Simulator a(plain), b(changed);
  EXPECT_TRUE(attitude_gain_warnings(plain.controller, a.model()).empty());
  const std::vector<std::string> said = attitude_gain_warnings(changed.controller, b.model());
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0],
            "controller.gains: k_R = 1, epsilon = 0.9: not used by controller.model: "
            "simplified, which applies u_i as the thrust and has no attitude loop (27)-(30) "
            "(model: full uses them)");
  ASSERT_EQ(a.step(500), 500u);
  ASSERT_EQ(b.step(500), 500u);
  const State& x = a.state();
  const State& y = b.state();
  ASSERT_EQ(x.size(), y.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) EXPECT_EQ(x.data()[i], y.data()[i]) << i;
  // The full model does use them: the same change moves its run.
  const std::string full = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";
  Simulator c(load_scenario_file(full)), d(load_scenario_file(full, others));
  EXPECT_TRUE(
      attitude_gain_warnings(load_scenario_file(full, others).controller, d.model()).empty());
  ASSERT_EQ(c.step(500), 500u);
  d.step(500);
  double moved = 0.0;
  for (Eigen::Index i = 0; i < c.state().size() && i < d.state().size(); ++i)
    moved = std::max(moved, std::abs(c.state().data()[i] - d.state().data()[i]));
  EXPECT_GT(moved, 1e-3);
}

// Elastic cables (docs/model.md §14): the two-body oscillation of a vehicle and its load
// on a stretched rope against its closed form, energy conservation across the rope's
// kink (located as events), dissipation by the damper, a stiff rope against the rigid
// link, and the scenario keys with their messages.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "multilift/control/open_loop.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/simulator.hpp"

using namespace multilift;

namespace {

constexpr double m_v = 1.5, m_y = 0.5, l = 1.0;

std::shared_ptr<const Model> one_rope(double k, double c, double g) {
  ModelParameters p;
  p.m_y = m_y;
  p.g = g;
  p.vehicles.push_back({m_v, Vec3(0.082, 0.0845, 0.1377).asDiagonal(), l, {}, {}});
  p.vehicles.back().link = {.type = "elastic", .stiffness = k, .damping = c};
  return std::make_shared<Model>(p);
}

// The vehicle at rest with its load at r = y - x_1, moving at ṙ relative to it; the
// mode is the one of the span.
State rope_state(const Model& model, const Vec3& r, const Vec3& r_dot) {
  State x(model.space_ptr());
  x.q(0) = r.normalized();
  x.R(0).setIdentity();
  Eigen::Map<Vec3>(x.data() + model.link_x(0)) = r;
  Eigen::Map<Vec3>(x.data() + model.link_x(0) + 3) = r_dot;
  x.set_mode(model.link_mode(0), model.link(0).initial_mode(r.norm(), r.dot(r_dot) / r.norm()));
  x.y_dot() = m_v / (m_v + m_y) * r_dot;  // the centre of mass at rest
  return x;
}

Simulator open_loop(const std::shared_ptr<const Model>& model, const State& x, double f,
                    double duration, double h) {
  Inputs u(1);
  u.vehicles[0].f = f;
  return Simulator(model, std::make_unique<OpenLoop>(u), x, "rkmk4", {duration, h, 1});
}

}  // namespace

TEST(Elastic, AVehicleAndItsLoadOscillateAsTheClosedFormSays) {
  // The vehicle hovers above its load (thrust (m_1 + m_y) g, R = I): the centre of mass
  // has no net force, and the span d obeys μ d̈ = m_y g - k (d - l) while the rope pulls,
  // μ = m_1 m_y / (m_1 + m_y). Released at d = l at rest: d = l + (m_y g / k)(1 - cos ωt),
  // ω = sqrt(k/μ), which never falls below l, so the rope pulls from the first instant
  // (an event at t = 0+, located to 1e-13 s) to the end. With h = 1e-4 s, ωh = 2.3e-3:
  // rkmk4's error is about (ωh)⁴ ωt times the amplitude 0.025 m, 1e-12 m after 5
  // periods; 1e-8 m leaves room for the event's 1e-13 s but not for a force that is
  // wrong by 1e-6 of itself.
  const double k = 200.0, g = 9.81;
  const double mu = m_v * m_y / (m_v + m_y), w = std::sqrt(k / mu);
  const auto model = one_rope(k, 0.0, g);
  Simulator sim = open_loop(model, rope_state(*model, l * e3, Vec3::Zero()), (m_v + m_y) * g,
                            5 * 2 * M_PI / w, 1e-4);
  const Vec3 cm0 = centre_of_mass(*model, sim.state());
  double worst = 0.0, worst_cm = 0.0, worst_v = 0.0;
  while (sim.status() == Status::running) {
    ASSERT_TRUE(sim.step()) << sim.error();
    const double t = sim.time();
    const double d = link_distance(*model, sim.state(), 0);
    worst = std::max(worst, std::abs(d - (l + m_y * g / k * (1.0 - std::cos(w * t)))));
    worst_cm = std::max(worst_cm, (centre_of_mass(*model, sim.state()) - cm0).norm());
    worst_v = std::max(worst_v, centre_of_mass_velocity(*model, sim.state()).norm());
  }
  EXPECT_LT(worst, 1e-8);
  // No net force on the whole: the centre of mass stays where it is to rounding (sums of
  // 1e-16-relative terms over 68,000 steps).
  EXPECT_LT(worst_cm, 1e-12);
  EXPECT_LT(worst_v, 1e-12);
  EXPECT_EQ(sim.link_switches(), 1u) << "the rope starts to pull once, at t = 0+";
  // The tension in the log is the rope's k (d - l).
  const auto row = sim.sample();
  const LogSchema& s = sim.schema();
  EXPECT_NEAR(row[s.column("tension1")], k * row[s.column("stretch1")], 1e-9);
  EXPECT_NEAR(row[s.column("stretch1")], link_distance(*model, sim.state(), 0) - l, 1e-15);
}

namespace {

// Energy (kinetic + ½ k (d - l)² while stretched) over a run of free flight without
// gravity or inputs: the vehicle thrown sideways and outward, so that the rope goes
// taut and loose again and again. Returns the largest |E - E0| / E0.
double energy_drift(double h, std::size_t* switches) {
  const auto model = one_rope(400.0, 0.0, 0.0);
  const State x = rope_state(*model, Vec3(0.0, 0.3, 0.8), Vec3(0.0, 0.9, 1.1));
  Simulator sim = open_loop(model, x, 0.0, 3.0, h);
  const double E0 = energy(*model, sim.state()).total();
  double drift = 0.0;
  while (sim.status() == Status::running) {
    EXPECT_TRUE(sim.step()) << sim.error();
    drift = std::max(drift, std::abs(energy(*model, sim.state()).total() - E0) / E0);
  }
  *switches = sim.link_switches();
  return drift;
}

}  // namespace

TEST(Elastic, EnergyIsConservedAcrossTheRopesKinksLocatedAsEvents) {
  // The force k max(0, d - l) has a kink at d = l; a step across it is first order
  // there. Located as events, every step integrates a smooth force, and the energy error
  // is rkmk4's. Measured: 3.0e-9 and 9.4e-11 at h = 1e-3 s and 5e-4 s (order 5 on this
  // run); with the guard switched off (the kink inside steps) 4.2e-5 and 1.1e-5, order 1.9.
  // The bounds leave a factor 3 and ask for an order above 3.5.
  std::size_t switches_h = 0, switches_h2 = 0;
  const double e_h = energy_drift(1e-3, &switches_h), e_h2 = energy_drift(5e-4, &switches_h2);
  EXPECT_EQ(switches_h, 4u) << "the rope pulls twice in 3 s, and lets go twice";
  EXPECT_EQ(switches_h, switches_h2);
  EXPECT_LT(e_h, 1e-8);
  EXPECT_GT(std::log2(e_h / e_h2), 3.5) << e_h << " " << e_h2;
  RecordProperty("drift_h", e_h);
  RecordProperty("drift_h2", e_h2);
}

TEST(Elastic, TheDamperNeverAddsEnergy) {
  // With c > 0 the rope dissipates c ḋ² while it pulls and nothing while loose: the
  // energy never increases by more than the integration error of a step (1e-12 of E0;
  // the undamped run's error is 3e-9 over 3,000 steps, measured rises here are 0), and
  // it falls (to 0.42 E0 on this run).
  const auto model = one_rope(400.0, 2.0, 0.0);
  const State x = rope_state(*model, Vec3(0.0, 0.3, 0.8), Vec3(0.0, 0.9, 1.1));
  Simulator sim = open_loop(model, x, 0.0, 3.0, 1e-3);
  const double E0 = energy(*model, sim.state()).total();
  double E = E0;
  while (sim.status() == Status::running) {
    ASSERT_TRUE(sim.step()) << sim.error();
    const double E_next = energy(*model, sim.state()).total();
    EXPECT_LE(E_next, E + 1e-12 * E0) << "at t = " << sim.time();
    E = E_next;
  }
  EXPECT_LT(E, 0.9 * E0);
  EXPECT_GE(sim.link_switches(), 2u);
}

TEST(Elastic, AStiffRopeHoversWhereTheRigidLinkDoes) {
  // k = 1e6 N/m, critically damped (c = 2 sqrt(k μ)): released at d = l at rest with the
  // hover thrust, it settles at the static stretch m_y g / k = 4.9e-6 m; the rigid link
  // holds the same vehicle and load at rest where they start. Positions agree within
  // 1e-5 m, the rope's tension is the load's weight to 1e-6 of it, and it is at rest.
  const double k = 1e6, g = 9.81, mu = m_v * m_y / (m_v + m_y);
  const auto model = one_rope(k, 2.0 * std::sqrt(k * mu), g);
  Simulator sim =
      open_loop(model, rope_state(*model, l * e3, Vec3::Zero()), (m_v + m_y) * g, 0.2, 1e-4);
  ASSERT_TRUE(sim.run()) << sim.error();

  ModelParameters p = model->parameters();
  p.vehicles[0].link = {};
  const auto rigid = std::make_shared<Model>(p);
  State x(rigid->space_ptr());
  x.q(0) = e3;
  Simulator held = open_loop(rigid, x, (m_v + m_y) * g, 0.2, 1e-4);
  ASSERT_TRUE(held.run()) << held.error();

  EXPECT_LT((sim.state().y() - held.state().y()).norm(), 1e-5);
  EXPECT_LT(
      (vehicle_position(*model, sim.state(), 0) - vehicle_position(*rigid, held.state(), 0)).norm(),
      1e-5);
  EXPECT_NEAR(link_distance(*model, sim.state(), 0) - l, m_y * g / k, 1e-9);
  EXPECT_LT(sim.state().y_dot().norm(), 1e-9);
  const auto row = sim.sample();
  EXPECT_NEAR(row[sim.schema().column("tension1")], m_y * g, 1e-6 * m_y * g);
}

namespace {

const char* const rope_scenario = R"(
name: rope
duration: 0.5
payload: {mass: 0.5}
vehicles:
  - mass: 1.5
    inertia: [0.082, 0.0845, 0.1377]
    link_length: 1
    link: {type: elastic, stiffness: 200, damping: 0.5}
controller: {type: open-loop, thrust: [19.62]}
)";

std::string rejection(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    parse_scenario(yaml, "rope.yaml", sets);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Elastic, AScenarioRunsWithItsColumns) {
  const Scenario s = parse_scenario(rope_scenario, "rope.yaml");
  Simulator sim(s);
  ASSERT_TRUE(sim.run()) << sim.error();
  const LogSchema& schema = sim.schema();
  EXPECT_LT(schema.column("stretch1"), schema.width());
  EXPECT_EQ(schema.column("slack1"), schema.width()) << "the cable's columns are a cable's";
  EXPECT_GE(sim.link_switches(), 1u);
}

TEST(Elastic, ItsKeysAreCheckedWithClearMessages) {
  EXPECT_NE(rejection(rope_scenario, {"vehicles.1.link.stiffness=0"}).find("needs a stiffness > 0"),
            std::string::npos);
  EXPECT_NE(rejection(rope_scenario, {"vehicles.1.link.type=cable"})
                .find("applies to an elastic cable (type: elastic) only"),
            std::string::npos);
  EXPECT_NE(rejection(rope_scenario, {"vehicles.1.link.type=rod"}).find("rigid, cable, elastic"),
            std::string::npos)
      << rejection(rope_scenario, {"vehicles.1.link.type=rod"});
  EXPECT_NE(rejection(rope_scenario, {"vehicles.1.link.damping=-1"}).find("damping"),
            std::string::npos);
  // An elastic cable may start stretched.
  EXPECT_EQ(rejection(rope_scenario, {"vehicles.1.link.distance=1.2"}), "");
}

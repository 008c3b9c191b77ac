// How a flight ends (sim/termination.hpp): the ground located as an event against the
// analytic time of a free fall, the termination criteria against the same quantities
// followed step by step from outside the Simulator, and what stop: false keeps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/simulator.hpp"

namespace multilift {
namespace {

std::string path(const std::string& name) {
  return std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

// The one-vehicle drop with no thrust and no moment: load and vehicle fall together at
// g (ω_i stays 0), so z(t) = z0 + g t²/2 exactly, and both integrators are exact on a
// quadratic: the contact time is that of the event location alone.
Scenario free_fall(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"controller.thrust=[0]", "controller.moment=[[0,0,0]]"});
  return load_scenario_file(path("free-fall-check"), sets);
}

TEST(Ground, AFallingLoadReachesItAtTheAnalyticTime) {
  for (const double dz : {3.0, 0.7071, 12.345}) {
    for (const char* method : {"rkmk4", "rk4"}) {
      // The load starts at z = 0 (payload.position [1, 0, 0]).
      Scenario s = free_fall({"environment={ground: {z: " + std::to_string(dz) + "}}",
                              std::string("integrator.method=") + method, "duration=5"});
      Simulator sim(s);
      ASSERT_TRUE(sim.run());
      const double t_c = std::sqrt(2.0 * dz / s.gravity);
      const FlightOutcome f = sim.flight();
      EXPECT_EQ(f.result, FlightResult::crashed) << f.reason;
      // The event is bracketed to 1e-13 s (hybrid_step.cpp); 1e-10 s is what is asked.
      EXPECT_NEAR(f.t, t_c, 1e-10) << method << " dz " << dz;
      EXPECT_EQ(sim.time(), f.t);
      EXPECT_EQ(sim.status(), Status::ended);
      EXPECT_NE(f.reason.find("the load reached the ground"), std::string::npos) << f.reason;
      // The run ends there: on the ground to the event's width times the speed g t_c.
      EXPECT_NEAR(sim.state().y().z(), dz, 1e-12 * s.gravity * t_c + 1e-12);
      EXPECT_EQ(sim.steps(), static_cast<std::size_t>(std::ceil(t_c / s.integrator.step)));
      EXPECT_FALSE(sim.step());  // nothing after the end of the flight
      const RunOutcome o = sim.outcome();
      EXPECT_FALSE(o.ok);
      EXPECT_EQ(o.error, f.reason);
      EXPECT_EQ(o.t_final, f.t);
    }
  }
}

TEST(Ground, AVehicleBelowItsLoadReachesItFirst) {
  // q_1 = -e3: the vehicle hangs 0.6 m below the load (x_1 = y - l q_1).
  Scenario s = free_fall({"vehicles.1.link_direction=[0,0,-1]", "environment={ground: {z: 2}}"});
  Simulator sim(s);
  ASSERT_TRUE(sim.run());
  const FlightOutcome f = sim.flight();
  EXPECT_EQ(f.result, FlightResult::crashed);
  EXPECT_NE(f.reason.find("vehicle 1 reached the ground"), std::string::npos) << f.reason;
  EXPECT_NEAR(f.t, std::sqrt(2.0 * (2.0 - 0.6) / s.gravity), 1e-10);
}

TEST(Ground, WithStopFalseTheRunGoesThroughAndKeepsTheFirstContact) {
  Scenario s = free_fall({"environment={ground: {z: 3}}", "termination={stop: false}"});
  Simulator sim(s);
  ASSERT_TRUE(sim.run());
  EXPECT_EQ(sim.status(), Status::finished);
  EXPECT_DOUBLE_EQ(sim.time(), s.duration);
  const FlightOutcome f = sim.flight();
  EXPECT_EQ(f.result, FlightResult::crashed);
  EXPECT_NEAR(f.t, std::sqrt(2.0 * 3.0 / s.gravity), 1e-10);
  // No contact dynamics: the fall goes on, z = g T²/2 at the end to rounding.
  EXPECT_NEAR(sim.state().y().z(), 0.5 * s.gravity * s.duration * s.duration, 1e-9);
  // And a reset starts a new flight that ends the same way.
  sim.reset();
  EXPECT_EQ(sim.flight().result, FlightResult::completed);
  ASSERT_TRUE(sim.run());
  EXPECT_EQ(sim.flight().t, f.t);
}

TEST(Ground, AStartOnOrBelowItIsRefused) {
  try {
    // The vehicle hangs 0.6 m below the load (q_1 = -e3), the ground between them.
    Simulator sim(
        free_fall({"vehicles.1.link_direction=[0,0,-1]", "environment={ground: {z: 0.3}}"}));
    FAIL() << "accepted a ground above the load";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "environment.ground.z");
    EXPECT_NE(std::string(e.what()).find("vehicle 1 starts at z ="), std::string::npos)
        << e.what();
  }
}

TEST(Termination, BodyRateIsJudgedAtTheEndOfEveryStep) {
  // A constant moment about the principal axis e3 with no thrust: Ω_3 = M t / J_33
  // exactly (Ω × JΩ = 0), so the first step end above the bound is known.
  const double J33 = 0.1377, M = 0.1377, bound = 0.5005;  // Ω_3 = t [rad/s]
  Scenario s = free_fall({"termination={max_body_rate: 0.5005}"});
  s.controller = load_scenario_file(path("free-fall-check"),
                                    {"controller.thrust=[0]", "controller.moment=[[0,0,0.1377]]"})
                     .controller;
  Simulator sim(s);
  ASSERT_TRUE(sim.run());
  const FlightOutcome f = sim.flight();
  EXPECT_EQ(f.result, FlightResult::lost) << f.reason;
  const double h = s.integrator.step;
  EXPECT_NEAR(f.t, std::ceil(bound * J33 / M / h) * h, 1e-12);
  EXPECT_NE(f.reason.find("vehicle 1 at |Omega| ="), std::string::npos) << f.reason;
}

// The criteria against the error followed by a hook at every step end: the first step
// end past the bound is the outcome's time, with stop: false the run goes on.
struct Followed {
  double first_load = NAN, first_vehicle = NAN, first_compression = NAN;
};

// Into `f`, which must outlive the run (the hook keeps a reference): the errors at the
// start, then at the end of every step; a compression at each step's start.
void follow(Simulator& sim, double load, double vehicle, double compression, Followed& f) {
  const auto errors = [&f, load, vehicle](const Simulator& m) {
    const double t = m.time();
    const Vec3 y_d = m.reference().position(t);
    if (std::isnan(f.first_load) && (m.state().y() - y_d).norm() > load) f.first_load = t;
    for (std::size_t i = 0; i < m.model().n(); ++i) {
      const double e =
          std::abs((vehicle_position(m.model(), m.state(), i) - y_d).norm() - m.model().l(i));
      if (std::isnan(f.first_vehicle) && e > vehicle) f.first_vehicle = t;
    }
  };
  errors(sim);
  sim.on_step([&f, errors, compression](const Simulator& m) {
    errors(m);
    for (std::size_t i = 0; i < m.model().n(); ++i)
      if (std::isnan(f.first_compression) && m.step_tensions()[i] < -compression)
        f.first_compression = m.time_at(m.steps() - 1);  // the step's start
  });
}

TEST(Termination, LoadErrorOfTheRealisticRunPerSeed) {
  // realistic-relative-n4 flown by the paper's law (its integral terms off) loses the
  // load for some seeds and keeps it for others (its own comment: seeds 4, 9 and 10 are
  // lost); termination.load_error = 2 m must say which, and when.
  std::size_t lost = 0, completed = 0;
  for (int seed = 1; seed <= 10; ++seed) {
    const std::string k = std::to_string(seed);
    Scenario s =
        load_scenario_file(path("realistic-relative-n4"),
                           {"controller.integral=null", "environment.seed=" + k,
                            "sensing.seed=" + k, "termination={load_error: 2, stop: false}"});
    Simulator sim(s);
    Followed f;
    sim.on_step([&](const Simulator& m) {
      if (std::isnan(f.first_load) &&
          (m.state().y() - m.reference().position(m.time())).norm() > 2.0)
        f.first_load = m.time();
    });
    ASSERT_TRUE(sim.run()) << sim.error();
    const FlightOutcome o = sim.flight();
    if (std::isnan(f.first_load)) {
      EXPECT_EQ(o.result, FlightResult::completed) << "seed " << seed << ": " << o.reason;
      ++completed;
    } else {
      EXPECT_EQ(o.result, FlightResult::lost) << "seed " << seed;
      EXPECT_EQ(o.t, f.first_load) << "seed " << seed;
      ++lost;
      if (lost == 1) {  // with stop: true the same flight ends there
        Scenario ended = s;
        ended.termination.stop = true;
        Simulator again(ended);
        ASSERT_TRUE(again.run());
        EXPECT_EQ(again.status(), Status::ended);
        EXPECT_EQ(again.time(), f.first_load);
        EXPECT_EQ(again.flight().result, FlightResult::lost);
      }
    }
  }
  // Both kinds occur, or the test says nothing about one of them.
  EXPECT_GT(lost, 0u);
  EXPECT_GT(completed, 0u);
}

// The paper's relative run starts 1.077 m from y_d: a load_error of 0.5 m is passed at
// t = 0, and was reported at t = 0.001 s with the error of the state after the first step.
TEST(Termination, ALimitPassedAtTheStartIsReportedThere) {
  Scenario s = load_scenario_file(path("paper-relative-n4"), {"termination={load_error: 0.5}"});
  Simulator sim(s);
  const Reference& ref = sim.reference();
  const double e0 = (sim.state().y() - ref.position(0.0)).norm();
  ASSERT_GT(e0, 0.5);
  EXPECT_TRUE(sim.run());
  const FlightOutcome o = sim.flight();
  EXPECT_EQ(o.result, FlightResult::lost);
  EXPECT_EQ(o.t, 0.0);
  char expected[64];
  std::snprintf(expected, sizeof expected, "the load %.6g m from y_d", e0);
  EXPECT_NE(o.reason.find(expected), std::string::npos) << o.reason << " / " << expected;
  EXPECT_NE(o.reason.find("at t = 0 s"), std::string::npos) << o.reason;
  // A start within the limit is judged at the end of steps as before.
  Scenario within = load_scenario_file(path("paper-relative-n4"),
                                       {"termination={load_error: 2}", "duration=0.05"});
  Simulator calm(within);
  EXPECT_TRUE(calm.run());
  EXPECT_EQ(calm.flight().result, FlightResult::completed);
}

TEST(Termination, VehicleErrorAndCompressionAgainstTheirDefinitions) {
  // paper-relative-n4 starts 1.08 m off and its links are briefly in compression
  // (min_tension < 0 in summary.json): each bound is crossed at a known step (the
  // vehicle bound at the start, which was reported a step late).
  struct Case {
    const char* set;
    double vehicle, compression;
  };
  for (const Case c : {Case{"termination={vehicle_error: 0.5, stop: false}", 0.5, 1e300},
                       Case{"termination={max_compression: 0.1, stop: false}", 1e300, 0.1}}) {
    Scenario s = load_scenario_file(path("paper-relative-n4"), {c.set, "duration=3"});
    Simulator sim(s);
    Followed f;
    follow(sim, 1e300, c.vehicle, c.compression, f);
    ASSERT_TRUE(sim.run());
    const FlightOutcome o = sim.flight();
    const double expected = c.vehicle < 1e300 ? f.first_vehicle : f.first_compression;
    ASSERT_FALSE(std::isnan(expected)) << c.set << ": the bound is never crossed";
    EXPECT_EQ(o.result, FlightResult::lost) << c.set;
    EXPECT_EQ(o.t, expected) << c.set << ": " << o.reason;
  }
}

// Several vehicles beyond the bound at one step: the reason names the one farthest off.
// paper-relative-n4 at its first step has vehicles 2, 3 and 4 beyond 0.5 m (about 0.58,
// 1.07 and 0.52 m); before, the reason named vehicle 2, the first in index order.
TEST(Termination, TheVehicleFarthestBeyondTheBoundIsNamed) {
  Simulator sim(load_scenario_file(path("paper-relative-n4"),
                                   {"duration=1", "termination={vehicle_error: 0.5}"}));
  ASSERT_TRUE(sim.run());
  const FlightOutcome o = sim.flight();
  ASSERT_EQ(o.result, FlightResult::lost);
  const Model& m = sim.model();
  const Vec3 y_d = sim.reference().position(o.t);
  std::size_t farthest = 0, beyond = 0;
  double most = 0.0;
  for (std::size_t i = 0; i < m.n(); ++i) {
    const double e = std::abs((vehicle_position(m, sim.state(), i) - y_d).norm() - m.l(i));
    beyond += e > 0.5;
    if (e > most) most = e, farthest = i;
  }
  ASSERT_GE(beyond, 2u) << "the case needs two vehicles beyond the bound";
  char expected[64];
  std::snprintf(expected, sizeof expected, "vehicle %zu %.6g m off", farthest + 1, most);
  EXPECT_EQ(o.reason.rfind(expected, 0), 0u) << o.reason;
}

// A rigid body's vehicles hang from its attachment points: vehicle_error measures the
// distance from the sphere of radius l_i about y_d + R_0 ρ_i. The box hovering on its
// reference (|e_y| about 1e-7 m) is not lost; before, the sphere about y_d put vehicle 1
// 0.245 m off at the first step. With rigid links the distance is at most |e_y| (the
// vehicle is at y + R_0 ρ_i − l_i q_i): checked at every step of the triangle, which
// starts 0.62 m off. A tight bound is crossed and named with the attachment point.
TEST(Termination, VehicleErrorOfARigidBodyIsAboutItsAttachmentPoints) {
  Simulator hover(load_scenario_file(path("rigid-box-n4-cables-yaw"),
                                     {"duration=2", "termination={vehicle_error: 0.1}"}));
  ASSERT_TRUE(hover.run()) << hover.error();
  EXPECT_EQ(hover.flight().result, FlightResult::completed) << hover.flight().reason;
  Simulator rods(load_scenario_file(path("rigid-triangle-n3"), {"duration=2"}));
  double worst = -1e300, largest = 0.0;
  rods.on_step([&](const Simulator& m) {
    const State& x = m.state();
    const Vec3 y_d = m.reference().position(m.time());
    const double e_y = (x.y() - y_d).norm();
    for (std::size_t i = 0; i < m.model().n(); ++i) {
      const Vec3 centre = y_d + x.R0() * m.model().rho(i);
      const double e =
          std::abs((vehicle_position(m.model(), x, i) - centre).norm() - m.model().l(i));
      worst = std::max(worst, e - e_y);
      largest = std::max(largest, e);
    }
  });
  ASSERT_TRUE(rods.run()) << rods.error();
  EXPECT_LE(worst, 1e-12);   // rounding of positions of order 1 m
  EXPECT_GT(largest, 0.05);  // the bound is met with room, not by a vanishing distance
  Simulator tight(load_scenario_file(path("rigid-triangle-n3"),
                                     {"duration=2", "termination={vehicle_error: 0.01}"}));
  ASSERT_TRUE(tight.run());
  EXPECT_EQ(tight.flight().result, FlightResult::lost);
  EXPECT_NE(tight.flight().reason.find("m off the sphere of radius l_i about y_d + R_0 rho_i "
                                       "(termination.vehicle_error = 0.01 m)"),
            std::string::npos)
      << tight.flight().reason;
}

TEST(Termination, BoundsAreCheckedWhenRead) {
  for (const char* bad : {"termination={load_error: -1}", "termination={load_error: 0}",
                          "termination={max_compression: -1}", "termination={max_body_rate: .inf}",
                          "environment={ground: {}}"}) {
    EXPECT_THROW(load_scenario_file(path("paper-relative-n4"), {bad}), std::exception) << bad;
  }
  // 0 is a bound for the compression: any compression ends the flight.
  EXPECT_NO_THROW(load_scenario_file(path("paper-relative-n4"), {"termination={max_compression: 0}"}));
}

}  // namespace
}  // namespace multilift

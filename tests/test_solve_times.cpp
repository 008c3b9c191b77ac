// The allocation's solve times in the loop (docs/model.md §19, "Logged"): SolveTimes'
// quantiles against times of known sizes, and a run's count of solves against the
// evaluations its integrator asks for, for the point load's QP, the rigid body's barrier
// and a law without an allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "multilift/control/solve_times.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/simulator.hpp"

using namespace multilift;

// 1000 times of 1 µs, 9 of 2 µs and one of 1 ms: the median and p99 fall in 1 µs's bin,
// whose centre is within a bin's width, a factor 10^(1/40) = 1.059, of it; p = 1 is the
// largest, 1 ms, its bin's centre held to max(). The mean is exact.
TEST(SolveTimes, QuantilesAreThoseOfTheirBins) {
  SolveTimes s;
  EXPECT_EQ(s.quantile(0.5), 0.0);
  for (int i = 0; i < 1000; ++i) s.add(1e-6);
  for (int i = 0; i < 9; ++i) s.add(2e-6);
  s.add(1e-3);
  const double bin = std::pow(10.0, 1.0 / SolveTimes::per_decade);
  EXPECT_EQ(s.count(), 1010u);
  EXPECT_NEAR(s.mean(), (1000 * 1e-6 + 9 * 2e-6 + 1e-3) / 1010, 1e-18);
  EXPECT_EQ(s.max(), 1e-3);
  for (const double p : {0.5, 0.99}) {
    EXPECT_LT(s.quantile(p), 1e-6 * bin) << p;
    EXPECT_GT(s.quantile(p), 1e-6 / bin) << p;
  }
  EXPECT_LT(s.quantile(0.999), 2e-6 * bin);
  EXPECT_GT(s.quantile(0.999), 2e-6 / bin);
  EXPECT_LE(s.quantile(1.0), 1e-3);
  EXPECT_GT(s.quantile(1.0), 1e-3 / bin);
  s.add(0.0);  // below the first bin's edge: counted there
  s.add(100.0);  // above the last's
  EXPECT_EQ(s.count(), 1012u);
  EXPECT_EQ(s.max(), 100.0);
}

namespace {

// 0.2 s of a shipped scenario; the solves it timed, if any, and its steps.
RunOutcome run_briefly(const std::string& name) {
  Simulator sim(load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/" + name +
                                       ".yaml",
                                   {"duration=0.2"}));
  EXPECT_TRUE(sim.run()) << name;
  return sim.outcome();
}

}  // namespace

// With the law at every stage of rkmk4 (no hold), each step asks for the inputs at its
// four stages, and the closed loop keeps those of a logged row for the stage that starts
// there: at least 4 solves a step, at most one more per logged row (0.2 s at log.every
// 0.01: 21 rows). Each is timed: the quantiles are ordered and within the run's wall time.
TEST(SolveTimes, TheLoopTimesEverySolveOfItsAllocation) {
  for (const std::string name : {"paper-relative-n4-qp", "rigid-box-n4-cables-turn-qp"}) {
    const RunOutcome o = run_briefly(name);
    ASSERT_TRUE(o.allocation_times) << name;
    const SolveTimes& s = *o.allocation_times;
    EXPECT_GE(s.count(), 4 * o.steps) << name;
    EXPECT_LE(s.count(), 4 * o.steps + 21) << name;
    EXPECT_GT(s.quantile(0.5), 0.0) << name;
    EXPECT_LE(s.quantile(0.5), s.quantile(0.99)) << name;
    EXPECT_LE(s.quantile(0.99), s.max()) << name;
    EXPECT_LT(s.mean() * static_cast<double>(s.count()), o.wall_seconds) << name;
    std::printf("%s: %llu solves in %zu steps, median %.2f µs, p99 %.2f µs, max %.1f µs\n",
                name.c_str(), static_cast<unsigned long long>(s.count()), o.steps,
                1e6 * s.quantile(0.5), 1e6 * s.quantile(0.99), 1e6 * s.max());
  }
  EXPECT_FALSE(run_briefly("paper-relative-n4").allocation_times);
}

// One solve per instant while a cable is slack: a step's end evaluates the law for the
// tensions and keeps its inputs for the next step's first stage; resetting a slack
// link's stored direction there (hold_directions) leaves the law's view of the state as
// it was (link_view), so the kept inputs are taken. A step without a cable event then
// solves 4 times (its end, stages 2-4), slack links or not; before, one with a slack
// link solved 5 times, the allocation's memory (here the barrier's start) advancing twice
// at one instant. The box's turn at tension.min 1.4 N has its cables slack in about a
// third of its first 0.45 s: 44 of its steps start with a cable slack and have no event.
TEST(SolveTimes, ASlackCableLeavesOneSolvePerInstant) {
  Simulator sim(load_scenario_file(
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/rigid-box-n4-cables-turn-qp.yaml",
      {"duration=0.45", "controller.allocation.tension.min=1.4"}));
  std::size_t slack_steps = 0, other_steps = 0;
  std::uint64_t before = sim.outcome().allocation_times->count();
  while (sim.status() == Status::running) {
    bool slack = false;
    for (std::size_t i = 0; i < sim.model().n(); ++i)
      slack |= link_free(sim.model(), sim.state(), i);
    const std::size_t events = sim.cable_events().size();
    ASSERT_TRUE(sim.step());
    const std::uint64_t after = sim.outcome().allocation_times->count();
    if (sim.cable_events().size() == events && sim.steps() > 1) {
      EXPECT_EQ(after - before, 4u) << "step " << sim.steps() << (slack ? ", slack" : "");
      ++(slack ? slack_steps : other_steps);
    }
    before = after;
  }
  std::printf("%zu steps without an event from a slack cable, %zu from taut ones\n", slack_steps,
              other_steps);
  EXPECT_GT(slack_steps, 30u);
  EXPECT_GT(other_steps, 100u);
}

// What the log shows of a force allocation that starts from its last solve (docs/model.md
// §19, "What the log shows"). The rows' controller columns come from a twin of the law in
// the loop, so that logging never disturbs it; with `smoothing` (μ_prev, (19.1), (19.16))
// and the warm start, the twin's solve depends on the solve before it. The twin takes the
// memory the law in the loop had before its evaluation at the row (recall_allocation), so
// that each row shows that evaluation's numbers to the bit, whichever rows were logged
// before it. Without that (the twin kept its own memory, from the row before), the tests
// below fail in every case: with smoothing the rows logged every 10 ms and every 1 ms
// differ from the first row on, and without it alloc_iterations counts warm-start paths
// the loop never took.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/reference/reference.hpp"
#include "paper_team.hpp"
#include "scenario_run.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

// The QP of paper-relative-n4-qp (T_min 0.8 N, a 45° cone), which is softened (19.6) in
// the first updates from the paper's start; a barrier needs bounds strictly feasible
// there (T_min 0.5 N, 75°).
ControllerConfig smoothed_qp(double smoothing, double barrier = 0.0) {
  ControllerConfig c = relative_config(4);
  c.has_allocation = true;
  c.allocation.method = AllocationMethod::qp;
  c.allocation.tension_min = barrier > 0.0 ? 0.5 : 0.8;
  c.allocation.max_angle = barrier > 0.0 ? 75.0 : 45.0;
  c.allocation.smoothing = smoothing;
  c.allocation.barrier = barrier;
  return c;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Along the closed loop of `c` from the paper's start (rkmk4, h = 1 ms, 2 s), at every
// 10th step: the law in the loop evaluated at (t, x), as the simulator does at a row, then
// a twin of it at the same (t, x), with recall_allocation or without. Returns how many of
// those instants the twin's f_i, M_i and alloc_iterations differ from the loop's in any bit.
int twin_mismatches(const ControllerConfig& c, bool recall) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  GeometricController law(model, c, reference);
  GeometricController twin(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = paper_initial_state(4);
  const double h = 1e-3;
  Inputs u(4);
  ControlOutput out;
  int mismatches = 0;
  for (int k = 0; k <= 2000; ++k) {
    if (k % 10 == 0) {
      law.evaluate(k * h, x, u);
      const SolveTimes* times = law.allocation_times();
      const std::uint64_t solves = times ? times->count() : 0;
      if (recall) twin.recall_allocation(law);
      twin.compute(k * h, x, out);
      // The twin's solve is its own: the loop's count of solves is unchanged by it.
      if (times) {
        EXPECT_EQ(times->count(), solves);
      }
      bool same = true;
      for (std::size_t i = 0; i < 4; ++i) {
        same = same && same_bits(out.vehicles[i].f, u.vehicles[i].f);
        for (int j = 0; j < 3; ++j)
          same = same && same_bits(out.vehicles[i].M[j], u.vehicles[i].M[j]);
      }
      mismatches += !same;
    }
    integ->step(k * h, h, x, closed);
  }
  return mismatches;
}

// Every logged row of `r` whose time is also one of `every_row`'s, column by column.
int differing_columns(const ScenarioRun& r, const ScenarioRun& every_row, std::string& which) {
  std::map<double, const std::vector<double>*> at;
  for (const auto& row : every_row.rows) at[row[0]] = &row;
  int differing = 0, compared = 0;
  for (const auto& row : r.rows) {
    const auto it = at.find(row[0]);
    if (it == at.end()) continue;
    ++compared;
    for (std::size_t col = 0; col < row.size(); ++col)
      if (!same_bits(row[col], (*it->second)[col])) {
        if (differing == 0) which = r.columns[col] + " at t = " + std::to_string(row[0]);
        ++differing;
      }
  }
  EXPECT_EQ(compared, static_cast<int>(r.rows.size()));
  return differing;
}

}  // namespace

// The twin that recalls the loop's memory gives the loop's thrusts and moments to the bit
// at every instant, with smoothing, with the barrier (19.10), and with neither (the warm
// start alone); one that does not differs wherever smoothing pulls toward another μ_prev
// (the test discriminates).
TEST(AllocationLog, ATwinThatRecallsTheLoopsMemoryRepeatsItsEvaluation) {
  EXPECT_EQ(twin_mismatches(smoothed_qp(10.0), true), 0);
  EXPECT_EQ(twin_mismatches(smoothed_qp(10.0, 0.01), true), 0);
  EXPECT_EQ(twin_mismatches(smoothed_qp(0.0), true), 0);
  const int without = twin_mismatches(smoothed_qp(10.0), false);
  std::printf("without recall, the twin differs at %d of 201 instants\n", without);
  EXPECT_GT(without, 100);
}

// A row shows the same numbers whichever rows were logged before it: the shipped
// allocation scenarios (point load: QP, and its barrier; rigid body: QP, barrier), with
// smoothing and without, and with a zero-order hold, logged every 10 ms and at every step,
// agree in every column of every shared row, to the bit.
TEST(AllocationLog, RowsDoNotDependOnWhichRowsAreLogged) {
  struct Case {
    const char* scenario;
    std::vector<std::string> sets;
  };
  const std::vector<Case> cases = {
      {"paper-relative-n4-qp", {"duration=2"}},
      {"paper-relative-n4-qp", {"duration=2", "controller.allocation.smoothing=10"}},
      {"paper-relative-n4-qp",
       {"duration=2", "controller.allocation.smoothing=10", "controller.allocation.barrier=0.01",
        "controller.allocation.tension.min=0.5", "controller.allocation.max_angle=75"}},
      {"paper-relative-n4-qp",
       {"duration=2", "controller.allocation.smoothing=10", "controller.rate=500"}},
      {"rigid-box-n4-cables-tilt-qp", {"duration=1", "controller.allocation.smoothing=1"}},
      {"rigid-box-n4-cables-turn-qp", {"duration=0.5"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> coarse = c.sets, fine = c.sets;
    coarse.push_back("log.every=0.01");
    fine.push_back("log.every=0.001");
    const ScenarioRun a = run_scenario(c.scenario, coarse);
    const ScenarioRun b = run_scenario(c.scenario, fine);
    std::string label = c.scenario;
    for (const std::string& s : c.sets) label += " " + s;
    ASSERT_TRUE(a.outcome.ok && b.outcome.ok)
        << label << ": " << a.outcome.error << b.outcome.error;
    std::string which;
    EXPECT_EQ(differing_columns(a, b, which), 0) << label << ": first " << which;
  }
}

// A reset makes a new law in the loop: the rows of the run after it follow that law, and
// are those of the first run, to the bit (with smoothing, which a twin reading the old
// law, or none, would show otherwise).
TEST(AllocationLog, RowsAfterAResetAreThoseOfTheFirstRun) {
  const Scenario s =
      load_scenario_file(scenario_path("paper-relative-n4-qp"),
                         {"duration=1", "controller.allocation.smoothing=10", "log.every=0.005"});
  Simulator sim(s);
  ScenarioRun first, second;
  first.columns = second.columns = sim.schema().columns();
  Recorder a(first), b(second);
  sim.run(&a);
  ASSERT_TRUE(sim.outcome().ok) << sim.outcome().error;
  sim.reset();
  sim.run(&b);
  ASSERT_TRUE(sim.outcome().ok) << sim.outcome().error;
  ASSERT_EQ(first.rows.size(), second.rows.size());
  std::string which;
  EXPECT_EQ(differing_columns(first, second, which), 0) << "first " << which;
}

#pragma once
// What a run will cost, known before it starts (docs/hardening.md, "Cost budgets"): its
// steps, the turbulence's grid points, the rows and bytes of trajectory.csv; and the
// limits the command line holds them to, so that no ten-line input runs for hours or
// fills a disk.
#include <cstddef>
#include <string>

#include "multilift/sim/log_schema.hpp"
#include "multilift/sim/scenario.hpp"

namespace multilift {

// The most bytes trajectory.csv writes per value: the longest shortest-round-trip double
// ("-2.2250738585072014e-308", 24 characters) and its separator.
inline constexpr double csv_bytes_per_value = 25.0;

// Counts as doubles: a grid step of 1e-300 must give a number, not an overflow.
struct RunCost {
  double steps = 0.0;              // integrator steps: ceil(duration / integrator.step)
  double rows = 0.0;               // rows of trajectory.csv: 1 + ceil(steps / stride)
  double columns = 0.0;            // values per row
  double csv_bytes = 0.0;          // at most: the header + rows × columns × 25
  double turbulence_points = 0.0;  // grid points of the Dryden turbulence (0: none)
};

// The cost of a complete run of `s`, whose rows have `schema`'s columns. A run that ends
// early (a failure, a termination criterion) costs less.
RunCost run_cost(const Scenario& s, const LogSchema& schema);
// The same without the columns (and so without bytes): what needs no Simulator built.
RunCost run_cost(const Scenario& s);

// The limits of the command line's --max-steps and --max-output.
struct CostLimits {
  double steps = 1e9;      // integrator steps, and grid points of the turbulence
  double output = 10e9;    // bytes of trajectory.csv
};

// The first limit `cost` passes, as a SpecError naming the key responsible (and the
// option that raises the limit); nothing when it passes none.
void check_run_cost(const RunCost& cost, const CostLimits& limits);

// "10000 steps, 1001 rows of 83 columns (at most 2.1 MB of trajectory.csv), no turbulence"
std::string cost_text(const RunCost& cost);

}  // namespace multilift

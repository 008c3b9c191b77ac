#pragma once
// summary.json: what a run was (the resolved scenario, every default filled in, with
// the YAML key names so it can be loaded again as a scenario), how it went, and what
// its log holds.
#include <string>
#include <utility>
#include <vector>

#include "multilift/sim/log_schema.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/sim/simulator.hpp"

namespace multilift {

// Named scalar results, in the given order (SummaryFigures::figures()).
using Figures = std::vector<std::pair<std::string, double>>;

// The resolved scenario as a JSON object (ending in a newline); valid input for
// load_scenario_file.
std::string scenario_json(const Scenario& resolved);

// {"multilift_version", "status" ("ok" or the error), "steps", "t_final",
//  "wall_seconds", "scenario_file", "scenario", "final_state", "figures", "warnings",
//  "log"}. "figures" holds those of the logged rows, then the diagnostics of every step
// (peak_M1, ...); "warnings" the physically impossible things the run did;
// "attitude_gains" (where they were sized or given per vehicle) the k_R, k_Omega each
// vehicle flew with; "cables", "allocation" where the scenario has them; "log" lists
// the channels of trajectory.csv with their columns, unit and meaning.
std::string summary_json(const Scenario& resolved, const RunOutcome& outcome,
                         const Figures& figures, const LogSchema& schema);

// What trajectory.csv holds when writing it failed (a full disk, a file size limit, the
// writer process killed): its whole rows, and the time of the last one.
struct IncompleteLog {
  std::string error;  // "cannot write DIR/trajectory.csv: <reason>"
  std::size_t rows = 0;
  double t_last = 0.0;  // NaN when no row was written
};

// The same for a run whose CSV is incomplete: "status" is the write error (a run that
// failed keeps its own error), and "log_file" is {"complete": false, "error", "rows",
// "t_last"}, so that summary.json never says "ok" beside a CSV cut short
// (docs/hardening.md, "Whole rows").
std::string summary_json(const Scenario& resolved, const RunOutcome& outcome,
                         const Figures& figures, const LogSchema& schema, const IncompleteLog& log);

// Counts the whole rows of a CSV written by CsvWriter (after its header) and reads the
// first number of the last one.
IncompleteLog read_incomplete_log(const std::string& path, std::string error);

// The state as {"y", "y_dot", "vehicles": [{"q", "omega", "R", "Omega"}, ...]}: the
// parts of its state space, per vehicle where the block is per vehicle.
std::string state_json(const State& x);

// Replaces `path` with `text`, atomically (written to PATH.tmp, then renamed). Throws
// std::runtime_error naming the path and reason.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace multilift

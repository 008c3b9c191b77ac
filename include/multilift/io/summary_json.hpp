#pragma once
// summary.json: what a run was (the resolved scenario, every default filled in, with
// the YAML key names so it can be loaded again as a scenario) and how it went.
#include <string>
#include <utility>
#include <vector>

#include "multilift/io/scenario.hpp"
#include "multilift/sim/simulation.hpp"

namespace multilift {

// Named scalar results added by the caller (e.g. energy drift), in the given order.
using Figures = std::vector<std::pair<std::string, double>>;

// The resolved scenario as a JSON object (ending in a newline); valid input for
// load_scenario_file.
std::string scenario_json(const Scenario& resolved);

// {"multilift_version", "status" ("ok" or the error), "steps", "t_final",
//  "wall_seconds", "scenario_file", "scenario", "final_state", "figures"}.
std::string summary_json(const Scenario& resolved, const SimulationOutcome& outcome,
                         const Figures& figures = {});

// Replaces `path` with `text`. Throws std::runtime_error naming the path and reason.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace multilift

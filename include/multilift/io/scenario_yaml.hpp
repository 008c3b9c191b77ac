#pragma once
// YAML scenario files: loading with validation, and `--set key.path=value` overrides.
// The keys are those of Scenario::describe() (docs/scenarios.md).
#include <string>
#include <vector>

#include "multilift/io/scenario_error.hpp"
#include "multilift/sim/scenario.hpp"

namespace multilift {

// Reads and validates a scenario file. Each override is "key.path=value", where the
// value is YAML (a number, a string, or a flow list such as [0, 0, 1]) and list
// entries are numbered from 1 (`vehicles.2.mass=0.8`). Overrides are applied before
// validation, in order. Throws ScenarioError for anything it rejects.
Scenario load_scenario_file(const std::string& path,
                            const std::vector<std::string>& overrides = {});

// Same, from YAML text; `source` names it in messages.
Scenario parse_scenario(const std::string& yaml, const std::string& source,
                        const std::vector<std::string>& overrides = {});

}  // namespace multilift

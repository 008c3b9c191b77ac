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

// A ScenarioError at `key` (dots, e.g. "log.every") of the scenario file `path` read
// with `overrides`, for a check made after loading: at the key's line, "(from --set)"
// when the value came from an override, line 0 when the key is not written (a default).
ScenarioError scenario_key_error(const std::string& path,
                                 const std::vector<std::string>& overrides,
                                 const std::string& key, const std::string& message);

}  // namespace multilift

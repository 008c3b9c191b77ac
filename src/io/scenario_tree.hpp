#pragma once
// The steps of loading a scenario, for the loader and for ScenarioDocument.
#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>

#include "multilift/sim/scenario.hpp"
#include "overrides.hpp"
#include "utf8.hpp"

namespace multilift::detail {

// YAML text -> tree, or ScenarioError "YAML syntax error" at its line; text that is not
// UTF-8 is rejected at the line and column of its first bad byte.
YAML::Node parse_yaml(const std::string& yaml, const std::string& source);
// A file's text, or ScenarioError naming the reason.
std::string read_file(const std::string& path);
// The tree read and validated as a scenario; values at `origins` are reported as
// coming from the command line (or Python).
Scenario read_scenario_tree(const YAML::Node& root, const std::string& source,
                            const SetPaths& origins);

}  // namespace multilift::detail

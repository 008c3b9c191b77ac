// Scenario files: YAML text, --set overrides, then the fields of Scenario::describe()
// read and checked by YamlArchive (docs/scenarios.md lists every key).
#include "multilift/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "key_collector.hpp"
#include "overrides.hpp"
#include "scenario_tree.hpp"
#include "yaml_archive.hpp"
#include "yaml_reader.hpp"

namespace multilift {

namespace detail {

Scenario read_scenario_tree(const YAML::Node& root, const std::string& source,
                            const SetPaths& origins) {
  try {
    if (!root.IsDefined() || root.IsNull())
      throw ScenarioError(source, 0, "", "the scenario is empty");
    const Reader reader(source, origins);
    Scenario s;
    s.source = source;
    s.name = std::filesystem::path(source).stem().string();
    if (s.name.empty()) s.name = "scenario";
    reader.check_map(root, "", keys_of([&s](Archive& a) { s.describe(a); }),
                     "a map of scenario keys");
    YamlArchive archive(reader, root, "");
    s.describe(archive);
    return s;
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ScenarioError(source, line, "", "cannot read the scenario: " + e.msg);
  } catch (const std::exception& e) {
    throw ScenarioError(source, 0, "", std::string("cannot read the scenario: ") + e.what());
  }
}

YAML::Node parse_yaml(const std::string& yaml, const std::string& source) {
  try {
    return YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ScenarioError(source, line, "", "YAML syntax error: " + e.msg);
  }
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(path, 0, "", "is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(path, 0, "", std::string("cannot open the file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw ScenarioError(path, 0, "", std::string("cannot read the file: ") + std::strerror(errno));
  return text.str();
}

}  // namespace detail

Scenario parse_scenario(const std::string& yaml, const std::string& source,
                        const std::vector<std::string>& overrides) {
  YAML::Node root = detail::parse_yaml(yaml, source);
  detail::SetPaths origins;
  try {
    for (const std::string& o : overrides) detail::apply_override(root, o, source, origins);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ScenarioError(source, line, "", "cannot read the scenario: " + e.msg);
  }
  return detail::read_scenario_tree(root, source, origins);
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_scenario(detail::read_file(path), path, overrides);
}

}  // namespace multilift

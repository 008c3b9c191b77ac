// Scenario files: YAML text, --set overrides, then the fields of Scenario::describe()
// read and checked by YamlArchive (docs/scenarios.md lists every key).
#include "multilift/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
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

std::size_t invalid_utf8(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the range of the second byte
    if (c < 0x80)
      len = 1;
    else if (c >= 0xC2 && c <= 0xDF)
      len = 2;
    else if (c == 0xE0)
      len = 3, lo = 0xA0;
    else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF)
      len = 3;
    else if (c == 0xED)
      len = 3, hi = 0x9F;  // no UTF-16 surrogates
    else if (c == 0xF0)
      len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3)
      len = 4;
    else if (c == 0xF4)
      len = 4, hi = 0x8F;  // nothing above U+10FFFF
    else
      return i;
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      const unsigned b = p[i + k];
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return i;
    }
    i += len;
  }
  return std::string_view::npos;
}

std::string printable(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t bad = invalid_utf8(s.substr(i));
    const std::size_t good = bad == std::string_view::npos ? s.size() - i : bad;
    for (std::size_t k = 0; k < good; ++k) {
      const unsigned char c = static_cast<unsigned char>(s[i + k]);
      if (c < 0x20 || c == 0x7F) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02X", c);
        out += buf;
      } else {
        out += static_cast<char>(c);
      }
    }
    i += good;
    if (i < s.size()) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned char>(s[i]));
      out += buf;
      ++i;
    }
  }
  return out;
}

YAML::Node parse_yaml(const std::string& yaml, const std::string& source) {
  if (const std::size_t bad = invalid_utf8(yaml); bad != std::string_view::npos) {
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(
                                     yaml.begin(), yaml.begin() + static_cast<long>(bad), '\n'));
    const std::size_t start = yaml.rfind('\n', bad == 0 ? 0 : bad - 1);
    const std::size_t column = bad - (start == std::string::npos || bad == 0 ? 0 : start + 1) + 1;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "not UTF-8 text: byte 0x%02X at column %zu is not part of a UTF-8 character "
                  "(scenario and sweep files are UTF-8)",
                  static_cast<unsigned char>(yaml[bad]), column);
    throw ScenarioError(source, static_cast<int>(line), "", buf);
  }
  try {
    return YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ScenarioError(source, line, "", "YAML syntax error: " + e.msg);
  }
}

std::string read_file(const std::string& path) {
  if (invalid_utf8(path) != std::string_view::npos)
    throw ScenarioError(printable(path), 0, "",
                        "the file's name is not UTF-8 (outputs record it); rename the file");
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

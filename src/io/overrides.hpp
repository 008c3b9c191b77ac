#pragma once
// `--set key.path=value` overrides, applied to the parsed YAML tree before validation.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

namespace multilift::detail {

// Key paths whose values came from --set or from Python (and the maps created to hold
// them), so that errors found there cite where the value came from instead of a line
// of the file.
class SetPaths {
 public:
  void add(std::string path, std::string origin = "from --set") {
    paths_.push_back({std::move(path), std::move(origin)});
  }
  // True if `key` is one of the paths or lies inside one.
  bool covers(const std::string& key) const { return origin(key) != nullptr; }
  // Where the value at `key` came from ("from --set"), or null for the file.
  const std::string* origin(const std::string& key) const;

  // Keys `key=null` removed that were not there: the loader checks that each is a key
  // it knows (a misspelt section must not pass for one switched off).
  std::vector<std::string> absent;

 private:
  std::vector<std::pair<std::string, std::string>> paths_;
};

// Applies one "key.path=value" to `root`. List entries are numbered from 1. A missing
// map entry is created (validation later rejects it if the key is unknown); a path
// through a scalar, an entry number out of range or a malformed assignment throws
// ScenarioError with `file`, line 0 and the path as key.
void apply_override(YAML::Node& root, const std::string& assignment, const std::string& file,
                    SetPaths& origins);

// A value as YAML flow text ("[0, 0, 1]", "{theta: 90, phi: 80}"), which apply_value
// and ScenarioDocument::set read back as the same value.
std::string flow_text(const YAML::Node& n);
// The one YAML document of `text` (null when there is none). yaml-cpp's Load reads the
// first document and drops the rest without a word ("[1, 2]x" is [1, 2], and so is a
// file going on after ---); here `second_line` is the 1-based line where a second one
// starts, 0 when there is none. YAML::Exception on a syntax error; ExpansionTooLarge
// when the first document, its aliases expanded, holds more than max_expanded_nodes
// nodes, or an alias lies inside the node it names.
YAML::Node load_single(const std::string& text, int& second_line);

// The most nodes (scalars, lists, maps) one document may hold with every alias
// expanded: about what a file of the size limit (4 MiB) holds written out, two bytes a
// node ("1,"), so that with aliases no document costs more to walk than such a file
// (0.15 s; docs/hardening.md, "Limits of input").
constexpr std::uint64_t max_expanded_nodes = 2'000'000;

// Why load_single refused a document: at `line` (1-based, in the text it was given), the
// alias `*alias` (empty for a node that is not an alias) `why`.
struct ExpansionTooLarge {
  int line = 0;
  std::string alias;
  std::string why;
  // "the alias *a8 makes ...", or "a node makes ..."
  std::string message() const;
};

// Removes the key at `key` (dots, list entries from 1) from its map, as `--set
// key=null` does: an optional section is then off, a key with a default back to it, and
// a required one missing (named with `origin`). A key that is not there is left so; a
// list entry cannot be removed (ScenarioError).
void remove_value(YAML::Node& root, const std::string& key, const std::string& file,
                  SetPaths& origins, const std::string& origin);

// Sets the value at `key` (dots, list entries from 1) as apply_override does, recording
// `origin` for messages.
void apply_value(YAML::Node& root, const std::string& key, const YAML::Node& value,
                 const std::string& file, SetPaths& origins, const std::string& origin);

}  // namespace multilift::detail

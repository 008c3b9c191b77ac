#pragma once
// `--set key.path=value` overrides, applied to the parsed YAML tree before validation.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace multilift::detail {

// Key paths whose values came from --set (and the maps created to hold them), so that
// errors found there cite the command line instead of a line of the file.
class SetPaths {
 public:
  void add(std::string path) { paths_.push_back(std::move(path)); }
  // True if `key` is one of the paths or lies inside one.
  bool covers(const std::string& key) const;

 private:
  std::vector<std::string> paths_;
};

// Applies one "key.path=value" to `root`. List entries are numbered from 1. A missing
// map entry is created (validation later rejects it if the key is unknown); a path
// through a scalar, an entry number out of range or a malformed assignment throws
// ScenarioError with `file`, line 0 and the path as key.
void apply_override(YAML::Node& root, const std::string& assignment, const std::string& file,
                    SetPaths& origins);

}  // namespace multilift::detail

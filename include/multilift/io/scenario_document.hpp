#pragma once
// A scenario being edited, as Python's Scenario objects hold it: the YAML tree of its
// file, the --set overrides and the edits made since, validated by reading the tree
// through Scenario::describe() again, so that an edit gets exactly the checks and
// messages a file or --set gets. The keys of any section come from the same field list.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "multilift/io/scenario_error.hpp"
#include "multilift/sim/scenario.hpp"

namespace multilift {

// A key of a section: its name, what it is, its unit, and whether it is required.
struct FieldDoc {
  std::string key, doc, unit;
  bool required = false;
  std::string kind;  // "number", "vector", "section", "sections", "typed section", ...
};

class ScenarioDocument {
 public:
  // YAML text (or JSON) named `source` in messages, with --set overrides. Throws
  // ScenarioError if it does not validate.
  ScenarioDocument(const std::string& text, const std::string& source,
                   const std::vector<std::string>& overrides = {});
  static ScenarioDocument from_file(const std::string& path,
                                    const std::vector<std::string>& overrides = {});
  // An independent copy (the tree is cloned), to try edits on.
  ScenarioDocument copy() const;

  // Sets the value at `path` (names separated by dots, list entries numbered from 1) to
  // `json`, a JSON value (a number, string, list or object). Checked when the document
  // is next resolved; messages about it end in "(set in Python)", or in `origin`.
  // Throws ScenarioError for a path that cannot exist or a value that is not JSON.
  void set(const std::string& path, const std::string& json,
           const std::string& origin = "set in Python");
  // "key.path=value" exactly as --set.
  void set_override(const std::string& assignment);

  // Validates the edits; throws ScenarioError (the edits stay, to be corrected).
  const Scenario& resolve();
  bool pending() const { return pending_; }
  // The last scenario that validated.
  const Scenario& resolved() const { return resolved_; }
  // The resolved scenario as JSON (scenario_json), after resolve().
  std::string json();

  // The keys of the section at `path` ("" for the top, "vehicles.2", "controller"), for
  // the type the document has there now. Throws ScenarioError if `path` names no section.
  std::vector<FieldDoc> fields(const std::string& path) const;

  // Every change to the file's text so far, as "key.path=value" assignments in order
  // (the --set equivalent, values as YAML flow text).
  const std::vector<std::string>& edits() const { return edits_; }
  const std::string& source() const { return source_; }

 private:
  struct Tree;  // the YAML tree and where its values came from
  std::string source_;
  std::shared_ptr<Tree> tree_;
  Scenario resolved_;
  bool pending_ = false;
  std::vector<std::string> edits_;
};

}  // namespace multilift

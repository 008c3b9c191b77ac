#include "multilift/io/scenario_document.hpp"

#include <yaml-cpp/yaml.h>

#include "did_you_mean.hpp"
#include "key_collector.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/spec/typed_variant.hpp"
#include "overrides.hpp"
#include "scenario_tree.hpp"

namespace multilift {

struct ScenarioDocument::Tree {
  YAML::Node root;
  detail::SetPaths origins;
};

namespace {

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (!path.empty()) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? dot : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

// Walks describe() down `parts` and collects the keys of the section reached; a typed
// section takes the type the tree has there now, if any.
class FieldFinder final : public ForwardingArchive {
 public:
  FieldFinder(std::vector<std::string> parts, YAML::Node tree, std::string where,
              detail::KeyCollector& out, bool& found)
      : parts_(std::move(parts)),
        tree_(std::move(tree)),
        where_(std::move(where)),
        out_(out),
        found_(found) {
    if (parts_.empty()) found_ = true;
  }

  void section(const Field& f, const Describe& fields) override {
    if (collecting()) return leaf(f, "section");
    if (parts_[0] != f.key) return;
    FieldFinder sub(rest(1), child(f.key), path(f.key), out_, found_);
    fields(sub);
  }
  void sections(const Field& f, const SectionList& list) override {
    if (collecting()) return leaf(f, "list of sections");
    if (parts_[0] != f.key || parts_.size() < 2) return;
    const std::string& index = parts_[1];
    if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos) return;
    const std::size_t k = std::stoul(index);
    if (k < 1 || k > list.size()) return;
    YAML::Node entry;
    if (const YAML::Node t = child(f.key); t.IsSequence() && k <= t.size()) entry = t[k - 1];
    FieldFinder sub(rest(2), entry, path(f.key) + "." + index, out_, found_);
    list.entry(k - 1, sub);
  }
  void typed_section(const Field& f, TypedSection& s, const SpecContext&,
                     const char* noun) override {
    if (collecting()) return leaf(f, "typed section");
    if (parts_[0] != f.key) return;
    const YAML::Node node = child(f.key);
    std::string type = s.type();
    if (node.IsMap())
      if (const YAML::Node t = static_cast<const YAML::Node&>(node)["type"]; t && t.IsScalar())
        for (const std::string& name : s.types())
          if (name == t.Scalar()) type = name;
    FieldFinder sub(rest(1), node, path(f.key), out_, found_);
    if (sub.collecting())
      out_.fields.push_back({"type", std::string("one of the ") + noun + "s", "", false, "choice"});
    s.describe_type(type, sub);
  }

 protected:
  // Only the keys of the section reached are collected; fields on the way are passed.
  void leaf(const Field& f, const char* kind) override {
    if (collecting()) out_.fields.push_back({f.key, f.doc, f.unit, f.required, kind});
  }

 private:
  bool collecting() const { return parts_.empty(); }
  std::vector<std::string> rest(std::size_t k) const {
    return {parts_.begin() + static_cast<long>(std::min(k, parts_.size())), parts_.end()};
  }
  YAML::Node child(const char* key) const {
    if (!tree_.IsMap()) return YAML::Node();
    return static_cast<const YAML::Node&>(tree_)[key];
  }
  std::string path(const char* key) const { return where_.empty() ? key : where_ + "." + key; }

  std::vector<std::string> parts_;
  YAML::Node tree_;
  std::string where_;
  detail::KeyCollector& out_;
  bool& found_;
};

}  // namespace

ScenarioDocument::ScenarioDocument(const std::string& text, const std::string& source,
                                   const std::vector<std::string>& overrides)
    : source_(source), tree_(std::make_shared<Tree>()) {
  tree_->root = detail::parse_yaml(text, source);
  try {
    for (const std::string& o : overrides) {
      detail::apply_override(tree_->root, o, source, tree_->origins);
      edits_.push_back(o);
    }
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source, 0, "", std::string("cannot read the scenario: ") + e.what());
  }
  resolved_ = detail::read_scenario_tree(tree_->root, source_, tree_->origins);
}

ScenarioDocument ScenarioDocument::from_file(const std::string& path,
                                             const std::vector<std::string>& overrides) {
  return ScenarioDocument(detail::read_file(path), path, overrides);
}

ScenarioDocument ScenarioDocument::copy() const {
  ScenarioDocument d = *this;
  d.tree_ = std::make_shared<Tree>(*tree_);
  // reset, not =: a yaml-cpp Node is a reference, and assigning to the copied one would
  // write the clone into the original's tree and leave both sharing it.
  d.tree_->root.reset(YAML::Clone(tree_->root));
  return d;
}

void ScenarioDocument::set(const std::string& path, const std::string& json,
                           const std::string& origin) {
  if (detail::invalid_utf8(path) != std::string_view::npos ||
      detail::invalid_utf8(json) != std::string_view::npos)
    throw ScenarioError(
        source_, 0, detail::printable(path),
        "the value " + detail::printable(json) + " is not UTF-8 text (" + origin + ")");
  YAML::Node value;
  int second = 0;
  try {
    value = detail::load_single(json, second);
  } catch (const YAML::Exception&) {
    second = -1;
  } catch (const detail::ExpansionTooLarge& e) {
    throw ScenarioError(source_, 0, path, e.message() + " (" + origin + ")");
  }
  if (second) throw ScenarioError(source_, 0, path, "not a JSON value: " + detail::printable(json));
  // null switches a section off, as `--set section=null` (a sweep's `set`, Python's None).
  if (value.IsNull())
    detail::remove_value(tree_->root, path, source_, tree_->origins, origin);
  else
    detail::apply_value(tree_->root, path, value, source_, tree_->origins, origin);
  edits_.push_back(path + "=" + detail::flow_text(value));
  pending_ = true;
}

void ScenarioDocument::set_override(const std::string& assignment) {
  detail::apply_override(tree_->root, assignment, source_, tree_->origins);
  edits_.push_back(assignment);
  pending_ = true;
}

const Scenario& ScenarioDocument::resolve() {
  if (pending_) {
    resolved_ = detail::read_scenario_tree(tree_->root, source_, tree_->origins);
    pending_ = false;
  }
  return resolved_;
}

std::string ScenarioDocument::json() {
  return scenario_json(resolve());
}

std::vector<FieldDoc> ScenarioDocument::fields(const std::string& path) const {
  detail::KeyCollector keys;
  bool found = false;
  Scenario s = resolved_;
  FieldFinder finder(split(path), tree_->root, "", keys, found);
  s.describe(finder);
  if (!found)
    throw ScenarioError(
        source_, 0, path,
        "is not a section of the scenario (keys there: " + detail::join_names(keys.keys()) + ")");
  std::vector<FieldDoc> out;
  for (const detail::FieldInfo& f : keys.fields)
    out.push_back({f.key, f.doc, f.unit, f.required, f.kind});
  return out;
}

}  // namespace multilift

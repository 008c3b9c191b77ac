#include "overrides.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string_view>

#include "multilift/io/scenario_error.hpp"
#include "scenario_tree.hpp"

namespace multilift::detail {

namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

const char* kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      return "a single value";
    case YAML::NodeType::Null:
      return "empty";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "undefined";
  }
}

// Entry number `part` (from 1) of a list of `size` entries, or throws.
std::size_t entry_index(const std::string& part, std::size_t size, const std::string& parent,
                        const std::string& file, const std::string& key) {
  std::size_t k = 0;
  const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), k);
  if (ec != std::errc() || ptr != part.data() + part.size() || k < 1 || k > size) {
    throw ScenarioError(file, 0, key,
                        "--set: '" + parent + "' is a list of " + std::to_string(size) +
                            (size == 1 ? " entry" : " entries") + ", so '" + parent + "." + part +
                            "' does not exist (entries are numbered from 1)");
  }
  return k - 1;
}

void check_path(const std::string& key, const std::string& assignment, const std::string& file) {
  for (const std::string& p : split_path(key)) {
    if (p.empty() || p.find_first_of(" \t") != std::string::npos) {
      throw ScenarioError(file, 0, key,
                          "--set expects key.path=value with names separated by single dots "
                          "(for example vehicles.2.mass=0.8), found '" +
                              assignment + "'");
    }
  }
}

}  // namespace

const std::string* SetPaths::origin(const std::string& key) const {
  const std::string* found = nullptr;
  for (const auto& [p, origin] : paths_) {
    if (key == p ||
        (key.size() > p.size() && key.compare(0, p.size(), p) == 0 && key[p.size()] == '.'))
      found = &origin;
  }
  return found;
}

std::string flow_text(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

namespace {

// Where the latest document started, and how many nodes the first one holds with its
// aliases expanded; builds nothing. yaml-cpp's tree shares an aliased node, so a few
// hundred bytes (9 levels of `&a [*b, *b, ...]` ten times over) make a tree of a
// billion nodes for whatever walks it: counted here, as the events arrive, and refused
// at the alias that passes the limit, before anything walks the tree.
class DocumentCheck final : public YAML::EventHandler {
 public:
  int line = 0;  // 1-based
  void OnDocumentStart(const YAML::Mark& mark) override {
    line = mark.line + 1;
    ++documents_;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (documents_ != 1) return;
    const std::uint64_t size = anchor < sizes_.size() ? sizes_[anchor] : 0;
    if (size == open)
      throw ExpansionTooLarge{mark.line + 1, name(anchor),
                              "is inside the node it names, which would hold itself without "
                              "end; a scenario has no such node"};
    add(mark, size, anchor);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    leaf(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    start(mark, anchor);
  }
  void OnSequenceEnd() override { end(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    start(mark, anchor);
  }
  void OnMapEnd() override { end(); }
  void OnAnchor(const YAML::Mark&, const std::string& anchor_name) override {
    if (documents_ == 1) pending_name_ = anchor_name;
  }

 private:
  static constexpr std::uint64_t open = std::numeric_limits<std::uint64_t>::max();

  std::string name(YAML::anchor_t anchor) const {
    return anchor < names_.size() ? names_[anchor] : std::string();
  }
  // Anchors are numbered from 1 in the order they appear; OnAnchor names the next one.
  void define(YAML::anchor_t anchor, std::uint64_t size) {
    if (anchor == YAML::NullAnchor) return;
    if (anchor >= sizes_.size()) {
      sizes_.resize(anchor + 1, 0);
      names_.resize(anchor + 1);
    }
    sizes_[anchor] = size;
    if (!pending_name_.empty()) names_[anchor] = std::move(pending_name_);
    pending_name_.clear();
  }
  void add(const YAML::Mark& mark, std::uint64_t size, YAML::anchor_t alias) {
    // No overflow: each addition is at most the limit, and the total stops at it.
    nodes_ += size;
    if (nodes_ > max_expanded_nodes)
      throw ExpansionTooLarge{
          mark.line + 1, alias == YAML::NullAnchor ? std::string() : name(alias),
          "makes the document hold more than " + std::to_string(max_expanded_nodes) +
              " nodes with its aliases expanded (the limit of scenario and sweep files)"};
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (documents_ != 1) return;
    add(mark, 1, YAML::NullAnchor);
    define(anchor, 1);
  }
  void start(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (documents_ != 1) return;
    starts_.push_back({nodes_, anchor});
    define(anchor, open);
    add(mark, 1, YAML::NullAnchor);
  }
  void end() {
    if (documents_ != 1 || starts_.empty()) return;
    const auto [at, anchor] = starts_.back();
    starts_.pop_back();
    if (anchor != YAML::NullAnchor) sizes_[anchor] = nodes_ - at;
  }

  int documents_ = 0;
  std::uint64_t nodes_ = 0;  // of the first document, aliases expanded
  std::vector<std::pair<std::uint64_t, YAML::anchor_t>> starts_;  // the open collections
  std::vector<std::uint64_t> sizes_;  // by anchor: its node's size expanded, or `open`
  std::vector<std::string> names_;
  std::string pending_name_;
};

}  // namespace

std::string ExpansionTooLarge::message() const {
  return (alias.empty() ? std::string("a node") : "the alias *" + alias) + " " + why;
}

YAML::Node load_single(const std::string& text, int& second_line) {
  // The parser is asked for two documents, never more: on a stray token (",") it does not
  // advance, and yaml-cpp's LoadAll, which asks until there are none, never returns. The
  // first pass also counts the nodes with aliases expanded, before a tree exists.
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentCheck check;
  second_line = parser.HandleNextDocument(check) && parser.HandleNextDocument(check)
                    ? std::max(check.line, 1)
                    : 0;
  return YAML::Load(text);
}

void apply_override(YAML::Node& root, const std::string& assignment, const std::string& file,
                    SetPaths& origins) {
  if (invalid_utf8(assignment) != std::string_view::npos)
    throw ScenarioError(file, 0, printable(assignment.substr(0, assignment.find('='))),
                        "--set: the assignment '" + printable(assignment) + "' is not UTF-8 text");
  if (unprintable_yaml(assignment) != std::string_view::npos)
    throw ScenarioError(file, 0, printable(assignment.substr(0, assignment.find('='))),
                        "--set: the assignment '" + printable(assignment) +
                            "' holds a control character, which YAML text may not hold");
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw ScenarioError(file, 0, assignment,
                        "--set expects key.path=value (for example integrator.step=1e-4), "
                        "found no '='");
  }
  const std::string key = trim(std::string_view(assignment).substr(0, eq));
  const std::string text = assignment.substr(eq + 1);
  check_path(key, assignment, file);
  YAML::Node value;
  int second = 0;
  try {
    value = load_single(text, second);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file, 0, key,
                        "--set value '" + printable(text) + "' is not valid YAML: " + e.msg);
  } catch (const ExpansionTooLarge& e) {
    throw ScenarioError(file, 0, key, "--set value: " + e.message());
  }
  if (second)
    throw ScenarioError(file, 0, key,
                        "--set value '" + printable(text) +
                            "' is not one YAML value: text follows the value " + flow_text(value) +
                            " (quote the whole value to make it a string)");
  // `section=null` (or ~) switches a section off; an empty value is still a value that
  // the loader names ("found nothing"), not a removal the user may not have meant.
  if (value.IsNull() && !trim(text).empty())
    remove_value(root, key, file, origins, "from --set");
  else
    apply_value(root, key, value, file, origins, "from --set");
}

void remove_value(YAML::Node& root, const std::string& key, const std::string& file,
                  SetPaths& origins, const std::string& origin) {
  check_path(key, key, file);
  const std::vector<std::string> parts = split_path(key);
  // Recorded first: a required key removed is then missing "(from --set)".
  origins.add(key, origin);
  YAML::Node cur = root;
  std::string walked;
  for (std::size_t k = 0; k < parts.size(); ++k, walked += (walked.empty() ? "" : ".") + parts[k - 1]) {
    const bool last = k + 1 == parts.size();
    if (cur.IsMap()) {
      const YAML::Node& view = cur;
      YAML::Node child = view[parts[k]];
      if (!child.IsDefined()) {  // not there: already off, if the loader knows the key
        origins.absent.push_back(key);
        return;
      }
      if (last) {
        cur.remove(parts[k]);
        return;
      }
      cur.reset(child);
    } else if (cur.IsSequence()) {
      const std::size_t idx = entry_index(parts[k], cur.size(), walked, file, key);
      if (last)
        throw ScenarioError(file, 0, key,
                            "null removes a key of a map; '" + walked +
                                "' is a list, whose entries cannot be removed one by one (" +
                                origin + "; set the whole list, e.g. " + walked + "=[...])");
      const YAML::Node& view = cur;
      YAML::Node child = view[idx];
      cur.reset(child);
    } else {
      origins.absent.push_back(key);  // through a value or nothing: not there to remove
      return;
    }
  }
}

void apply_value(YAML::Node& root, const std::string& key, const YAML::Node& value,
                 const std::string& file, SetPaths& origins, const std::string& origin) {
  check_path(key, key, file);
  const std::vector<std::string> parts = split_path(key);
  if (!root.IsMap()) {
    if (root.IsNull() || !root.IsDefined()) {
      root = YAML::Node(YAML::NodeType::Map);
    } else {
      throw ScenarioError(file, 0, key, "--set: the scenario is not a map of keys");
    }
  }

  YAML::Node cur = root;
  std::string walked;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& part = parts[k];
    const bool last = k + 1 == parts.size();
    const std::string here = walked.empty() ? part : walked + "." + part;
    if (cur.IsMap()) {
      const YAML::Node& view = cur;
      YAML::Node child = view[part];
      if (last) {
        cur[part] = value;
        break;
      }
      if (!child.IsDefined() || child.IsNull()) {
        const std::string& next = parts[k + 1];
        if (next.find_first_not_of("0123456789") == std::string::npos) {
          throw ScenarioError(file, 0, key,
                              "--set: '" + here + "' is not in the scenario, so its entry '" +
                                  here + "." + next + "' does not exist; set the whole list, " +
                                  "e.g. " + here + "=[...]");
        }
        cur[part] = YAML::Node(YAML::NodeType::Map);
        origins.add(here, origin);
        // reset() rebinds `cur`; operator= would assign through to the node it names.
        cur.reset(YAML::Node(view[part]));
      } else {
        cur.reset(child);
      }
    } else if (cur.IsSequence()) {
      const std::size_t idx = entry_index(part, cur.size(), walked, file, key);
      if (last) {
        cur[idx] = value;
        break;
      }
      const YAML::Node& view = cur;
      YAML::Node child = view[idx];
      cur.reset(child);
    } else {
      throw ScenarioError(file, 0, key,
                          "--set: '" + walked + "' is " + kind(cur) +
                              ", not a map or a list, so '" + here + "' does not exist");
    }
    walked = here;
  }
  origins.add(key, origin);
}

}  // namespace multilift::detail

#pragma once
// Reading scenario values from a YAML tree, with messages a user can act on: each
// rejection is a ScenarioError with the file, the 1-based line, the key path (list
// entries numbered from 1) and what was expected and found.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "did_you_mean.hpp"
#include "multilift/geometry/types.hpp"
#include "multilift/io/scenario_error.hpp"
#include "multilift/spec/format.hpp"
#include "overrides.hpp"

namespace multilift::detail {

inline std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

inline std::string entry_path(const std::string& path, std::size_t index0) {
  return path + "." + std::to_string(index0 + 1);
}

inline std::string num(double v) {
  return number_text(v);
}
inline std::string sci(double v) {
  return sci_text(v);
}
inline std::string vec_text(const Vec3& v) {
  return vector_text(v);
}

// " [unit]", or nothing without a unit.
inline std::string bracket(const std::string& unit) {
  return unit.empty() ? std::string() : " [" + unit + "]";
}

inline std::string count_text(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

inline bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// How a value looks to the user, for "expected X, found Y".
inline std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      if (n.Tag() == "!") return "the quoted string \"" + n.Scalar() + "\"";
      return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(n.size()) + (n.size() == 1 ? " entry" : " entries");
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

// The keys a section accepts when its `type` is `type`.
struct TypeKeys {
  std::string type;
  std::vector<std::string> keys;
};

// Keys scenario files had and no longer have, with where their meaning went: refused
// with that, rather than as a typo.
inline const char* moved_key(const std::string& key) {
  static constexpr std::pair<const char*, const char*> moved[] = {
      {"controller.attitude",
       "the load's desired attitude is part of the reference: reference.attitude: {type: "
       "fixed, R: [[...], [...], [...]]} (docs/model.md §16)"},
      {"controller.attitude_rate",
       "the load's desired attitude is part of the reference: reference.attitude: {type: "
       "heading, yaw_rate: W, R: ...} turns R about e3 at W rad/s (docs/model.md §16)"},
  };
  for (const auto& [from, to] : moved)
    if (key == from) return to;
  return nullptr;
}

// The wording of messages. Sweep files keep theirs, which predate the scenario
// reader's and which users and scripts match: "unknown key (did you mean 'x'?);
// expected one of: ...", "is required", "expected a text", the form of a list or
// section in the field's own words, an entry's messages at its list's key, and numbers
// as yaml-cpp reads them (a quoted "5" is 5). Scenario files say what was found.
enum class Dialect { scenario, sweep };

// Thrown to give up a field whose rejection would only repeat one already recorded (a
// required key missing because the file misspelt it); YamlArchive drops it.
struct AlreadyReported {};

class Reader {
 public:
  Reader(std::string file, const SetPaths& origins, Dialect dialect = Dialect::scenario)
      : file_(std::move(file)), origins_(origins), dialect_(dialect) {}

  const std::string& file() const { return file_; }
  bool sweep() const { return dialect_ == Dialect::sweep; }

  // A reading goes on past a rejected key, so that one attempt names them all
  // (docs/scenarios.md, "All errors at once"): YamlArchive records each rejection here
  // and throw_errors() ends the reading with all of them, the first max_errors kept.
  static constexpr std::size_t max_errors = 20;
  void record(const ScenarioError& e) const {
    for (ScenarioError& one : e.errors()) {
      rejected_keys_.push_back(one.key());
      if (errors_.size() < max_errors)
        errors_.push_back(std::move(one));
      else
        ++dropped_;
    }
    dropped_ += e.count() - e.errors().size();
  }
  // Runs `read`; a rejection in it is recorded (one already reported is dropped) and the
  // reading goes on after it.
  template <class F>
  void go_on(const F& read) const {
    try {
      read();
    } catch (const ScenarioError& e) {
      record(e);
    } catch (const AlreadyReported&) {
    }
  }
  bool rejected() const { return !errors_.empty(); }
  // Whether the value at `key` itself was rejected (not one inside it).
  bool rejected(const std::string& key) const {
    return std::find(rejected_keys_.begin(), rejected_keys_.end(), key) != rejected_keys_.end();
  }
  void throw_errors() const {
    if (!errors_.empty()) throw ScenarioError::all_of(errors_, dropped_);
  }
  // The key of entry i of the list at `key` in messages.
  std::string entry_key(const std::string& key, std::size_t index0) const {
    return sweep() ? key : entry_path(key, index0);
  }

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& key,
                         std::string message) const {
    int line = mark.line >= 0 ? mark.line + 1 : 0;
    if (const std::string* origin = origins_.origin(key)) {
      line = 0;
      message += " (" + *origin + ")";
    }
    throw ScenarioError(file_, line, key, std::move(message));
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, std::string message) const {
    // yaml-cpp places an empty value ("gravity:") at the next token, often lines later,
    // and a block list or map at its first entry; its key is where the user looks.
    const bool block = (n.IsSequence() || n.IsMap()) && n.Style() == YAML::EmitterStyle::Block;
    if ((n.IsNull() || block) && !sweep()) {
      const auto at = key_marks_.find(key);
      if (at != key_marks_.end()) fail(at->second, key, std::move(message));
    }
    fail(n.Mark(), key, std::move(message));
  }

  // Rejects a non-map, duplicate keys and unknown keys (suggesting the closest known).
  // `where` completes "known keys ...", e.g. "here" or "for type relative".
  // Each bad key is recorded and the others read on; only a non-map throws. Keys in
  // `reported` were named already (check_typed_map).
  void check_map(const YAML::Node& map, const std::string& path,
                 const std::vector<std::string>& known, const std::string& what,
                 const std::string& where = "here",
                 const std::vector<std::string>& reported = {}) const {
    if (!map.IsMap())
      fail(map, path,
           "expected " + what + " (keys: " + join_names(known) + "), found " + describe(map));
    if (sweep()) {
      std::vector<std::string> given;
      for (const auto& entry : map) {
        const std::string name = entry.first.Scalar();
        if (contains(given, name)) {  // YAML keeps the first; the second would be lost
          go_on([&] {
            fail(entry.first, child_path(path, name), "key '" + name + "' appears twice");
          });
          continue;
        }
        given.push_back(name);
        if (contains(known, name)) continue;
        const std::string guess = closest_match(name, known);
        if (!guess.empty()) suggested_.push_back(child_path(path, guess));
        go_on([&] {
          fail(entry.first, child_path(path, name),
               "unknown key" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                   "; expected one of: " + join_names(known));
        });
      }
      return;
    }
    std::vector<std::string> seen;
    for (const auto& entry : map) {
      const YAML::Node k = entry.first;
      if (!k.IsScalar()) {
        go_on([&] { fail(k, path, "keys must be plain names, found " + describe(k)); });
        continue;
      }
      const std::string name = k.Scalar();
      const std::string key = child_path(path, name);
      if (contains(reported, name)) continue;
      if (!contains(known, name)) {
        // Past the errors kept, only counted: a file of 250,000 unknown keys costs no
        // message for each.
        if (errors_.size() >= max_errors) {
          ++dropped_;
          continue;
        }
        go_on([&] {
          if (const char* moved = moved_key(key))
            fail(k, key, "'" + key + "' is no longer a key: " + moved);
          std::string msg = "unknown key '" + name + "'";
          const std::string guess = closest_match(name, known);
          if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
          if (!guess.empty()) suggested_.push_back(child_path(path, guess));
          msg += " (known keys " + where + ": " + join_names(known) + ")";
          fail(k, key, msg);
        });
        continue;
      }
      if (contains(seen, name)) {
        go_on([&] { fail(k, key, "key '" + name + "' appears twice"); });
        continue;
      }
      seen.push_back(name);
      key_marks_.emplace(key, k.Mark());
    }
  }

  // check_map for a section whose keys depend on its type (`section` names the section
  // in messages, e.g. "controller"): a key of another type is reported as such.
  void check_typed_map(const YAML::Node& map, const std::string& path, const std::string& section,
                       const std::string& type, const std::vector<TypeKeys>& types) const {
    const auto mine =
        std::find_if(types.begin(), types.end(), [&](const TypeKeys& t) { return t.type == type; });
    if (mine == types.end()) fail(map, path, "unknown " + section + " type '" + type + "'");
    const std::vector<std::string>& known = mine->keys;
    if (!map.IsMap()) check_map(map, path, known, "a map");
    std::vector<std::string> reported;
    for (const auto& entry : map) {
      const YAML::Node k = entry.first;
      if (!k.IsScalar() || contains(known, k.Scalar())) continue;
      std::vector<std::string> owners;
      for (const TypeKeys& t : types)
        if (contains(t.keys, k.Scalar())) owners.push_back(t.type);
      if (owners.empty()) continue;  // a typo: check_map suggests a key
      reported.push_back(k.Scalar());
      go_on([&] {
        fail(k, child_path(path, k.Scalar()),
             "key '" + k.Scalar() + "' applies to " + section + " type " + join_names(owners) +
                 ", not to type " + type + " (keys for type " + type + ": " +
                 join_names(known) + ")");
      });
    }
    check_map(map, path, known, "a map", "for type " + type, reported);
  }

  // The value of `key` in `map`, or an undefined node if absent (never null: an entry
  // written without a value is returned, so that "found nothing" can be reported).
  static YAML::Node get(const YAML::Node& map, const std::string& key) { return map[key]; }

  YAML::Node require(const YAML::Node& map, const std::string& path, const std::string& key,
                     const std::string& what) const {
    YAML::Node n = get(map, key);
    // The file misspelt it, and was told which key it meant.
    if (!n.IsDefined() && contains(suggested_, child_path(path, key))) throw AlreadyReported{};
    if (!n.IsDefined() && sweep()) fail(map, child_path(path, key), "is required");
    if (!n.IsDefined())
      fail(map, child_path(path, key), "missing required key '" + key + "' (" + what + ")");
    return n;
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (sweep()) {
      if (!n.IsScalar()) fail(n, key, "expected a number");
      double x = 0.0;
      if (!YAML::convert<double>::decode(n, x))
        fail(n, key, "expected a number, found '" + n.Scalar() + "'");
      if (!std::isfinite(x)) fail(n, key, "expected a finite number, found " + n.Scalar());
      return x;
    }
    if (!n.IsScalar() || n.Tag() == "!") fail(n, key, "expected a number, found " + describe(n));
    const std::string& s = n.Scalar();
    std::string_view v = s;
    if (!v.empty() && v.front() == '+') v.remove_prefix(1);
    static const char* const yaml_special[] = {".inf",  ".Inf", ".INF", "-.inf", "-.Inf",
                                               "-.INF", ".nan", ".NaN", ".NAN"};
    for (const char* sp : yaml_special)
      if (v == sp) fail(n, key, "expected a finite number, found " + s);
    double x = 0.0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (v.empty() || ptr != v.data() + v.size() || ec == std::errc::invalid_argument)
      fail(n, key, "expected a number, found " + describe(n));
    if (ec == std::errc::result_out_of_range) {
      // Out of range either way: too large, or too near 0 for any double (1e-400).
      const double nearest = std::strtod(std::string(v).c_str(), nullptr);
      if (std::abs(nearest) < 1.0)
        fail(n, key,
             "found " + s + ", nearer to 0 than any double holds (the least is " +
                 "about 4.9e-324)");
      fail(n, key, "expected a finite number, found " + s + ", beyond the largest double");
    }
    if (!std::isfinite(x)) fail(n, key, "expected a finite number, found " + s);
    return x;
  }

  double positive(const YAML::Node& n, const std::string& key, const std::string& unit) const {
    const double x = number(n, key);
    if (!(x > 0.0)) fail(n, key, "must be positive" + bracket(unit) + ", found " + n.Scalar());
    return x;
  }

  double non_negative(const YAML::Node& n, const std::string& key, const std::string& unit) const {
    const double x = number(n, key);
    if (!(x >= 0.0)) fail(n, key, "must be >= 0" + bracket(unit) + ", found " + n.Scalar());
    return x;
  }

  // YAML's true or false (also True, TRUE, False, FALSE); not yes/no, on/off or 1/0.
  bool boolean(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar() && n.Tag() != "!") {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail(n, key, "expected true or false, found " + describe(n));
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (sweep() && !n.IsScalar()) fail(n, key, "expected a text");
    if (!n.IsScalar()) fail(n, key, "expected a name, found " + describe(n));
    return n.Scalar();
  }

  // One of `names`; `noun` names the kind ("method", "controller type") in messages.
  std::string choice(const YAML::Node& n, const std::string& key,
                     const std::vector<std::string>& names, const std::string& noun) const {
    const std::string value = text(n, key);
    if (contains(names, value)) return value;
    if (sweep()) {
      std::string options;
      for (std::size_t k = 0; k < names.size(); ++k)
        options += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
      fail(n, key, "expected " + options + ", found " + value);
    }
    std::string msg = "unknown " + noun + " '" + value + "'";
    const std::string guess = closest_match(value, names);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    // "intensities", "layouts": the plural of the noun, which may end in a consonant and y.
    const bool y_ies = noun.size() > 1 && noun.back() == 'y' &&
                       std::string("aeiou").find(noun[noun.size() - 2]) == std::string::npos;
    std::string nouns = noun;
    if (y_ies) nouns.pop_back();
    nouns += y_ies ? "ies" : "s";
    fail(n, key, msg + " (known " + nouns + ": " + join_names(names) + ")");
  }

  void check_list(const YAML::Node& n, const std::string& key, std::size_t size,
                  const std::string& what) const {
    if (!n.IsSequence() || n.size() != size)
      fail(n, key, "expected " + what + ", found " + describe(n));
  }

  // A list of any length; `what` says what an entry is.
  void check_sequence(const YAML::Node& n, const std::string& key, const std::string& what) const {
    if (!n.IsSequence()) fail(n, key, "expected a list of " + what + ", found " + describe(n));
  }

  // A list with one entry per vehicle; `what` says what an entry is.
  void check_per_vehicle(const YAML::Node& n, const std::string& key, std::size_t count,
                         const std::string& what) const {
    // Without the vehicles, how many entries a list needs is not known.
    if (rejected("vehicles")) throw AlreadyReported{};
    if (!n.IsSequence())
      fail(n, key, "expected a list of " + what + ", one per vehicle, found " + describe(n));
    if (n.size() != count)
      fail(n, key,
           "needs one entry per vehicle: there " + std::string(count == 1 ? "is " : "are ") +
               count_text(count, "vehicle") + ", found " + describe(n));
  }

  Vec3 vec3(const YAML::Node& n, const std::string& key, const std::string& what) const {
    check_list(n, key, 3, "a list of 3 numbers " + what);
    Vec3 v;
    for (std::size_t k = 0; k < 3; ++k) v[k] = number(n[k], entry_path(key, k));
    return v;
  }

  // A direction on S² as spherical angles {theta: DEG, phi: DEG}, as in the paper's
  // Section IV (its ψ is φ): (cos θ sin φ, sin θ sin φ, cos φ), φ from e3.
  Vec3 angles(const YAML::Node& n, const std::string& key) const {
    check_map(n, key, {"theta", "phi"}, "a map {theta: DEG, phi: DEG}");
    const double theta =
        number(require(n, key, "theta", "azimuth θ in degrees"), child_path(key, "theta")) *
        std::numbers::pi / 180.0;
    const double phi =
        number(require(n, key, "phi", "angle φ from e3 in degrees"), child_path(key, "phi")) *
        std::numbers::pi / 180.0;
    return Vec3(std::cos(theta) * std::sin(phi), std::sin(theta) * std::sin(phi), std::cos(phi));
  }

  Mat3 rows3x3(const YAML::Node& n, const std::string& key) const {
    const std::string what = "3 rows of 3 numbers, such as [[1, 0, 0], [0, 1, 0], [0, 0, 1]]";
    check_list(n, key, 3, what);
    Mat3 M;
    for (std::size_t r = 0; r < 3; ++r) {
      const YAML::Node row = n[r];
      const std::string row_key = entry_path(key, r);
      check_list(row, row_key, 3, "a row of 3 numbers");
      for (std::size_t c = 0; c < 3; ++c) M(r, c) = number(row[c], entry_path(row_key, c));
    }
    return M;
  }

 private:

  std::string file_;
  const SetPaths& origins_;
  Dialect dialect_;
  mutable std::vector<ScenarioError> errors_;  // the first max_errors recorded
  mutable std::size_t dropped_ = 0;            // found past them
  mutable std::vector<std::string> rejected_keys_;  // of every error recorded
  mutable std::vector<std::string> suggested_;      // keys a misspelt key was told of
  mutable std::map<std::string, YAML::Mark> key_marks_;  // filled by check_map
};

}  // namespace multilift::detail

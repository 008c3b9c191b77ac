// Reading sweep files (docs/sweeps.md): every key is checked where it is read, and a
// rejection names the file, the line and the key.
#include "multilift/sweep/sweep_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "../io/did_you_mean.hpp"
#include "../io/scenario_tree.hpp"
#include "metric_names.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

namespace {

using nlohmann::json;

struct Reader {
  std::string file;

  int line(const YAML::Node& n) const { return n.Mark().is_null() ? 0 : n.Mark().line + 1; }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& m) const {
    throw ScenarioError(file, line(n), key, m);
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(n, key, "expected a finite number, found " + n.Scalar());
      return v;
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a number, found '" + n.Scalar() + "'");
    }
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a text");
    return n.Scalar();
  }
  std::uint64_t whole(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    const double v = number(n, key);
    if (v != std::floor(v) || v < lo || v > hi)
      fail(n, key,
           "expected a whole number from " + number_text(lo) + " to " + number_text(hi) +
               ", found " + n.Scalar());
    return static_cast<std::uint64_t>(v);
  }
  std::pair<double, double> pair(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 2) fail(n, key, "expected [low, high]");
    const double a = number(n[0], key), b = number(n[1], key);
    if (!(a <= b))
      fail(n, key, "expected low <= high, found [" + n[0].Scalar() + ", " + n[1].Scalar() + "]");
    return {a, b};
  }
  void only(const YAML::Node& map, const std::string& where,
            const std::vector<std::string>& keys) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.Scalar();
      if (std::find(keys.begin(), keys.end(), k) != keys.end()) continue;
      const std::string guess = detail::closest_match(k, keys);
      fail(kv.first, where.empty() ? k : where + "." + k,
           "unknown key" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
               "; expected one of: " + detail::join_names(keys));
    }
  }
};

using detail::flow_text;

json to_json(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence: {
      json a = json::array();
      for (const auto& v : n) a.push_back(to_json(v));
      return a;
    }
    case YAML::NodeType::Map: {
      json o = json::object();
      for (const auto& kv : n) o[kv.first.Scalar()] = to_json(kv.second);
      return o;
    }
    case YAML::NodeType::Scalar: {
      double v = 0.0;
      if (n.Tag() != "!" && YAML::convert<double>::decode(n, v) && std::isfinite(v)) return v;
      bool b = false;
      if (n.Tag() != "!" && YAML::convert<bool>::decode(n, b)) return b;
      return n.Scalar();
    }
    default:
      return nullptr;
  }
}

// A cell of cases.csv for a grid value: numbers in their shortest exact form, text as it
// is, anything else as flow text.
std::string label(const YAML::Node& n) {
  double v = 0.0;
  if (n.IsScalar() && n.Tag() != "!" && YAML::convert<double>::decode(n, v) && std::isfinite(v))
    return shortest(v);
  return n.IsScalar() ? n.Scalar() : flow_text(n);
}

std::vector<double> spaced(const Reader& r, const YAML::Node& spec, const std::string& key,
                           bool geometric) {
  if (!spec.IsSequence() || spec.size() != 3) r.fail(spec, key, "expected [first, last, count]");
  const double a = r.number(spec[0], key), b = r.number(spec[1], key);
  const std::size_t count = r.whole(spec[2], key, 1, 1e6);
  if (geometric && !(a > 0 && b > 0)) r.fail(spec, key, "geomspace needs first and last > 0");
  std::vector<double> v(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double s = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
    v[k] = geometric ? a * std::pow(b / a, s) : a + (b - a) * s;
  }
  if (count > 1) v.back() = b;  // exactly the end the file names
  return v;
}

void check_path(const Reader& r, const YAML::Node& key_node, const std::string& where,
                SweepAxis& axis) {
  const std::string& p = axis.path;
  axis.perturbation = perturbation_named(p);
  if (axis.perturbation != Perturbation::none) {
    axis.unit =
        axis.perturbation == Perturbation::attitude || axis.perturbation == Perturbation::link
            ? "deg"
        : axis.perturbation == Perturbation::load_offset ? "m"
                                                         : "m/s";
    return;
  }
  if (p.rfind("initial_", 0) == 0 && p.find('.') == std::string::npos) {
    const std::vector<std::string> names = {"initial_attitude_error", "initial_link_error",
                                            "initial_load_offset", "initial_load_velocity"};
    const std::string guess = detail::closest_match(p, names);
    r.fail(key_node, where + "." + p,
           "unknown perturbation" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
               "; the perturbations of the initial state are " + detail::join_names(names));
  }
  if (p.empty() || p.front() == '.' || p.back() == '.' || p.find("..") != std::string::npos)
    r.fail(key_node, where + "." + p, "not a key path (names separated by dots)");
  for (std::size_t at = p.find('*'); at != std::string::npos; at = p.find('*', at + 1)) {
    const bool component = at + 1 == p.size() || p[at + 1] == '.';
    const bool after_vehicles =
        at >= 9 && p.compare(at - 9, 9, "vehicles.") == 0 && (at == 9 || p[at - 10] == '.');
    if (!component || !after_vehicles)
      r.fail(key_node, where + "." + p, "'*' stands for every vehicle: write it as vehicles.*.KEY");
  }
}

// The probability that a draw of d lies within [d.min, d.max].
double mass_within(const Distribution& d) {
  using K = Distribution::Kind;
  if (d.kind == K::normal) {
    if (d.b == 0.0) return d.a >= d.min && d.a <= d.max ? 1.0 : 0.0;
    if (!std::isfinite(d.a + 40.0 * d.b)) return std::numeric_limits<double>::quiet_NaN();
    const auto Phi = [&](double x) { return 0.5 * std::erfc(-(x - d.a) / (d.b * std::sqrt(2.0))); };
    return Phi(d.max) - Phi(d.min);
  }
  if (!std::isfinite(d.b - d.a)) return std::numeric_limits<double>::quiet_NaN();
  if (d.b == d.a) return d.a >= d.min && d.a <= d.max ? 1.0 : 0.0;
  const double lo = std::max(d.a, d.min), hi = std::min(d.b, d.max);
  if (!(hi > lo)) return 0.0;
  return d.kind == K::loguniform ? std::log(hi / lo) / std::log(d.b / d.a)
                                 : (hi - lo) / (d.b - d.a);
}

Distribution distribution(const Reader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsMap())
    r.fail(n, key,
           "expected a distribution: {uniform: [a, b]}, {uniform_deg: [a, b]}, "
           "{normal: {mean: M, std: S}}, {loguniform: [a, b]} or {choice: [...]}, "
           "with optional min and max");
  r.only(n, key, {"uniform", "uniform_deg", "normal", "loguniform", "choice", "min", "max"});
  Distribution d;
  int kinds = 0;
  if (n["uniform"] || n["uniform_deg"]) {
    const char* name = n["uniform"] ? "uniform" : "uniform_deg";
    std::tie(d.a, d.b) = r.pair(n[name], key + "." + name);
    d.kind = Distribution::Kind::uniform;
    kinds += n["uniform"] && n["uniform_deg"] ? 2 : 1;
  }
  if (n["loguniform"]) {
    std::tie(d.a, d.b) = r.pair(n["loguniform"], key + ".loguniform");
    if (!(d.a > 0)) r.fail(n["loguniform"], key + ".loguniform", "needs a > 0");
    d.kind = Distribution::Kind::loguniform;
    ++kinds;
  }
  if (const YAML::Node m = n["normal"]) {
    if (!m.IsMap()) r.fail(m, key + ".normal", "expected {mean: M, std: S}");
    r.only(m, key + ".normal", {"mean", "std"});
    if (!m["mean"] || !m["std"]) r.fail(m, key + ".normal", "needs both mean and std");
    d.a = r.number(m["mean"], key + ".normal.mean");
    d.b = r.number(m["std"], key + ".normal.std");
    if (!(d.b >= 0)) r.fail(m["std"], key + ".normal.std", "must be >= 0");
    d.kind = Distribution::Kind::normal;
    ++kinds;
  }
  if (const YAML::Node c = n["choice"]) {
    if (!c.IsSequence() || c.size() == 0) r.fail(c, key + ".choice", "expected a list of values");
    for (const auto& v : c) d.choices.push_back(flow_text(v));
    d.kind = Distribution::Kind::choice;
    ++kinds;
  }
  if (kinds != 1)
    r.fail(n, key, "needs exactly one of uniform, uniform_deg, normal, loguniform, choice");
  if (n["min"]) d.min = r.number(n["min"], key + ".min");
  if (n["max"]) d.max = r.number(n["max"], key + ".max");
  if ((n["min"] || n["max"]) && d.kind == Distribution::Kind::choice)
    r.fail(n, key, "min and max do not apply to a choice");
  if (!(d.min < d.max)) r.fail(n, key, "needs min < max");
  const double lo = d.kind == Distribution::Kind::normal ? -INFINITY : d.a;
  const double hi = d.kind == Distribution::Kind::normal ? INFINITY : d.b;
  if (d.kind != Distribution::Kind::choice &&
      (hi < d.min || lo > d.max ||
       (d.kind == Distribution::Kind::normal && d.b == 0 && (d.a < d.min || d.a > d.max))))
    r.fail(n, key, "no value of the distribution lies within [min, max]");
  // A case draws until a value lies within [min, max], at most 10^5 times: below 10^-3
  // of the mass inside, a case could fail to be drawn (and the truncation would be all
  // there is of the distribution).
  if (d.kind != Distribution::Kind::choice) {
    const double inside = mass_within(d);
    if (!std::isfinite(inside))
      r.fail(n, key, "the distribution's range is too wide to draw from (not finite)");
    if (inside < 1e-3)
      r.fail(n, key,
             "only a fraction " + sci_text(inside) +
                 " of the draws would lie within [min, max]; at least 0.001 is needed");
  }
  d.json = to_json(n).dump();
  return d;
}

void read_grid(const Reader& r, const YAML::Node& grid, SweepSpec& s) {
  if (!grid.IsMap()) r.fail(grid, "grid", "expected a map from key paths to lists of values");
  for (const auto& kv : grid) {
    SweepAxis a;
    a.path = kv.first.Scalar();
    a.line = r.line(kv.first);
    check_path(r, kv.first, "grid", a);
    const std::string key = "grid." + a.path;
    const YAML::Node& v = kv.second;
    if (v.IsSequence()) {
      if (v.size() == 0) r.fail(v, key, "expected at least one value");
      for (const auto& e : v) {
        a.values.push_back(flow_text(e));
        a.labels.push_back(label(e));
      }
    } else if (v.IsMap() && v.size() == 1 && (v["linspace"] || v["geomspace"])) {
      const bool geometric = static_cast<bool>(v["geomspace"]);
      for (double x : spaced(r, v[geometric ? "geomspace" : "linspace"],
                             key + (geometric ? ".geomspace" : ".linspace"), geometric)) {
        a.values.push_back(shortest(x));
        a.labels.push_back(shortest(x));
      }
    } else {
      r.fail(v, key,
             "expected a list of values, {linspace: [first, last, count]} or "
             "{geomspace: [first, last, count]}");
    }
    if (a.perturbation != Perturbation::none)
      for (const std::string& text : a.values) {
        const YAML::Node e = YAML::Load(text);
        double size = 0.0;
        if (!e.IsScalar() || !YAML::convert<double>::decode(e, size) || !std::isfinite(size))
          r.fail(v, key, "a perturbation takes numbers (" + a.unit + ")");
        if (size < 0) r.fail(v, key, "a perturbation's size must be >= 0, found " + text);
        a.sizes.push_back(size);
      }
    s.grid.push_back(std::move(a));
  }
}

void read_random(const Reader& r, const YAML::Node& random, SweepSpec& s, bool& seed_given) {
  if (!random.IsMap()) r.fail(random, "random", "expected {samples: N, seed: S, axes: {...}}");
  r.only(random, "random", {"samples", "seed", "axes"});
  if (!random["samples"]) r.fail(random, "random.samples", "is required");
  s.samples = r.whole(random["samples"], "random.samples", 1, 1e9);
  if (random["seed"]) {
    s.seed = r.whole(random["seed"], "random.seed", 0, 9007199254740992.0);
    seed_given = true;
  }
  const YAML::Node axes = random["axes"];
  if (!axes) return;  // repeated draws of the noise, turbulence and perturbations only
  if (!axes.IsMap()) r.fail(axes, "random.axes", "expected a map from key paths to distributions");
  for (const auto& kv : axes) {
    SweepAxis a;
    a.path = kv.first.Scalar();
    a.line = r.line(kv.first);
    a.random = true;
    check_path(r, kv.first, "random.axes", a);
    a.distribution = distribution(r, kv.second, "random.axes." + a.path);
    if (a.perturbation != Perturbation::none &&
        (a.distribution.kind == Distribution::Kind::choice ||
         (a.distribution.kind == Distribution::Kind::normal
              ? a.distribution.min < 0
              : a.distribution.a < 0 && a.distribution.min < 0)))
      r.fail(kv.second, "random.axes." + a.path,
             "a perturbation's size is a number >= 0 (" + a.unit +
                 "): give a distribution on values >= 0 (with min: 0 for a normal)");
    s.random.push_back(std::move(a));
  }
}

std::uint64_t fnv1a(const std::string& a, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char c : a) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

}  // namespace

Perturbation perturbation_named(const std::string& name) {
  if (name == "initial_attitude_error") return Perturbation::attitude;
  if (name == "initial_link_error") return Perturbation::link;
  if (name == "initial_load_offset") return Perturbation::load_offset;
  if (name == "initial_load_velocity") return Perturbation::load_velocity;
  return Perturbation::none;
}

SweepSpec parse_sweep(const std::string& text, const std::string& source,
                      const std::string* base_text) {
  const Reader r{source};
  const YAML::Node root = detail::parse_yaml(text, source);
  if (!root.IsMap())
    throw ScenarioError(source, 1, "", "a sweep file is a map of keys (docs/sweeps.md)");
  r.only(root, "",
         {"name", "base", "set", "grid", "random", "seed", "seeds", "metrics", "save", "settling",
          "timeout"});
  SweepSpec s;
  s.file = source;
  s.text = text;
  s.name =
      root["name"] ? r.text(root["name"], "name") : std::filesystem::path(source).stem().string();
  if (s.name.empty() || s.name.find('/') != std::string::npos || s.name == "." || s.name == "..")
    r.fail(root["name"], "name", "must be a non-empty name without '/'");

  if (!root["base"])
    throw ScenarioError(source, 0, "base", "is required: the scenario file to vary");
  const std::string base = r.text(root["base"], "base");
  const std::filesystem::path bp(base);
  s.base = bp.is_absolute()
               ? base
               : (std::filesystem::path(source).parent_path() / bp).lexically_normal().string();
  if (base_text) {
    s.base_text = *base_text;
  } else {
    try {
      s.base_text = detail::read_file(s.base);
    } catch (const ScenarioError& e) {
      r.fail(root["base"], "base", "cannot read the base scenario " + s.base + ": " + e.message());
    }
  }

  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) r.fail(set, "set", "expected a map from key paths to values");
    for (const auto& kv : set) {
      const std::string p = kv.first.Scalar();
      if (p.find('*') != std::string::npos || perturbation_named(p) != Perturbation::none)
        r.fail(kv.first, "set." + p,
               "set takes scenario keys (without '*'); vary it in grid or random");
      s.set.emplace_back(p, flow_text(kv.second));
      s.set_lines.push_back(r.line(kv.first));
    }
  }
  if (const YAML::Node g = root["grid"]) read_grid(r, g, s);
  bool seed_given = false;
  if (const YAML::Node rnd = root["random"]) read_random(r, rnd, s, seed_given);
  if (const YAML::Node seed = root["seed"]) {
    if (seed_given) r.fail(seed, "seed", "the seed is given twice (here and as random.seed)");
    s.seed = r.whole(seed, "seed", 0, 9007199254740992.0);
  }
  if (const YAML::Node seeds = root["seeds"]) {
    const std::string v = r.text(seeds, "seeds");
    if (v != "per_case" && v != "fixed")
      r.fail(seeds, "seeds", "expected per_case or fixed, found " + v);
    s.per_case_seeds = v == "per_case";
  }
  // One axis per key: a key varied twice, or also fixed by set, has no single value.
  std::vector<std::pair<std::string, const SweepAxis*>> seen;
  for (const auto* list : {&s.grid, &s.random})
    for (const SweepAxis& a : *list) {
      for (const auto& [p, other] : seen)
        if (p == a.path)
          throw ScenarioError(
              source, a.line, (a.random ? "random.axes." : "grid.") + a.path,
              "this key is varied twice (also at line " + std::to_string(other->line) + ")");
      for (std::size_t k = 0; k < s.set.size(); ++k)
        if (s.set[k].first == a.path)
          throw ScenarioError(
              source, a.line, (a.random ? "random.axes." : "grid.") + a.path,
              "this key is also fixed by set (line " + std::to_string(s.set_lines[k]) + ")");
      seen.emplace_back(a.path, &a);
    }

  if (const YAML::Node m = root["metrics"]) {
    if (!m.IsSequence() || m.size() == 0) r.fail(m, "metrics", "expected a list of metric names");
    for (const auto& e : m) {
      const std::string name = r.text(e, "metrics");
      if (!sweep::is_builtin_metric(name) && !sweep::is_channel_metric(name)) {
        const std::string guess = detail::closest_match(name, sweep::builtin_metric_names(true));
        r.fail(e, "metrics",
               "unknown metric '" + name + "'" +
                   (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                   "; expected a built-in metric (" +
                   detail::join_names(sweep::builtin_metric_names(true)) +
                   ") or final_/peak_/rms_ of a log channel");
      }
      if (std::find(s.metrics.begin(), s.metrics.end(), name) != s.metrics.end())
        r.fail(e, "metrics", "'" + name + "' is listed twice");
      s.metrics.push_back(name);
      s.metric_lines.push_back(r.line(e));
    }
  } else {
    s.metrics = sweep::builtin_metric_names(false);
  }
  if (const YAML::Node save = root["save"]) {
    const std::string v = r.text(save, "save");
    if (v == "none")
      s.save = SweepSpec::Save::none;
    else if (v == "summary")
      s.save = SweepSpec::Save::summary;
    else if (v == "full")
      s.save = SweepSpec::Save::full;
    else
      r.fail(save, "save", "expected none, summary or full, found " + v);
  }
  if (const YAML::Node st = root["settling"]) {
    if (!st.IsMap() || st.size() != 1 || !(st["fraction"] || st["threshold"]))
      r.fail(st, "settling", "expected {fraction: F} (of |e_y(0)|) or {threshold: D} (m)");
    if (st["fraction"]) {
      s.settling_fraction = r.number(st["fraction"], "settling.fraction");
      if (!(s.settling_fraction > 0 && s.settling_fraction < 1))
        r.fail(st["fraction"], "settling.fraction", "must be in (0, 1)");
    } else {
      s.settling_threshold = r.number(st["threshold"], "settling.threshold");
      if (!(s.settling_threshold > 0))
        r.fail(st["threshold"], "settling.threshold", "must be > 0 m");
    }
  }
  if (const YAML::Node t = root["timeout"]) {
    s.timeout = r.number(t, "timeout");
    if (!(s.timeout > 0)) r.fail(t, "timeout", "must be > 0 s of wall time per case");
  }

  // The resolved sweep, for sweep.json.
  json j;
  j["name"] = s.name;
  j["base"] = s.base;
  j["set"] = json::object();
  for (const auto& [p, v] : s.set) j["set"][p] = to_json(YAML::Load(v));
  j["grid"] = json::object();
  for (const SweepAxis& a : s.grid) {
    json values = json::array();
    for (const std::string& v : a.values) values.push_back(to_json(YAML::Load(v)));
    j["grid"][a.path] = values;
  }
  j["random"] = {{"samples", s.samples}, {"axes", json::object()}};
  for (const SweepAxis& a : s.random)
    j["random"]["axes"][a.path] = json::parse(a.distribution.json);
  j["seed"] = s.seed;
  j["seeds"] = s.per_case_seeds ? "per_case" : "fixed";
  j["metrics"] = s.metrics;
  j["save"] = s.save == SweepSpec::Save::none   ? "none"
              : s.save == SweepSpec::Save::full ? "full"
                                                : "summary";
  j["settling"] = s.settling_threshold >= 0 ? json{{"threshold", s.settling_threshold}}
                                            : json{{"fraction", s.settling_fraction}};
  j["timeout"] = s.timeout;
  s.json = j.dump();
  return s;
}

SweepSpec load_sweep_file(const std::string& path) {
  return parse_sweep(detail::read_file(path), path);
}

std::string sweep_hash(const SweepSpec& s) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(
                    fnv1a(s.base_text, fnv1a(std::string(1, '\0'), fnv1a(s.text)))));
  return buf;
}

}  // namespace multilift

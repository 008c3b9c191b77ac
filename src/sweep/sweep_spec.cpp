// Reading sweep files (docs/sweeps.md): every key is checked where it is read, and a
// rejection names the file, the line and the key.
#include "multilift/sweep/sweep_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>

#include "../io/did_you_mean.hpp"
#include "../io/key_collector.hpp"
#include "../io/scenario_tree.hpp"
#include "../io/yaml_archive.hpp"
#include "metric_names.hpp"
#include "multilift/io/scenario_schema.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/spec/format.hpp"
#include "multilift/version.hpp"

namespace multilift {

namespace {

using nlohmann::json;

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

// `count` values from `a` to `b`, evenly or geometrically spaced.
std::vector<double> spaced(double a, double b, std::size_t count, bool geometric) {
  std::vector<double> v(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double s = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
    v[k] = geometric ? a * std::pow(b / a, s) : a + (b - a) * s;
  }
  if (count > 1) v.back() = b;  // exactly the end the file names
  return v;
}

// A whole number from lo to hi, as written.
std::function<void(double&)> whole(double lo, double hi) {
  return [lo, hi](double& v) {
    if (v != std::floor(v) || v < lo || v > hi)
      throw SpecError::found(
          "", "expected a whole number from " + number_text(lo) + " to " + number_text(hi));
  };
}

// The key of a grid or random axis: a perturbation, or a scenario key path whose '*'
// stands for every vehicle.
void check_axis_key(const std::string& p) {
  if (perturbation_named(p) != Perturbation::none) return;
  if (p.rfind("initial_", 0) == 0 && p.find('.') == std::string::npos) {
    const std::vector<std::string> names = {"initial_attitude_error", "initial_link_error",
                                            "initial_load_offset", "initial_load_velocity"};
    const std::string guess = detail::closest_match(p, names);
    throw SpecError(
        "", "unknown perturbation" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                "; the perturbations of the initial state are " + detail::join_names(names));
  }
  if (p.empty() || p.front() == '.' || p.back() == '.' || p.find("..") != std::string::npos)
    throw SpecError("", "not a key path (names separated by dots)");
  for (std::size_t at = p.find('*'); at != std::string::npos; at = p.find('*', at + 1)) {
    const bool component = at + 1 == p.size() || p[at + 1] == '.';
    const bool after_vehicles =
        at >= 9 && p.compare(at - 9, 9, "vehicles.") == 0 && (at == 9 || p[at - 10] == '.');
    if (!component || !after_vehicles)
      throw SpecError("", "'*' stands for every vehicle: write it as vehicles.*.KEY");
  }
}

// An axis of `path` at `line`, its perturbation and unit named.
SweepAxis axis_of(const std::string& path, int line, bool random) {
  SweepAxis axis;
  axis.path = path;
  axis.line = line;
  axis.random = random;
  axis.perturbation = perturbation_named(path);
  if (axis.perturbation != Perturbation::none)
    axis.unit =
        axis.perturbation == Perturbation::attitude || axis.perturbation == Perturbation::link
            ? "deg"
        : axis.perturbation == Perturbation::load_offset ? "m"
                                                         : "m/s";
  else
    axis.unit = scenario_key_unit(path);  // the key's, as docs/scenarios.md gives it
  return axis;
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

// A distribution as the file gives it: the lists and the normal's parameters it names,
// empty (NaN) for those it does not.
struct DistributionFields {
  std::vector<double> uniform, uniform_deg, loguniform;
  bool normal = false;
  double mean = std::numeric_limits<double>::quiet_NaN(), std = mean;
  Distribution d;

  void describe(Archive& a) {
    auto pair = [&a](const char* key, const char* doc, std::vector<double>& v) {
      a.numbers({.key = key, .doc = doc, .expected = "[low, high]"}, v, {.exactly = 2});
      a.check([&v, key] {
        if (!v.empty() && !(v[0] <= v[1])) throw SpecError::found(key, "expected low <= high");
      });
    };
    pair("uniform", "uniform on [a, b]", uniform);
    pair("uniform_deg", "uniform on [a, b], for an angle in degrees", uniform_deg);
    a.optional_section(
        {.key = "normal", .doc = "normal {mean: M, std: S}", .expected = "{mean: M, std: S}"},
        normal, [&](Archive& n) {
          n.number({.key = "mean", .doc = "the mean M", .default_doc = "none"}, mean);
          n.number({.key = "std", .doc = "the standard deviation S", .default_doc = "none"}, std,
                   {Bound::any, [](double& v) {
                      if (!(v >= 0)) throw SpecError("", "must be >= 0");
                    }});
          n.check([&] {
            if (std::isnan(mean) || std::isnan(std)) throw SpecError("", "needs both mean and std");
          });
        });
    pair("loguniform", "log-uniform on [a, b], a > 0", loguniform);
    a.check([&] {
      if (!loguniform.empty() && !(loguniform[0] > 0)) throw SpecError("loguniform", "needs a > 0");
    });
    a.texts({.key = "choice",
             .doc = "one of the values, each equally likely",
             .expected = "a list of values"},
            d.choices, {.at_least = 1}, {.any = true});
    a.number({.key = "min", .doc = "a draw below is drawn again", .default_doc = "none"}, d.min);
    a.number({.key = "max", .doc = "a draw above is drawn again", .default_doc = "none"}, d.max);
    a.check([&] { resolve(); });
  }

  // The distribution the fields name, checked as a whole (throws SpecError at the
  // distribution).
  void resolve() {
    using K = Distribution::Kind;
    int kinds = 0;
    if (!uniform.empty() || !uniform_deg.empty()) {
      const std::vector<double>& ab = uniform.empty() ? uniform_deg : uniform;
      d.a = ab[0];
      d.b = ab[1];
      d.kind = K::uniform;
      kinds += !uniform.empty() && !uniform_deg.empty() ? 2 : 1;
    }
    if (!loguniform.empty()) {
      d.a = loguniform[0];
      d.b = loguniform[1];
      d.kind = K::loguniform;
      ++kinds;
    }
    if (normal) {
      d.a = mean;
      d.b = std;
      d.kind = K::normal;
      ++kinds;
    }
    if (!d.choices.empty()) {
      d.kind = K::choice;
      ++kinds;
    }
    if (kinds != 1)
      throw SpecError("", "needs exactly one of uniform, uniform_deg, normal, loguniform, choice");
    const bool bounded = std::isfinite(d.min) || std::isfinite(d.max);
    if (bounded && d.kind == K::choice) throw SpecError("", "min and max do not apply to a choice");
    if (!(d.min < d.max)) throw SpecError("", "needs min < max");
    const double lo = d.kind == K::normal ? -INFINITY : d.a;
    const double hi = d.kind == K::normal ? INFINITY : d.b;
    if (d.kind != K::choice && (hi < d.min || lo > d.max ||
                                (d.kind == K::normal && d.b == 0 && (d.a < d.min || d.a > d.max))))
      throw SpecError("", "no value of the distribution lies within [min, max]");
    // A case draws until a value lies within [min, max], at most 10^5 times: below 10^-3
    // of the mass inside, a case could fail to be drawn (and the truncation would be all
    // there is of the distribution).
    if (d.kind != K::choice) {
      const double inside = mass_within(d);
      if (!std::isfinite(inside))
        throw SpecError("", "the distribution's range is too wide to draw from (not finite)");
      if (inside < 1e-3)
        throw SpecError("", "only a fraction " + sci_text(inside) +
                                " of the draws would lie within [min, max]; at least 0.001 is "
                                "needed");
    }
  }
};

// What a sweep file's fields read into, beyond the SweepSpec: what locates the base and
// what tells a key given from one left out.
struct SweepReading {
  std::string source;
  const std::string* base_text = nullptr;
  bool base_given = false, seed_given = false, random_seed_given = false, has_random = false;
  std::string seeds = "per_case", save = "summary";
  double samples = 1, seed = 0, random_seed = 0;
};

// The fields of a sweep file, read into `s` (docs/sweeps.md; its key table is made from
// this list).
void describe_sweep(Archive& a, SweepSpec& s, SweepReading& c) {
  a.defaults([&] { s.name = std::filesystem::path(c.source).stem().string(); });
  // It names a folder: NAME_MAX of Linux file systems (a longer name was accepted, then
  // the folder could not be made, exit 3), and no control character, as a scenario's.
  const auto valid_name = [](const std::string& n) {
    return !n.empty() && n.size() <= 255 && n.find('/') == std::string::npos && n != "." &&
           n != ".." && !hidden_character(n);
  };
  const auto name_problem = [](const std::string& n) {
    // C0 and DEL fall to the last message: a name without control characters.
    const auto hidden = hidden_character(n);
    return n.size() > 255 ? "names the output folder results/sweeps/<name>/, so it must be at "
                            "most 255 bytes long (a file name's limit), found " +
                                std::to_string(n.size())
           : hidden && *hidden > 0x7f
               ? "must not hold " + code_point_text(*hidden) +
                     ", a control character or one that turns the direction of text (the "
                     "output folder's name would read otherwise than it is)"
               : std::string(
                     "must be a non-empty name without '/' or control "
                     "characters (it names the output folder)");
  };
  a.text({.key = "name",
          .doc = "names the output folder results/sweeps/<name>/",
          .default_doc = "the file name without its extension"},
         s.name, {.check = [&](std::string& n) {
           if (!valid_name(n)) throw SpecError("", name_problem(n));
         }});
  a.check([&] {
    if (!valid_name(s.name))
      throw ScenarioError(c.source, 0, "name", name_problem(s.name));
  });
  std::string base;
  a.text({.key = "base",
          .doc = "the scenario file every case starts from, relative to the sweep file",
          .default_doc = "required"},
         base, {.check = [&](std::string&) { c.base_given = true; }});
  a.check([&] {
    if (!c.base_given)
      throw ScenarioError(c.source, 0, "base", "is required: the scenario file to vary");
    const std::filesystem::path bp(base);
    s.base = bp.is_absolute()
                 ? base
                 : (std::filesystem::path(c.source).parent_path() / bp).lexically_normal().string();
    if (c.base_text) {
      s.base_text = *c.base_text;
      return;
    }
    try {
      s.base_text = detail::read_file(s.base);
    } catch (const ScenarioError& e) {
      throw SpecError("base", "cannot read the base scenario " + s.base + ": " + e.message());
    }
  });

  a.entries(
      {.key = "set",
       .doc = "key paths (as --set: vehicles.2.mass, environment.wind.mean.1) and the value "
              "each case gets; null switches a section off (`sensing: null`, docs/scenarios.md)",
       .default_doc = "none",
       .expected = "a map from key paths to values"},
      {.keys =
           [&] {
             std::vector<std::string> k;
             for (const auto& [p, v] : s.set) k.push_back(p);
             return k;
           },
       .entry =
           [&](const std::string& path, int line, Archive& e) {
             std::string value;
             e.text({.key = path.c_str(), .doc = "the value of the key in every case"}, value,
                    {.any = true});
             s.set.emplace_back(path, value);
             s.set_lines.push_back(line);
           },
       .check_key =
           [](const std::string& p) {
             if (p.find('*') != std::string::npos || perturbation_named(p) != Perturbation::none)
               throw SpecError("",
                               "set takes scenario keys (without '*'); vary it in grid or random");
           },
       .key_name = "<key path>"});

  a.entries(
      {.key = "grid",
       .doc = "the axes of the full factorial: a scenario key path (* for every vehicle) or a "
              "perturbation of the initial state, and its values",
       .default_doc = "none: one grid point",
       .expected = "a map from key paths to lists of values"},
      {.keys =
           [&] {
             std::vector<std::string> k;
             for (const SweepAxis& x : s.grid) k.push_back(x.path);
             return k;
           },
       .entry =
           [&](const std::string& path, int line, Archive& e) {
             SweepAxis axis = axis_of(path, line, false);
             std::vector<std::string> listed_values;
             std::vector<double> linspace, geomspace;
             bool listed = true;
             const char* expected =
                 "a list of values, {linspace: [first, last, count]} or {geomspace: [first, "
                 "last, count]}";
             // The third number of a range is its count; a check of each entry counts them.
             const auto range = [](Archive& m, const char* key, const char* doc,
                                   std::vector<double>& v) {
               m.numbers({.key = key, .doc = doc, .expected = "[first, last, count]"}, v,
                         {.exactly = 3}, {Bound::any, [k = 0](double& x) mutable {
                                            if (++k == 3) whole(1, 1e6)(x);
                                          }});
             };
             e.list_or_one_of(
                 {.key = path.c_str(), .doc = "the values of the axis", .expected = expected},
                 [&](Archive& l) {
                   l.texts({.key = path.c_str(), .doc = "the values", .expected = expected},
                           listed_values, {}, {.any = true});
                 },
                 [&](Archive& m) {
                   range(m, "linspace", "count values evenly spaced from first to last", linspace);
                   range(m, "geomspace", "count values geometrically spaced from first to last",
                         geomspace);
                   m.check([&] {
                     if (!geomspace.empty() && !(geomspace[0] > 0 && geomspace[1] > 0))
                       throw SpecError("geomspace", "geomspace needs first and last > 0");
                   });
                 },
                 listed);
             e.check([&] {
               // The cases a sweep may have, counted before the values are made: a grid of
               // 10^24 points took 36 s and 730 MB to be refused, and its count wrapped.
               const double count = listed ? double(listed_values.size())
                                           : (linspace.empty() ? geomspace : linspace)[2];
               const double points = count * grid_point_count(s.grid);
               if (points > max_sweep_cases)
                 throw SpecError(path, "the grid has " + number_text(points) +
                                           " points with this axis's " + number_text(count) +
                                           " values; a sweep has at most 10^8 cases");
               if (listed) {
                 if (listed_values.empty()) throw SpecError(path, "expected at least one value");
                 for (const std::string& v : listed_values) {
                   axis.values.push_back(v);
                   axis.labels.push_back(label(YAML::Load(v)));
                 }
               } else {
                 const bool geometric = !geomspace.empty();
                 const std::vector<double>& r = geometric ? geomspace : linspace;
                 for (double x : spaced(r[0], r[1], static_cast<std::size_t>(r[2]), geometric)) {
                   axis.values.push_back(shortest(x));
                   axis.labels.push_back(shortest(x));
                 }
               }
               if (axis.perturbation != Perturbation::none)
                 for (const std::string& text : axis.values) {
                   const YAML::Node v = YAML::Load(text);
                   double size = 0.0;
                   if (!v.IsScalar() || !YAML::convert<double>::decode(v, size) ||
                       !std::isfinite(size))
                     throw SpecError(path, "a perturbation takes numbers (" + axis.unit + ")");
                   if (size < 0)
                     throw SpecError(path, "a perturbation's size must be >= 0, found " + text);
                   axis.sizes.push_back(size);
                 }
             });
             s.grid.push_back(std::move(axis));
           },
       .check_key = check_axis_key,
       .key_name = "<key path>"});

  a.optional_section(
      {.key = "random",
       .doc = "independent draws per case",
       .default_doc = "none: one case per grid point",
       .expected = "{samples: N, seed: S, axes: {...}}"},
      c.has_random, [&](Archive& r) {
        r.number({.key = "samples", .doc = "the number of cases per grid point", .required = true},
                 c.samples, {Bound::any, [&](double& v) {
                               whole(1, 1e9)(v);
                               const double points = grid_point_count(s.grid);
                               if (points * v > max_sweep_cases)
                                 throw SpecError("", "the sweep has " + number_text(points * v) +
                                                         " cases (" + number_text(points) +
                                                         " grid points, " + number_text(v) +
                                                         " samples each); at most 10^8 are "
                                                         "supported");
                             }});
        r.number({.key = "seed", .doc = "the sweep seed (or seed)", .default_doc = "0"},
                 c.random_seed, {Bound::any, [&](double& v) {
                                   whole(0, 9007199254740992.0)(v);
                                   c.random_seed_given = true;
                                 }});
        r.entries(
            {.key = "axes",
             .doc = "scenario key paths (* for every vehicle, drawn apart) or perturbations, and "
                    "the distribution each is drawn from",
             .default_doc = "none",
             .expected = "a map from key paths to distributions"},
            {.keys =
                 [&] {
                   std::vector<std::string> k;
                   for (const SweepAxis& x : s.random) k.push_back(x.path);
                   return k;
                 },
             .entry =
                 [&](const std::string& path, int line, Archive& e) {
                   SweepAxis axis = axis_of(path, line, true);
                   DistributionFields d;
                   e.section({.key = path.c_str(),
                              .doc = "a distribution",
                              .expected = "a distribution: {uniform: [a, b]}, {uniform_deg: [a, "
                                          "b]}, {normal: {mean: M, std: S}}, {loguniform: [a, "
                                          "b]} or {choice: [...]}, with optional min and max"},
                             [&](Archive& da) { d.describe(da); });
                   axis.distribution = d.d;
                   e.check([&] {
                     const Distribution& x = axis.distribution;
                     if (axis.perturbation != Perturbation::none &&
                         (x.kind == Distribution::Kind::choice ||
                          (x.kind == Distribution::Kind::normal ? x.min < 0
                                                                : x.a < 0 && x.min < 0)))
                       throw SpecError(path, "a perturbation's size is a number >= 0 (" +
                                                 axis.unit +
                                                 "): give a distribution on values >= 0 (with "
                                                 "min: 0 for a normal)");
                   });
                   s.random.push_back(std::move(axis));
                 },
             .check_key = check_axis_key,
             .key_name = "<key path>"});
      });

  a.number({.key = "seed", .doc = "the sweep seed, as random.seed", .default_doc = "0"}, c.seed,
           {Bound::any, [&](double& v) {
              whole(0, 9007199254740992.0)(v);
              c.seed_given = true;
            }});
  a.check([&] {
    if (c.seed_given && c.random_seed_given)
      throw SpecError("seed", "the seed is given twice (here and as random.seed)");
    s.samples = static_cast<std::size_t>(c.samples);
    s.seed = static_cast<std::uint64_t>(c.seed_given ? c.seed : c.random_seed);
  });
  a.choice({.key = "seeds",
            .doc = "per_case: every case gets its own sensing.seed and environment.seed (from "
                   "the case seed) when the base has those sections and the sweep does not vary "
                   "them; fixed: the base's seeds"},
           c.seeds, {"per_case", "fixed"}, "seeds");
  a.check([&] {
    s.per_case_seeds = c.seeds == "per_case";
    // One axis per key: a key varied twice, or also fixed by set, has no single value.
    // Two paths name the same key when they agree segment by segment, * matching any
    // vehicle (vehicles.*.mass and vehicles.2.mass), or when one is a section holding
    // the other: `set: {payload: {mass: 0.5}}` fixes payload.mass, which a grid over it
    // then silently replaced, and a grid over controller.integral replaced a set h_y.
    enum class Overlap { none, same, section };  // section: one holds the other
    const auto overlap = [](const std::string& a, const std::string& b) {
      std::size_t i = 0, j = 0;
      while (i <= a.size() && j <= b.size()) {
        const std::size_t ei = std::min(a.find('.', i), a.size());
        const std::size_t ej = std::min(b.find('.', j), b.size());
        const std::string_view x(a.data() + i, ei - i), y(b.data() + j, ej - j);
        if (x != y && x != "*" && y != "*") return Overlap::none;
        if (ei == a.size() && ej == b.size()) return Overlap::same;
        if (ei == a.size() || ej == b.size()) return Overlap::section;
        i = ei + 1, j = ej + 1;
      }
      return Overlap::none;
    };
    const auto also = [](Overlap o, const std::string& as) {
      return " as " + as +
             (o == Overlap::section ? ", a section that holds it or a key in it" : "");
    };
    std::vector<const SweepAxis*> seen;
    for (const auto* list : {&s.grid, &s.random})
      for (const SweepAxis& x : *list) {
        const std::string key = (x.random ? "random.axes." : "grid.") + x.path;
        for (const SweepAxis* other : seen)
          if (const Overlap o = overlap(other->path, x.path); o != Overlap::none)
            throw ScenarioError(
                c.source, x.line, key,
                other->path == x.path
                    ? "this key is varied twice (also at line " + std::to_string(other->line) + ")"
                    : "this key is also varied" + also(o, other->path) + " (line " +
                          std::to_string(other->line) + ")");
        for (std::size_t k = 0; k < s.set.size(); ++k)
          if (const Overlap o = overlap(s.set[k].first, x.path); o != Overlap::none)
            throw ScenarioError(c.source, x.line, key,
                                "this key is also fixed by set" +
                                    (s.set[k].first == x.path ? "" : also(o, s.set[k].first)) +
                                    " (line " + std::to_string(s.set_lines[k]) + ")");
        seen.push_back(&x);
      }
  });

  a.texts({.key = "metrics",
           .doc = "the metrics to record, in this order",
           .default_doc = "every built-in one except wall_time",
           .expected = "a list of metric names"},
          s.metrics, {.at_least = 1}, {.check = [&s](std::string& name) {
            if (!sweep::is_builtin_metric(name) && !sweep::is_channel_metric(name)) {
              const std::string guess =
                  detail::closest_match(name, sweep::builtin_metric_names(true));
              throw SpecError("", "unknown metric '" + name + "'" +
                                      (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                                      "; expected a built-in metric (" +
                                      detail::join_names(sweep::builtin_metric_names(true)) +
                                      ") or final_/peak_/rms_ of a log channel");
            }
            if (std::find(s.metrics.begin(), s.metrics.end(), name) != s.metrics.end())
              throw SpecError("", "'" + name + "' is listed twice");
          }});
  a.defaults([&] {
    if (s.metrics.empty()) s.metrics = sweep::builtin_metric_names(false);
  });
  a.choice({.key = "save",
            .doc = "none: the table only; summary: also report.html and figures/; full: also "
                   "each case's trajectory.csv, summary.json and figures in cases/<case>/"},
           c.save, {"none", "summary", "full"}, "save");
  a.one_of({.key = "settling",
            .doc = "the settling threshold: a fraction F of |e_y(0)|, or D metres",
            .default_doc = "{fraction: 0.01}",
            .expected = "{fraction: F} (of |e_y(0)|) or {threshold: D} (m)"},
           [&](Archive& st) {
             st.number({.key = "fraction", .doc = "F, of |e_y(0)|", .default_doc = "0.01"},
                       s.settling_fraction, {Bound::any, [](double& v) {
                                               if (!(v > 0 && v < 1))
                                                 throw SpecError("", "must be in (0, 1)");
                                             }});
             st.number({.key = "threshold", .doc = "D", .unit = "m", .default_doc = "none"},
                       s.settling_threshold, {Bound::any, [](double& v) {
                                                if (!(v > 0)) throw SpecError("", "must be > 0 m");
                                              }});
           });
  a.number({.key = "timeout",
            .doc = "the wall time a case may take before it ends as timeout",
            .unit = "s",
            .default_doc = "none"},
           s.timeout, {Bound::any, [](double& v) {
                         if (!(v > 0)) throw SpecError("", "must be > 0 s of wall time per case");
                       }});
  a.check([&] {
    s.save = c.save == "none"   ? SweepSpec::Save::none
             : c.save == "full" ? SweepSpec::Save::full
                                : SweepSpec::Save::summary;
  });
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

namespace {
void describe_default_sweep(Archive& a);
}  // namespace

SweepSpec parse_sweep(const std::string& text, const std::string& source,
                      const std::string* base_text) {
  const YAML::Node root = detail::parse_yaml(text, source);
  if (!root.IsMap())
    throw ScenarioError(source, 1, "", "a sweep file is a map of keys (docs/sweeps.md)");
  SweepSpec s;
  s.file = source;
  s.text = text;
  SweepReading c{.source = source, .base_text = base_text};
  const detail::SetPaths none;
  const detail::Reader reader(source, none, detail::Dialect::sweep);
  reader.check_map(root, "", detail::keys_of([](Archive& a) {
                     SweepSpec spec;
                     SweepReading unknown;
                     describe_sweep(a, spec, unknown);
                   }),
                   "a sweep file");
  detail::YamlArchive archive(reader, root, "");
  describe_sweep(archive, s, c);
  reader.throw_errors();
  // Each distribution as the file gave it (a quoted "0.01" stays text), for sweep.json.
  if (!s.random.empty()) {
    const YAML::Node axes = root["random"]["axes"];
    for (SweepAxis& x : s.random) x.distribution.json = to_json(axes[x.path]).dump();
  }
  // Where each metric was named, for the messages of the plan.
  if (const YAML::Node m = root["metrics"]; m.IsDefined() && m.IsSequence())
    for (const auto& e : m) s.metric_lines.push_back(e.Mark().line + 1);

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

double grid_point_count(const std::vector<SweepAxis>& grid) {
  double points = 1.0;
  for (const SweepAxis& a : grid) points *= double(a.values.size());
  return points;
}

SweepSpec load_sweep_file(const std::string& path) {
  return parse_sweep(detail::read_file(path), path);
}

namespace {

void describe_default_sweep(Archive& a) {
  SweepSpec s;
  SweepReading unknown;
  describe_sweep(a, s, unknown);
}

}  // namespace

std::string sweep_schema() {
  return file_schema(describe_default_sweep,
                     std::string("https://multilift.invalid/schema/sweep-") + version + ".json",
                     "multilift sweep",
                     "A multilift sweep file (YAML): a base scenario, fixed overrides, a grid "
                     "and random axes (docs/sweeps.md). Generated by `multilift schema --sweep` "
                     "from the sweep's field list.",
                     {"base"});
}

std::string sweep_keys_markdown() {
  return keys_markdown(describe_default_sweep);
}

std::string sweep_hash(const SweepSpec& s) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(
                    fnv1a(s.base_text, fnv1a(std::string(1, '\0'), fnv1a(s.text)))));
  return buf;
}

}  // namespace multilift

// The cases of a sweep: their scenarios, draws and perturbations, and how one is run
// (docs/sweeps.md).
#include "multilift/sweep/sweep_plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "../io/did_you_mean.hpp"
#include "../io/sha256.hpp"
#include "multilift/sim/disturbance.hpp"
#include "case_metrics.hpp"
#include "metric_names.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/sim/random.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

namespace {

// The unit of a channel (by its name) or of one of its columns (tension2) in `schema`;
// "" for none.
std::string channel_unit(const LogSchema& schema, const std::string& name) {
  if (const LogSchema::Entry* e = schema.find(name)) return e->channel.unit;
  const std::size_t c = schema.column(name);
  for (const LogSchema::Entry& e : schema.channels())
    for (std::size_t j = 0; j < e.copies(); ++j)
      if (c >= e.first + j * e.stride && c < e.first + j * e.stride + e.size())
        return e.channel.unit;
  return "";
}

using nlohmann::json;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double deg = 3.14159265358979323846 / 180.0;

// Streams of the case generator: random axis a, vehicle j (0 for a key of its own) is
// stream (a + 1) << 16 | j; perturbation p of vehicle j is perturbation_stream + p << 16 | j;
// the seeds of the scenario's noise and turbulence are streams of their own.
constexpr std::uint64_t perturbation_stream = 1ULL << 40;
constexpr std::uint64_t sensing_seed_stream = 1ULL << 48, environment_seed_stream = 2ULL << 48;

std::uint64_t word(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  return mix64(mix64(seed ^ mix64(stream ^ 0x3c6ef372fe94f82bULL)) ^ k);
}
double uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  return uniform_open(word(seed, stream, k));
}

std::string vec_json(const Vec3& v) {
  return "[" + shortest(v.x()) + ", " + shortest(v.y()) + ", " + shortest(v.z()) + "]";
}
std::string mat_json(const Mat3& R) {
  std::string s = "[";
  for (int r = 0; r < 3; ++r) s += (r ? ", " : "") + vec_json(R.row(r).transpose());
  return s + "]";
}

// A direction uniform on S², from three normal draws.
Vec3 direction(std::uint64_t seed, std::uint64_t stream) {
  Vec3 g(normal_draw(seed, stream, 0), normal_draw(seed, stream, 1), normal_draw(seed, stream, 2));
  const double norm = g.norm();
  return norm > 0 ? Vec3(g / norm) : Vec3(1, 0, 0);
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string expand(const std::string& path, std::size_t vehicle) {
  std::string p = path;
  for (std::size_t at = p.find('*'); at != std::string::npos; at = p.find('*'))
    p.replace(at, 1, std::to_string(vehicle));
  return p;
}

bool varies(const SweepSpec& s, const std::string& path) {
  for (const auto& [p, v] : s.set)
    if (p == path) return true;
  for (const auto* list : {&s.grid, &s.random})
    for (const SweepAxis& a : *list)
      if (a.path == path) return true;
  return false;
}

}  // namespace

std::string CaseResult::row() const {
  std::string r = std::to_string(index);
  r += ',';
  r += std::to_string(seed);
  for (const std::string& c : cells) {
    r += ',';
    r += csv_cell(c);
  }
  r += ',';
  r += status;
  r += ',';
  r += outcome;
  r += ',';
  if (std::isfinite(outcome_t)) r += shortest(outcome_t);
  for (double m : metrics) {
    r += ',';
    if (std::isfinite(m)) r += shortest(m);
  }
  return r;
}

SweepPlan::SweepPlan(SweepSpec spec)
    : spec_(std::move(spec)), base_mutex_(std::make_unique<std::mutex>()) {
  hash_ = sweep_hash(spec_);
  const std::string origin_prefix = "set by " + spec_.file + ":";
  base_ = std::make_unique<ScenarioDocument>(spec_.base_text, spec_.base);
  for (std::size_t k = 0; k < spec_.set.size(); ++k) {
    try {
      base_->set(spec_.set[k].first, spec_.set[k].second,
                 origin_prefix + std::to_string(spec_.set_lines[k]));
    } catch (const ScenarioError& e) {
      throw ScenarioError(spec_.file, spec_.set_lines[k], "set." + spec_.set[k].first,
                          e.message() + " (in " + spec_.base + ")");
    }
  }
  try {
    base_->resolve();
  } catch (const ScenarioError& e) {
    // The error is the set's if it is at a set key, inside one, or at a key that a set
    // path names on its way (an unknown first segment of it).
    const std::string& at = e.key();
    for (std::size_t k = 0; k < spec_.set.size(); ++k) {
      const std::string& p = spec_.set[k].first;
      if (at == p || at.rfind(p + ".", 0) == 0 || (!at.empty() && p.rfind(at + ".", 0) == 0))
        throw ScenarioError(spec_.file, spec_.set_lines[k], "set." + p,
                            e.message() + " (in " + spec_.base + ")");
    }
    // Elsewhere (a rule across keys): the sets' if the base is valid without them.
    bool base_valid = !spec_.set.empty();
    try {
      if (base_valid) ScenarioDocument(spec_.base_text, spec_.base).resolve();
    } catch (const ScenarioError&) {
      base_valid = false;
    }
    if (base_valid)
      throw ScenarioError(spec_.file, spec_.set_lines.front(), "set",
                          (at.empty() ? "" : at + ": ") + e.message() + " (in " + spec_.base +
                              " with the keys of set applied; it is valid without them)");
    throw;
  }
  n_ = base_->resolved().vehicles.size();
  // Counted in doubles: a product of sizes wrapped at 2^64 (the reader refuses such a
  // sweep first, at the key that makes it too large; a SweepSpec filled in code meets this).
  const double cases = double(spec_.samples) * grid_point_count(spec_.grid);
  if (cases > max_sweep_cases)
    throw ScenarioError(
        spec_.file, 0, "grid",
        "the sweep has " + number_text(cases) + " cases; at most 10^8 are supported");
  for (const SweepAxis& a : spec_.grid) grid_points_ *= a.values.size();

  columns_ = {"case", "seed"};
  for (const SweepAxis& a : spec_.grid) columns_.push_back(a.path);
  for (const SweepAxis& a : spec_.random) {
    if (a.path.find('*') == std::string::npos) {
      columns_.push_back(a.path);
      continue;
    }
    for (std::size_t j = 1; j <= n_; ++j) columns_.push_back(expand(a.path, j));
  }
  columns_.push_back("status");
  columns_.push_back("outcome");
  columns_.push_back("outcome_t");
  for (const std::string& m : spec_.metrics) columns_.push_back(m);

  auto add_files = [&](const Scenario& s) {
    for (std::string& f : force_profile_files(s)) files_.push_back(std::move(f));
  };
  add_files(base_->resolved());
  // Every grid value, and the centre of every distribution, against the base scenario:
  // a key that does not exist or a value out of range is named where the sweep gives it,
  // each one rejected (docs/sweeps.md), the first of an axis's values only.
  std::vector<ScenarioError> rejected;
  auto check = [&](const SweepAxis& a, const std::string& value, const std::string& where) {
    if (a.perturbation != Perturbation::none) return true;
    ScenarioDocument d = base_->copy();
    const std::string origin = "varied by " + spec_.file + ":" + std::to_string(a.line);
    try {
      if (a.path.find('*') == std::string::npos) d.set(a.path, value, origin);
      for (std::size_t j = 1; a.path.find('*') != std::string::npos && j <= n_; ++j)
        d.set(expand(a.path, j), value, origin);
      add_files(d.resolve());
    } catch (const ScenarioError& e) {
      // The key once (the axis's own is already the message's key), and without the
      // "--set: " the command line's messages start with: a sweep file has no --set.
      // Nor "(varied by FILE:LINE)", the line the message is already at.
      std::string message = e.message();
      if (message.rfind("--set: ", 0) == 0) message.erase(0, 7);
      for (std::size_t at; (at = message.find(" (" + origin + ")")) != std::string::npos;)
        message.erase(at, origin.size() + 3);
      bool own = e.key().empty();
      for (std::size_t j = 0; j <= n_ && !own; ++j)  // the path, or one vehicle's of `*`
        own = e.key() == (j == 0 ? a.path : expand(a.path, j));
      rejected.emplace_back(
          spec_.file, a.line, where + a.path,
          (own ? "" : e.key() + ": ") + message + " (value " + value + ", in " + spec_.base + ")");
      return false;
    }
    return true;
  };
  for (const SweepAxis& a : spec_.grid)
    for (const std::string& v : a.values)
      if (!check(a, v, "grid.")) break;
  for (const SweepAxis& a : spec_.random) {
    const Distribution& d = a.distribution;
    if (d.kind == Distribution::Kind::choice) {
      for (const std::string& v : d.choices)
        if (!check(a, v, "random.axes.")) break;
    } else {
      double centre = d.kind == Distribution::Kind::normal       ? d.a
                      : d.kind == Distribution::Kind::loguniform ? std::sqrt(d.a * d.b)
                                                                 : 0.5 * (d.a + d.b);
      centre = std::clamp(centre, d.min, d.max);
      check(a, shortest(centre), "random.axes.");
    }
  }
  if (!rejected.empty()) throw ScenarioError::all_of(std::move(rejected));
  std::sort(files_.begin(), files_.end());
  files_.erase(std::unique(files_.begin(), files_.end()), files_.end());
  // Metrics of the log: the base scenario's log must have the channel or column; a
  // metric of one has its unit (sweep.json).
  const Simulator probe(base_->resolved());
  metric_units_.assign(spec_.metrics.size(), "");
  for (std::size_t k = 0; k < spec_.metrics.size(); ++k) {
    const std::string c = sweep::metric_channel(spec_.metrics[k]);
    if (!c.empty() && c != "e_y") metric_units_[k] = channel_unit(probe.schema(), c);
    if (c.empty() || c == "e_y" || !sweep::series_named(probe.schema(), c).first.empty()) continue;
    std::vector<std::string> names;
    for (const auto& e : probe.schema().channels()) names.push_back(e.channel.name);
    const std::string guess = detail::closest_match(c, names);
    const std::string prefix = spec_.metrics[k].substr(0, spec_.metrics[k].size() - c.size());
    throw ScenarioError(
        spec_.file, spec_.metric_lines.empty() ? 0 : spec_.metric_lines[k], "metrics",
        "'" + spec_.metrics[k] + "': the log of " + spec_.base + " has no channel or column '" + c +
            "'" + (guess.empty() ? "" : " (did you mean '" + prefix + guess + "'?)") +
            "; its channels are " + detail::join_names(names));
  }
}

std::string SweepPlan::header() const {
  std::string h;
  for (const std::string& c : columns_) {
    if (!h.empty()) h += ',';
    h += csv_cell(c);
  }
  return h;
}

std::string SweepPlan::axes_json() const {
  json axes = json::array();
  for (const SweepAxis& a : spec_.grid) {
    json values = json::array();
    for (const std::string& l : a.labels) {
      double v = 0.0;
      const auto [p, ec] = std::from_chars(l.data(), l.data() + l.size(), v);
      if (ec == std::errc() && p == l.data() + l.size())
        values.push_back(v);
      else
        values.push_back(l);
    }
    json e = {{"column", a.path}, {"kind", "grid"}, {"values", values}};
    if (!a.unit.empty()) e["unit"] = a.unit;
    axes.push_back(e);
  }
  for (const SweepAxis& a : spec_.random) {
    const json dist = json::parse(a.distribution.json);
    auto entry = [&](const std::string& column) {
      json e = {{"column", column}, {"kind", "random"}, {"distribution", dist}};
      if (!a.unit.empty()) e["unit"] = a.unit;
      axes.push_back(e);
    };
    if (a.path.find('*') == std::string::npos) entry(a.path);
    for (std::size_t j = 1; a.path.find('*') != std::string::npos && j <= n_; ++j)
      entry(expand(a.path, j));
  }
  return axes.dump();
}

std::string SweepPlan::metrics_json() const {
  json list = json::array();
  for (std::size_t k = 0; k < spec_.metrics.size(); ++k) {
    const std::string& m = spec_.metrics[k];
    json e = {{"name", m}};
    for (const sweep::MetricInfo& b : sweep::builtin_metrics())
      if (m == b.name) e.update({{"unit", b.unit}, {"meaning", b.meaning}});
    if (!e.contains("unit") && !metric_units_[k].empty()) e["unit"] = metric_units_[k];
    if (!e.contains("meaning")) {
      const std::string c = sweep::metric_channel(m);
      e["meaning"] =
          m.rfind("final_", 0) == 0
              ? "largest norm of " + c + " over the vehicles, at the last logged row"
          : m.rfind("peak_", 0) == 0
              ? "largest norm of " + c + " over the vehicles and the logged rows"
              : "RMS over the last second of the largest norm of " + c + " over the vehicles";
    }
    list.push_back(e);
  }
  return list.dump();
}

std::vector<std::pair<std::string, std::string>> SweepPlan::file_hashes() const {
  std::vector<std::pair<std::string, std::string>> hashes;
  for (const std::string& f : files_) {
    // A file that cannot be read is "missing": the cases say why when they run. The
    // limit is a force profile's (a larger one is refused by the loader).
    const std::string h = detail::sha256_file(f, std::size_t{32} << 20);
    hashes.emplace_back(f, h.empty() ? "missing" : h);
  }
  return hashes;
}

std::string SweepPlan::blob() const {
  json files = json::array();
  for (const auto& [path, hash] : file_hashes()) files.push_back({path, hash});
  return json{{"sweep_text", spec_.text},
              {"sweep_file", spec_.file},
              {"base_text", spec_.base_text},
              {"files", files}}
      .dump();
}

SweepPlan SweepPlan::from_blob(const std::string& blob) {
  const json j = json::parse(blob);
  const std::string base = j.at("base_text").get<std::string>();
  SweepPlan plan(parse_sweep(j.at("sweep_text").get<std::string>(),
                             j.at("sweep_file").get<std::string>(), &base));
  // A worker reads the files at the paths the sweep named: the same content, or the
  // cases it ran would not be the sweep's (docs/sweeps.md, "Resuming").
  if (j.contains("files")) {
    for (const auto& e : j.at("files")) plan.blob_hashes_.emplace_back(e.at(0), e.at(1));
    const auto here = plan.file_hashes();
    for (const auto& [path, hash] : plan.blob_hashes_)
      for (const auto& [p, h] : here)
        if (p == path && h != hash)
          throw std::runtime_error("the file " + path + " on this Dask worker " +
                                   (h == "missing" ? std::string("cannot be read")
                                                   : "differs from the one the sweep started "
                                                     "with (SHA-256 " + h + ", not " + hash + ")") +
                                   "; every worker needs the same file at the same path");
  }
  return plan;
}

std::uint64_t SweepPlan::case_seed(std::size_t i) const {
  // Below 2^53, so that the seed is also a valid scenario seed (sensing.seed, ...).
  return mix64(spec_.seed ^ mix64(static_cast<std::uint64_t>(i) ^ 0xbb67ae8584caa73bULL)) >> 11;
}

ScenarioDocument SweepPlan::document(std::size_t i, std::vector<std::string>* cells) const {
  ScenarioDocument d = [&] {
    const std::lock_guard lock(*base_mutex_);
    return base_->copy();
  }();
  const std::uint64_t seed = case_seed(i);
  if (cells) cells->clear();
  auto origin = [&](const SweepAxis& a) {
    return "case " + std::to_string(i) + " of " + spec_.file + ":" + std::to_string(a.line);
  };
  double sizes[5] = {0, 0, 0, 0, 0};  // per Perturbation

  std::size_t g = i / spec_.samples;
  std::vector<std::size_t> at(spec_.grid.size());
  for (std::size_t k = spec_.grid.size(); k-- > 0;) {
    at[k] = g % spec_.grid[k].values.size();
    g /= spec_.grid[k].values.size();
  }
  for (std::size_t k = 0; k < spec_.grid.size(); ++k) {
    const SweepAxis& a = spec_.grid[k];
    if (cells) cells->push_back(a.labels[at[k]]);
    if (a.perturbation != Perturbation::none) {
      sizes[static_cast<int>(a.perturbation)] = a.sizes[at[k]];  // read as validated
      continue;
    }
    if (a.path.find('*') == std::string::npos) d.set(a.path, a.values[at[k]], origin(a));
    for (std::size_t j = 1; a.path.find('*') != std::string::npos && j <= n_; ++j)
      d.set(expand(a.path, j), a.values[at[k]], origin(a));
  }

  for (std::size_t k = 0; k < spec_.random.size(); ++k) {
    const SweepAxis& a = spec_.random[k];
    const Distribution& dist = a.distribution;
    const bool each = a.path.find('*') != std::string::npos;
    for (std::size_t j = each ? 1 : 0; j <= (each ? n_ : 0); ++j) {
      const std::uint64_t stream = (static_cast<std::uint64_t>(k) + 1) << 16 | j;
      std::string value;
      if (dist.kind == Distribution::Kind::choice) {
        const double u = uniform(seed, stream, 0);
        value = dist.choices[std::min(dist.choices.size() - 1,
                                      static_cast<std::size_t>(u * dist.choices.size()))];
        if (cells) cells->push_back(value);
      } else {
        double x = nan;
        for (std::uint64_t attempt = 0; attempt < 100000; ++attempt) {
          const double u = uniform(seed, stream, attempt);
          x = dist.kind == Distribution::Kind::uniform ? dist.a + (dist.b - dist.a) * u
              : dist.kind == Distribution::Kind::loguniform
                  ? dist.a * std::pow(dist.b / dist.a, u)
                  : dist.a + dist.b * normal_draw(seed, stream, attempt);
          if (x >= dist.min && x <= dist.max) break;
          x = nan;
        }
        if (!std::isfinite(x))
          throw ScenarioError(spec_.file, a.line, "random.axes." + a.path,
                              "10^5 draws gave no value within [min, max]");
        value = shortest(x);
        if (cells) cells->push_back(value);
        if (a.perturbation != Perturbation::none) {
          sizes[static_cast<int>(a.perturbation)] = x;
          continue;
        }
      }
      d.set(each ? expand(a.path, j) : a.path, value, origin(a));
    }
  }

  const bool any_size = sizes[1] != 0 || sizes[2] != 0 || sizes[3] != 0 || sizes[4] != 0;
  const bool seeds =
      spec_.per_case_seeds && (base_->resolved().has_sensing || base_->resolved().has_environment);
  if (!any_size && !seeds) return d;
  const Scenario s = d.resolve();
  const std::string here = "case " + std::to_string(i) + " of " + spec_.file;
  if (seeds && s.has_sensing && !varies(spec_, "sensing.seed"))
    d.set("sensing.seed", std::to_string(mix64(seed ^ sensing_seed_stream) >> 11), here);
  if (seeds && s.has_environment && !varies(spec_, "environment.seed"))
    d.set("environment.seed", std::to_string(mix64(seed ^ environment_seed_stream) >> 11), here);
  auto stream = [](Perturbation p, std::size_t j) {
    return perturbation_stream + (static_cast<std::uint64_t>(p) << 16 | j);
  };
  for (std::size_t j = 0; j < s.vehicles.size(); ++j) {
    const VehicleSpec& v = s.vehicles[j];
    const std::string key = "vehicles." + std::to_string(j + 1) + ".";
    if (const double a = sizes[static_cast<int>(Perturbation::attitude)]; a != 0) {
      const Vec3 axis = direction(seed, stream(Perturbation::attitude, j));
      d.set(key + "attitude", mat_json(v.attitude * exp_so3(a * deg * axis)), here);
    }
    if (const double b = sizes[static_cast<int>(Perturbation::link)]; b != 0) {
      const Vec3& q = v.link_direction;
      Vec3 axis = direction(seed, stream(Perturbation::link, j));
      axis -= axis.dot(q) * q;
      axis = axis.norm() > 1e-12 ? Vec3(axis.normalized()) : Vec3(q.unitOrthogonal());
      const Mat3 rot = exp_so3(b * deg * axis);
      d.set(key + "link_direction", vec_json(rot * q), here);
      d.set(key + "link_rate", vec_json(rot * v.link_rate), here);
    }
  }
  if (const double r = sizes[static_cast<int>(Perturbation::load_offset)]; r != 0)
    d.set("payload.position",
          vec_json(s.payload.position + r * direction(seed, stream(Perturbation::load_offset, 0))),
          here);
  if (const double r = sizes[static_cast<int>(Perturbation::load_velocity)]; r != 0)
    d.set(
        "payload.velocity",
        vec_json(s.payload.velocity + r * direction(seed, stream(Perturbation::load_velocity, 0))),
        here);
  return d;
}

Scenario SweepPlan::scenario(std::size_t i, std::vector<std::string>* cells) const {
  if (i >= size())
    throw std::out_of_range("case " + std::to_string(i) + " of a sweep of " +
                            std::to_string(size()) + " cases");
  ScenarioDocument d = document(i, cells);
  return d.resolve();
}

std::string SweepPlan::scenario_json(std::size_t i) const {
  Scenario s = scenario(i);
  s.name = spec_.name + "-case-" + std::to_string(i);
  return multilift::scenario_json(s);
}

namespace {

// Rows to the metrics and, for a saved case, to its CSV file and summary figures.
class Tee final : public SampleSink {
 public:
  Tee(SampleSink& a, SampleSink* b, SummaryFigures* f) : a_(a), b_(b), f_(f) {}
  void write(std::span<const double> row) override {
    a_.write(row);
    if (b_) b_->write(row);
    if (f_) f_->add(row);
  }

 private:
  SampleSink& a_;
  SampleSink* b_;
  SummaryFigures* f_;
};

}  // namespace

CaseResult SweepPlan::run(std::size_t i, const CaseOptions& options) const {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  CaseResult r;
  r.index = i;
  r.seed = case_seed(i);
  r.metrics.assign(spec_.metrics.size(), nan);
  Scenario s;
  std::unique_ptr<Simulator> sim;
  try {
    s = scenario(i, &r.cells);
    s.name = spec_.name + "-case-" + std::to_string(i);
    sim = std::make_unique<Simulator>(s);
  } catch (const std::exception& e) {
    r.status = "invalid";
    r.message = e.what();
    r.cells.resize(axis_columns());
    r.wall = elapsed();
    return r;
  }

  std::atomic<bool> stop{false};
  bool timed_out = false;
  sweep::CaseMetrics metrics(sim->schema(), spec_, sim->scenario_steps() / log_stride(s) + 2);
  // Sampling a row evaluates the law and every channel (~40 µs at n = 4); when the
  // metrics need only |e_y| it is read off the state at the logged instants instead,
  // and the law is evaluated where the logged run would have found it singular.
  const bool rows = !options.output.empty() || options.sample_rows || metrics.needs_rows();
  const std::size_t stride = sim->clock().log_stride, N = sim->scenario_steps();
  sim->on_step([&](const Simulator& m) {
    const std::size_t k = m.steps();
    if (!rows && (k % stride == 0 || k == N)) metrics.record(m);
    if ((k & 255) != 0) return;
    if (options.stop && options.stop->load(std::memory_order_relaxed)) stop.store(true);
    if (spec_.timeout > 0 && elapsed() > spec_.timeout) {
      timed_out = true;
      stop.store(true);
    }
  });
  std::unique_ptr<CsvWriter> csv;
  std::unique_ptr<SummaryFigures> figures;
  if (!options.output.empty()) {
    std::filesystem::create_directories(options.output);
    csv = std::make_unique<CsvWriter>(
        (std::filesystem::path(options.output) / "trajectory.csv").string(), sim->schema());
    figures = std::make_unique<SummaryFigures>(sim->schema());
  }
  Tee tee(metrics, csv.get(), figures.get());
  if (!rows) metrics.record(*sim);
  bool ok = sim->run(rows ? &tee : nullptr, {.progress = nullptr, .stop = &stop, .interrupt = {}});
  Failure failure = sim->failure();
  std::string error = sim->error();
  // A flight that ended (lost or crashed) between logged instants: its last state is
  // where the metrics end, as the row `multilift run` logs there.
  if (!rows && sim->status() == Status::ended && !metrics.has_row_at(sim->time()))
    metrics.record(*sim);
  if (!rows) {
    // Where the logged run samples a row, the law is evaluated at that state: if it
    // cannot be, that run fails there, without the row.
    auto sample_fails = [&] {
      try {
        sim->sample();
        return false;
      } catch (const SimulationError& e) {
        failure = e.kind();
        error = e.what();
        return true;
      }
    };
    const bool at_row = metrics.has_row_at(sim->time());
    if (ok) {
      if (sample_fails()) {
        metrics.drop_last();
        ok = false;
      }
    } else if (failure == Failure::interrupted) {
      if (!at_row && !sample_fails()) metrics.record(*sim);  // the last state reached
    } else if (at_row) {
      const Failure step_failure = failure;
      const std::string step_error = error;
      if (sample_fails()) {
        metrics.drop_last();
      } else {
        failure = step_failure;
        error = step_error;
      }
    }
  }
  if (!ok) {
    r.status = failure == Failure::interrupted ? (timed_out ? "timeout" : "interrupted")
               : failure == Failure::other     ? "error"
                                               : failure_name(failure);
    r.message = error;
    if (failure == Failure::interrupted && timed_out)
      r.message = "the case ran longer than timeout = " + shortest(spec_.timeout) +
                  " s of wall time (" + error + ")";
  }
  const FlightOutcome flight = sim->flight();
  r.outcome = flight_result_name(ok ? flight.result : FlightResult::failed);
  r.outcome_t = flight.t;
  if (ok && (flight.result == FlightResult::lost || flight.result == FlightResult::crashed)) {
    r.status = flight_result_name(flight.result);
    r.message = flight.reason;
  }
  if (csv) {
    csv->close();
    write_text_file((std::filesystem::path(options.output) / "summary.json").string(),
                    summary_json(s, sim->outcome(), figures->figures(), sim->schema()));
  }
  r.wall = elapsed();
  r.metrics = metrics.values(*sim, ok, r.wall);
  return r;
}

}  // namespace multilift

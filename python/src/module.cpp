// multilift._multilift: the C++ core for Python (see docs/python.md). Everything physical
// and every loop (loader, model, controllers, integrators, the Simulator) is the
// library's; this file only converts between Python objects, numpy arrays and the
// library's types. The package python/multilift wraps it in the documented API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "claim.hpp"
#include "multilift/control/controllers.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/run_folder.hpp"
#include "multilift/io/scenario_document.hpp"
#include "multilift/io/scenario_schema.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/sim/worker_pool.hpp"
#include "multilift/spec/format.hpp"
#include "multilift/spec/typed_variant.hpp"
#include "multilift/version.hpp"
#include "reference_bridge.hpp"
#include "signal_poll.hpp"

namespace py = pybind11;
using namespace multilift;

namespace {

// A step or a sample that could not be taken; raised as multilift.SimulationError.
class StepFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// ---- numpy <-> Eigen ---------------------------------------------------------------

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string s = "(";
  for (std::size_t k = 0; k < shape.size(); ++k) s += (k ? ", " : "") + std::to_string(shape[k]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

Array as_array(py::handle h, const std::vector<py::ssize_t>& shape, const std::string& what) {
  Array a = Array::ensure(h);
  if (!a) throw py::value_error(what + ": expected an array of numbers");
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(k) == shape[k];
  if (!ok) {
    std::vector<py::ssize_t> got(a.shape(), a.shape() + a.ndim());
    throw py::value_error(what + ": expected shape " + shape_text(shape) + ", got " +
                          shape_text(got));
  }
  return a;
}

// as_array for a state, inputs or forces: a NaN or an infinity in them would come back
// as NaN derivatives and energies (or a failed step) rather than as an error.
Array as_finite_array(py::handle h, const std::vector<py::ssize_t>& shape,
                      const std::string& what) {
  Array a = as_array(h, shape, what);
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (const double v = a.data()[k]; !std::isfinite(v))
      throw py::value_error(what + ": every entry must be finite, found " +
                            (std::isnan(v) ? std::string("NaN")
                             : v > 0       ? "inf"
                                           : "-inf") +
                            " at index " + std::to_string(k) + " (in row-major order)");
  return a;
}

Vec3 vec3(py::handle h, const std::string& what) {
  const Array a = as_finite_array(h, {3}, what);
  return Vec3(a.at(0), a.at(1), a.at(2));
}

Array to_array(const Vec3& v) {
  Array a(std::vector<py::ssize_t>{3});
  std::copy(v.data(), v.data() + 3, a.mutable_data());
  return a;
}

template <class F>
Array stack3(std::size_t n, F get) {
  Array a({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = get(i);
    for (int k = 0; k < 3; ++k) *p++ = v[k];
  }
  return a;
}

template <class F>
Array stack33(std::size_t n, F get) {
  Array a({static_cast<py::ssize_t>(n), py::ssize_t{3}, py::ssize_t{3}});
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Mat3 m = get(i);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) *p++ = m(r, c);
  }
  return a;
}

template <class F>
Array stack1(std::size_t n, F get) {
  Array a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(n)});
  for (std::size_t i = 0; i < n; ++i) a.mutable_data()[i] = get(i);
  return a;
}

// ---- states as dicts, from the parts of the state space ------------------------------

std::vector<py::ssize_t> part_shape(const FactorBlock& b, const Part& p, std::size_t n) {
  std::vector<py::ssize_t> shape;
  if (b.per_vehicle) shape.push_back(static_cast<py::ssize_t>(n));
  shape.push_back(static_cast<py::ssize_t>(p.rows));
  if (p.cols > 1) shape.push_back(static_cast<py::ssize_t>(p.cols));
  return shape;
}

py::dict state_dict(const State& x) {
  py::dict d;
  for (const FactorBlock& b : x.space().blocks()) {
    const std::size_t stride = b.factor->coordinates();
    for (const Part& p : b.parts) {
      Array a(part_shape(b, p, b.count));
      double* out = a.mutable_data();
      for (std::size_t e = 0; e < (b.per_vehicle ? b.count : 1); ++e) {
        const double* in = x.data() + b.x + e * stride + p.offset;
        for (std::size_t r = 0; r < p.rows; ++r)
          for (std::size_t c = 0; c < p.cols; ++c) *out++ = in[c * p.rows + r];  // row-major
      }
      d[py::str(p.name)] = a;
    }
    // The element's modes (a link's "slack"), as one-number parts of the same shape.
    for (std::size_t k = 0; k < b.modes.size(); ++k) {
      Array a(part_shape(b, {b.modes[k], 1, 1, 0}, b.count));
      double* out = a.mutable_data();
      for (std::size_t e = 0; e < (b.per_vehicle ? b.count : 1); ++e)
        *out++ = static_cast<double>(x.mode(b.m + e * b.modes.size() + k));
      d[py::str(b.modes[k])] = a;
    }
  }
  return d;
}

// Overwrites the parts of `x` given in `d`.
void update_state(State& x, const py::dict& d) {
  std::vector<std::string> names;
  for (const FactorBlock& b : x.space().blocks()) {
    for (const Part& p : b.parts) names.push_back(p.name);
    for (const std::string& m : b.modes) names.push_back(m);
  }
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      throw py::value_error("state: unknown key '" + key + "' (expected " + list + ")");
    }
  }
  for (const FactorBlock& b : x.space().blocks()) {
    const std::size_t stride = b.factor->coordinates();
    for (const Part& p : b.parts) {
      if (!d.contains(p.name)) continue;
      const Array a =
          as_finite_array(d[py::str(p.name)], part_shape(b, p, b.count), "state['" + p.name + "']");
      const double* in = a.data();
      for (std::size_t e = 0; e < (b.per_vehicle ? b.count : 1); ++e) {
        double* out = x.data() + b.x + e * stride + p.offset;
        for (std::size_t r = 0; r < p.rows; ++r)
          for (std::size_t c = 0; c < p.cols; ++c) out[c * p.rows + r] = *in++;
      }
    }
    for (std::size_t k = 0; k < b.modes.size(); ++k) {
      const std::string& name = b.modes[k];
      if (!d.contains(name)) continue;
      const Array a = as_array(d[py::str(name)], part_shape(b, {name, 1, 1, 0}, b.count),
                               "state['" + name + "']");
      for (std::size_t e = 0; e < (b.per_vehicle ? b.count : 1); ++e) {
        const double v = a.data()[e];
        if (!(v >= 0.0 && v <= 255.0 && v == std::floor(v)))
          throw py::value_error("state['" + name +
                                "']: a mode is a whole number from 0 to 255, got " +
                                std::to_string(v));
        x.set_mode(b.m + e * b.modes.size() + k, static_cast<std::uint8_t>(v));
      }
    }
  }
}

void check_keys(const py::dict& d, std::initializer_list<const char*> allowed,
                const std::string& what) {
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw py::value_error(what + ": unknown key '" + key + "' (expected " + list + ")");
    }
  }
}

// Inputs and external forces from {f, M, u, F_ext_load, F_ext}; missing entries are
// zero. Giving u (n, 3) selects the simplified model: u_i is the thrust force itself.
std::pair<Inputs, ExternalForces> inputs_from(const py::dict& d, std::size_t n_) {
  check_keys(d, {"f", "M", "u", "F_ext_load", "F_ext"}, "inputs");
  const auto n = static_cast<py::ssize_t>(n_);
  Inputs u(n_);
  ExternalForces F(n_);
  if (d.contains("F_ext_load")) F.load = vec3(d["F_ext_load"], "inputs['F_ext_load']");
  if (d.contains("f")) {
    const Array a = as_finite_array(d["f"], {n}, "inputs['f']");
    for (py::ssize_t i = 0; i < n; ++i) u.vehicles[i].f = a.at(i);
  }
  const auto per_vehicle = [&](const char* key, auto set) {
    if (!d.contains(key) || d[key].is_none()) return;
    const Array a = as_finite_array(d[key], {n, 3}, std::string("inputs['") + key + "']");
    for (py::ssize_t i = 0; i < n; ++i) set(i, Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2)));
  };
  per_vehicle("M", [&](py::ssize_t i, const Vec3& m) { u.vehicles[i].M = m; });
  per_vehicle("F_ext", [&](py::ssize_t i, const Vec3& f) { F.vehicles[i] = f; });
  per_vehicle("u", [&](py::ssize_t i, const Vec3& t) {
    u.vehicles[i].thrust_is_vector = true;
    u.vehicles[i].u = t;
    u.vehicles[i].f = t.norm();
  });
  return {u, F};
}

// ---- the log schema -------------------------------------------------------------------

py::list channels_list(const LogSchema& schema) {
  py::list out;
  for (const LogSchema::Entry& e : schema.channels()) {
    py::dict c;
    c["name"] = e.channel.name;
    c["column"] = e.channel.column;
    c["rows"] = e.channel.rows;
    c["cols"] = e.channel.cols;
    c["per_vehicle"] = e.per_vehicle;
    c["first"] = e.first;
    c["stride"] = e.stride;
    std::vector<std::size_t> numbers;
    for (const std::size_t i : e.vehicles) numbers.push_back(i + 1);
    c["vehicles"] = numbers;  // per vehicle: the vehicles logged, from 1
    c["unit"] = e.channel.unit;
    c["doc"] = e.channel.doc;
    out.append(c);
  }
  return out;
}

// Every group a run's log can hold (the core, a rigid-body load's, rotors, each link kind,
// the controllers, the disturbances), as the README's column table lists them.
std::vector<ChannelGroup> every_group() {
  std::vector<ChannelGroup> all;
  std::vector<std::vector<ChannelGroup>> lists = {
      LogSchema::core_groups(), LogSchema::payload_groups(), LogSchema::rotor_groups({0})};
  for (const LinkKind& k : link_kinds()) lists.push_back(LogSchema::link_groups(k, {0}));
  lists.push_back(controller_channel_groups());
  for (const auto& groups : lists) all.insert(all.end(), groups.begin(), groups.end());
  for (const DisturbanceType& t : disturbance_types())
    if (t.channel_groups) {
      const std::vector<ChannelGroup> groups = t.channel_groups();
      all.insert(all.end(), groups.begin(), groups.end());
    }
  return all;
}

// Every channel a log can hold, also those a given run did not log, so that Python's
// accessors exist (reading None) and know whether they take a vehicle number.
py::list log_channels() {
  py::list out;
  for (const ChannelGroup& g : every_group())
    for (const Channel& c : g.channels) {
      py::dict d;
      d["name"] = c.name;
      d["column"] = c.column;
      d["rows"] = c.rows;
      d["cols"] = c.cols;
      d["per_vehicle"] = g.per_vehicle;
      d["unit"] = c.unit;
      d["doc"] = c.doc;
      out.append(d);
    }
  return out;
}

// The log schema of a CSV header that came without one (summary.json missing, or
// written before it recorded the schema), in summary.json's "log" form: the channels
// whose columns are all in the header, named as LogSchema names them; a channel per
// vehicle for the vehicles 1..n that have all of its columns, n being the number of
// vehicles that have every core channel.
py::dict header_schema(const std::vector<std::string>& header) {
  auto has = [&](const std::vector<std::string>& names) {
    return std::all_of(names.begin(), names.end(), [&](const std::string& name) {
      return std::find(header.begin(), header.end(), name) != header.end();
    });
  };
  const std::vector<ChannelGroup> groups = every_group();
  std::size_t n = 0;
  for (bool whole = true; whole;) {
    for (const ChannelGroup& g : LogSchema::core_groups())
      if (g.per_vehicle)
        for (const Channel& c : g.channels)
          whole = whole && has(LogSchema::column_names(c, true, n + 1));
    if (whole) ++n;
  }
  py::list channels;
  for (const ChannelGroup& g : groups)
    for (const Channel& c : g.channels) {
      std::vector<std::string> columns;
      std::vector<std::size_t> vehicles;
      if (!g.per_vehicle) {
        columns = LogSchema::column_names(c, false, 0);
        if (!has(columns)) continue;
      } else {
        for (std::size_t i = 1; i <= n; ++i) {
          const std::vector<std::string> own = LogSchema::column_names(c, true, i);
          if (!has(own)) continue;
          columns.insert(columns.end(), own.begin(), own.end());
          vehicles.push_back(i);
        }
        if (vehicles.empty()) continue;
      }
      py::dict d;
      d["name"] = c.name;
      d["shape"] = c.cols == 1 ? (c.rows == 1 ? std::vector<std::size_t>{}
                                              : std::vector<std::size_t>{c.rows})
                               : std::vector<std::size_t>{c.rows, c.cols};
      d["per_vehicle"] = g.per_vehicle;
      d["unit"] = c.unit;
      d["description"] = c.doc;
      d["columns"] = columns;
      if (g.per_vehicle && vehicles.size() != n) d["logged_vehicles"] = vehicles;
      channels.append(d);
    }
  py::dict log;
  log["vehicles"] = n;
  log["columns"] = header.size();
  log["channels"] = channels;
  return log;
}

// A row as a dict of arrays by channel name (per vehicle: (n, ...)), and the non-core
// columns by CSV name under "channels".
py::dict row_dict(const LogSchema& schema, std::span<const double> row) {
  py::dict d, extra;
  std::size_t core = 0;
  for (const ChannelGroup& g : LogSchema::core_groups()) core += schema.width(g);
  for (const LogSchema::Entry& e : schema.channels()) {
    const Channel& c = e.channel;
    const std::size_t copies = e.copies();
    if (!e.per_vehicle && e.size() == 1) {
      d[py::str(c.name)] = row[e.first];
      continue;
    }
    std::vector<py::ssize_t> shape;
    if (e.per_vehicle) shape.push_back(static_cast<py::ssize_t>(copies));
    if (e.size() > 1) shape.push_back(static_cast<py::ssize_t>(c.rows));
    if (c.cols > 1) shape.push_back(static_cast<py::ssize_t>(c.cols));
    Array a(shape);
    double* p = a.mutable_data();
    for (std::size_t i = 0; i < copies; ++i)
      for (std::size_t k = 0; k < e.size(); ++k) *p++ = row[e.first + i * e.stride + k];
    d[py::str(c.name)] = a;
  }
  for (std::size_t k = core; k < schema.width(); ++k) extra[py::str(schema.columns()[k])] = row[k];
  d["channels"] = extra;
  return d;
}

// ---- runs -----------------------------------------------------------------------------

// Keeps every row (for numpy), the figures of summary.json, and passes rows on to a
// CSV file when there is one.
class Collect final : public SampleSink {
 public:
  Collect(const LogSchema& schema, std::size_t rows_expected, SampleSink* next)
      : width_(schema.width()), figures_(schema), next_(next) {
    data_.reserve(rows_expected * width_);
  }
  void write(std::span<const double> row) override {
    data_.insert(data_.end(), row.begin(), row.end());
    figures_.add(row);
    if (next_) next_->write(row);
  }
  std::size_t rows() const { return width_ ? data_.size() / width_ : 0; }
  std::size_t width() const { return width_; }
  const std::vector<double>& data() const { return data_; }
  Figures figures() const { return figures_.figures(); }

 private:
  std::size_t width_;
  std::vector<double> data_;
  SummaryFigures figures_;
  SampleSink* next_;
};

using multilift_python::Claim;
using multilift_python::SignalPoll;

std::shared_ptr<Simulator> make_simulator(const Scenario& s,
                                          std::shared_ptr<const Reference> reference = nullptr) {
  try {
    return std::make_shared<Simulator>(s, std::move(reference));
  } catch (const std::exception& e) {
    throw py::value_error(s.source + ": " + e.what());
  }
}

// One run: made with the GIL held (the simulator, the output files), then run
// without it, on any thread (execute_run), then turned into Python objects (run_dict).
struct PreparedRun {
  // The output folder's lock (docs/hardening.md, "One run per folder"); first, so that
  // it is released last, after the CSV is closed.
  std::unique_ptr<FolderLock> lock;
  const Scenario* scenario = nullptr;
  std::shared_ptr<Simulator> sim;
  std::unique_ptr<CsvWriter> csv;
  std::string summary_path;
  std::unique_ptr<Collect> sink;
  RunOutcome outcome;
  Figures figures;
  std::string summary;
};

// A Result holds every row in memory, which the command line, writing them to
// trajectory.csv as they come, does not: rows beyond the machine's memory are refused
// before anything is written (before, std::bad_alloc came out as a bare MemoryError).
void refuse_beyond_memory(const Scenario& s, std::size_t rows, std::size_t width) {
  const double bytes = double(rows) * double(width) * sizeof(double);
  const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (!(memory > 0.0) || bytes <= memory) return;
  const std::string text =
      s.source + ": the run's Result holds its " + number_text(double(rows)) + " rows of " +
      std::to_string(width) + " values in memory, " + number_text(bytes / 1e9) +
      " GB, beyond this machine's " + number_text(std::round(memory / 1e8) / 10.0) +
      " GB: log less often (log.every), shorten the duration, or run it with the command "
      "line (`multilift run`), which writes the rows to trajectory.csv as they come";
  PyErr_SetString(PyExc_MemoryError, text.c_str());
  throw py::error_already_set();
}

PreparedRun prepare_run(const Scenario& s, const std::optional<std::string>& out_dir,
                        std::shared_ptr<const Reference> reference = nullptr) {
  PreparedRun r;
  r.scenario = &s;
  r.sim = make_simulator(s, std::move(reference));
  const std::size_t rows = r.sim->scenario_steps() / r.sim->clock().log_stride + 2;
  refuse_beyond_memory(s, rows, r.sim->schema().width());
  if (out_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*out_dir, ec);
    if (ec)
      throw std::runtime_error("cannot create the output folder " + *out_dir + ": " + ec.message());
    std::string locked;
    r.lock = std::make_unique<FolderLock>(*out_dir, locked);
    if (!locked.empty()) throw std::runtime_error(locked);
    if (const std::string left = remove_run_outputs(*out_dir); !left.empty())
      throw std::runtime_error(left);
    r.csv = std::make_unique<CsvWriter>(
        (std::filesystem::path(*out_dir) / "trajectory.csv").string(), r.sim->schema());
    r.summary_path = (std::filesystem::path(*out_dir) / "summary.json").string();
  }
  r.sink = std::make_unique<Collect>(r.sim->schema(), rows, r.csv.get());
  return r;
}

// Without the GIL: the run, its summary, and its files closed.
void execute_run(PreparedRun& r, const RunControl& control) {
  r.sim->run(r.sink.get(), control);
  r.outcome = r.sim->outcome();
  r.figures = r.sink->figures();
  r.summary = summary_json(*r.scenario, r.outcome, r.figures, r.sim->schema());
  if (r.csv) {
    r.csv->close();
    write_text_file(r.summary_path, r.summary);
  }
}

py::dict run_dict(const PreparedRun& run, py::object interrupt) {
  const Collect& sink = *run.sink;
  const Simulator& sim = *run.sim;
  const RunOutcome& outcome = run.outcome;
  Array data({static_cast<py::ssize_t>(sink.rows()), static_cast<py::ssize_t>(sink.width())});
  std::copy(sink.data().begin(), sink.data().end(), data.mutable_data());
  py::dict r;
  r["n"] = sim.model().n();
  r["columns"] = sim.schema().columns();
  r["channels"] = channels_list(sim.schema());
  r["data"] = data;
  r["ok"] = outcome.ok;
  r["error"] = outcome.error;
  // How the flight ended, as summary.json "outcome": ok alone cannot tell lost from crashed.
  py::dict flight;
  flight["result"] = flight_result_name(outcome.flight.result);
  flight["reason"] = outcome.flight.reason;
  flight["t"] = outcome.flight.t;
  r["outcome"] = flight;
  r["steps"] = outcome.steps;
  r["t_final"] = outcome.t_final;
  r["wall_seconds"] = outcome.wall_seconds;
  r["final_state"] = state_dict(outcome.final_state);
  r["summary_json"] = run.summary;
  r["interrupt"] = interrupt;
  py::list fig;
  for (const auto& [name, value] : run.figures) fig.append(py::make_tuple(name, value));
  r["figures"] = fig;
  return r;
}

// The pending exception (a Ctrl-C) as an object, cleared, or None.
py::object fetch_interrupt(const SignalPoll& poll) {
  // A Ctrl-C seen by the poll, or a KeyboardInterrupt a Python reference left pending.
  if (!poll.raised() && !PyErr_Occurred()) return py::none();
  py::error_already_set e;
  return e.value();
}

// Runs the scenario exactly as `multilift run` does; with `out_dir`, also writes its
// trajectory.csv and summary.json with the same writers.
py::dict run(const Scenario& s, std::optional<std::string> out_dir, py::object reference) {
  PreparedRun r = prepare_run(s, out_dir, python_reference(reference));
  SignalPoll poll;
  RunControl control;
  control.interrupt = [&poll] { return poll(); };
  {
    py::gil_scoped_release release;
    execute_run(r, control);
  }
  // Ctrl-C: the rows so far are returned with the exception, which Python raises again.
  return run_dict(r, fetch_interrupt(poll));
}

// The scenarios on `jobs` threads (0: every core), each as run() runs it; no thread
// holds the GIL meanwhile. Every simulator is made first, so that a scenario the
// library refuses raises before anything runs. Ctrl-C ends every run after its
// current step; each result then holds its rows so far, and "interrupt" is set on all.
py::list run_many(const std::vector<Scenario>& scenarios,
                  const std::vector<std::optional<std::string>>& out_dirs, unsigned jobs) {
  if (!out_dirs.empty() && out_dirs.size() != scenarios.size())
    throw py::value_error("run_many: " + std::to_string(out_dirs.size()) + " output folders for " +
                          std::to_string(scenarios.size()) + " scenarios");
  std::vector<PreparedRun> runs;
  runs.reserve(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i)
    runs.push_back(prepare_run(scenarios[i], out_dirs.empty() ? std::nullopt : out_dirs[i]));
  std::atomic<bool> stop{false};
  SignalPoll poll;
  RunControl control;
  control.stop = &stop;
  // Only the calling (main) thread can run Python's signal handlers: it asks while it
  // runs a scenario itself, and while it waits for the other threads.
  const std::thread::id caller = std::this_thread::get_id();
  control.interrupt = [&] {
    if (std::this_thread::get_id() == caller && poll()) stop = true;
    return stop.load();
  };
  {
    py::gil_scoped_release release;
    WorkerPool pool(pool_threads(jobs, runs.size()));
    pool.run(
        runs.size(), [&](std::size_t i) { execute_run(runs[i], control); },
        [&] {
          if (poll()) stop = true;
        });
  }
  const py::object interrupt = fetch_interrupt(poll);
  py::list out;
  for (const PreparedRun& r : runs) out.append(run_dict(r, interrupt));
  return out;
}

// ---- dynamics and controller alone ------------------------------------------------------

py::dict accelerations_dict(const Model& model, const State& x, const Inputs& u,
                            const ExternalForces& F) {
  const std::size_t n = model.n();
  Accelerations a(n);
  forward_dynamics(model, x, u, F, a);
  const Energy E = energy(model, x);
  py::dict d;
  d["y_ddot"] = to_array(a.y_ddot);
  d["omega_dot"] = stack3(n, [&](std::size_t i) { return a.omega_dot[i]; });
  d["Omega_dot"] = stack3(n, [&](std::size_t i) { return a.Omega_dot[i]; });
  d["tension"] = stack1(n, [&](std::size_t i) { return a.tension[i]; });
  d["kinetic"] = E.kinetic;
  d["potential"] = E.potential;
  d["energy"] = E.total();
  d["power"] = input_power(model, x, u, F);
  d["x"] = stack3(n, [&](std::size_t i) { return vehicle_position(model, x, i); });
  return d;
}

py::dict control_dict(const ControlOutput& o, const State& x, bool full) {
  const std::size_t n = o.vehicles.size();
  const auto& v = o.vehicles;
  py::dict d;
  d["y_d"] = to_array(o.y_d);
  d["e_y"] = to_array(o.e_y);
  d["e_ydot"] = to_array(o.e_ydot);
  d["F_d"] = to_array(o.F_d);
  d["q_d"] = stack3(n, [&](std::size_t i) { return v[i].q_d; });
  d["omega_d"] = stack3(n, [&](std::size_t i) { return v[i].omega_d; });
  d["omega_d_dot"] = stack3(n, [&](std::size_t i) { return v[i].omega_d_dot; });
  d["e_q"] = stack3(n, [&](std::size_t i) { return v[i].e_q; });
  d["e_omega"] = stack3(n, [&](std::size_t i) { return v[i].e_omega; });
  d["mu"] = stack3(n, [&](std::size_t i) { return v[i].mu; });
  d["u"] = stack3(n, [&](std::size_t i) { return v[i].u; });
  d["R_c"] = stack33(n, [&](std::size_t i) { return v[i].R_c; });
  d["Omega_c"] = stack3(n, [&](std::size_t i) { return v[i].Omega_c; });
  d["Omega_c_dot"] = stack3(n, [&](std::size_t i) { return v[i].Omega_c_dot; });
  d["e_R"] = stack3(n, [&](std::size_t i) { return v[i].e_R; });
  d["e_Omega"] = stack3(n, [&](std::size_t i) { return v[i].e_Omega; });
  d["f"] = stack1(n, [&](std::size_t i) { return v[i].f; });
  d["M"] = stack3(n, [&](std::size_t i) { return v[i].M; });
  d["psi"] = stack1(n, [&](std::size_t i) {
    return full ? rotation_angle_between(x.R(i), v[i].R_c) * 180.0 / std::numbers::pi : 0.0;
  });
  return d;
}

std::string at_time(const std::string& what, double t) {
  std::ostringstream os;
  os.precision(6);
  os << what << " at t = " << t << " s";
  return os.str();
}

std::unique_ptr<Model> make_model(const Scenario& s) {
  try {
    return std::make_unique<Model>(model_parameters(s));
  } catch (const std::exception& e) {
    throw py::value_error(s.source + ": " + e.what());
  }
}

// The scenario's control law by itself: (t, state) -> inputs, no loop and no hold.
class Controller {
 public:
  explicit Controller(const Scenario& s) : s_(s), model_(make_model(s)) {
    try {
      const std::shared_ptr<const Reference> reference = make_reference(s.reference);
      law_ = make_controller(s.controller, *model_, reference, false).inputs;
      if (const ControllerConfig* c = geometric_config(s.controller))
        details_ = std::make_unique<GeometricController>(*model_, *c, reference);
    } catch (const std::exception& e) {
      throw py::value_error(s.source + ": " + e.what());
    }
  }
  std::string type() const { return type_name_of(s_.controller); }
  std::size_t n() const { return model_->n(); }

  // The state as the law in a run sees it: a slack cable's (q_i, ω_i) from r_i and its
  // rate (link_view, docs/model.md §13), not the last held ω_i that the state keeps.
  State state_of(const py::dict& d) const {
    State x = initial_state(s_);
    update_state(x, d);
    State view;
    return State(link_view(*model_, x, view));
  }

  // (f (n,), M (n, 3)); a singularity -> SimulationError.
  py::tuple compute(const py::dict& state, double t) {
    const State x = state_of(state);
    Inputs u(model_->n());
    try {
      law_->evaluate(t, x, u);
    } catch (const std::exception& e) {
      throw StepFailure(at_time(e.what(), t));
    }
    const std::size_t n = model_->n();
    return py::make_tuple(stack1(n, [&](std::size_t i) { return u.vehicles[i].f; }),
                          stack3(n, [&](std::size_t i) { return u.vehicles[i].M; }));
  }

  py::dict details(const py::dict& state, double t) {
    if (!details_)
      throw py::value_error("controller.type is " + type() + ": there is no feedback law");
    const State x = state_of(state);
    try {
      details_->compute(t, x, out_);
    } catch (const std::exception& e) {
      throw StepFailure(at_time(e.what(), t));
    }
    return control_dict(out_, x, details_->config().model == AttitudeModel::full);
  }

 private:
  Scenario s_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<InputSource> law_;
  std::unique_ptr<GeometricController> details_;
  ControlOutput out_;
};

// ---- the stepping simulator -----------------------------------------------------------------

// Every call that reads or changes the Simulator claims it first (Simulator::claim()),
// the GIL held, so that while one thread is inside (a step, without the GIL) another
// thread's call is refused with RuntimeError ("used from two threads at once") instead
// of reading a state half written or changing the inputs of a step under way; claim()
// holds it across several calls (python/multilift). n and scenario_steps never change.
class PySimulator {
 public:
  PySimulator(const Scenario& s, py::object reference)
      : sim_(make_simulator(s, python_reference(reference))) {}

  void reset() {
    const InUse use = sim_->claim();
    sim_->reset();
  }

  // Steps taken; Ctrl-C raises KeyboardInterrupt within a few steps, the state kept.
  std::size_t step(std::size_t count) {
    const InUse use = sim_->claim();  // with the GIL: no other thread's call is inside
    bool ok = true;
    std::size_t taken = 0;
    SignalPoll poll;
    {
      py::gil_scoped_release release;
      taken = sim_->step(count, [&poll] { return poll(); });
      ok = taken == count || poll.raised();
    }
    if (poll.raised() || PyErr_Occurred()) throw py::error_already_set();
    if (!ok && sim_->status() == Status::ended) {  // lost or crashed, with termination.stop
      const FlightOutcome f = sim_->flight();
      throw StepFailure("the flight has ended (" + std::string(flight_result_name(f.result)) +
                        ": " + f.reason + "); reset() starts a new one");
    }
    if (!ok) throw StepFailure(sim_->error());
    return taken;
  }
  py::dict outcome() const {
    const InUse use = sim_->claim();
    const FlightOutcome f = sim_->flight();
    py::dict d;
    d["result"] = flight_result_name(f.result);
    d["reason"] = f.reason;
    d["t"] = f.t;
    return d;
  }

  py::dict sample() {
    const InUse use = sim_->claim();
    std::span<const double> row;
    try {
      row = sim_->sample();
    } catch (const std::exception& e) {
      throw StepFailure(e.what());
    }
    py::dict d = row_dict(sim_->schema(), row);
    const Model& model = sim_->model();
    const std::size_t n = model.n();
    const Accelerations& a = sim_->sampled_accelerations();
    const Energy E = energy(model, sim_->state());
    d["y_ddot"] = to_array(a.y_ddot);
    d["omega_dot"] = stack3(n, [&](std::size_t i) { return a.omega_dot[i]; });
    d["Omega_dot"] = stack3(n, [&](std::size_t i) { return a.Omega_dot[i]; });
    d["kinetic"] = E.kinetic;
    d["potential"] = E.potential;
    return d;
  }

  py::dict state() const {
    const InUse use = sim_->claim();
    return state_dict(sim_->state());
  }
  void set_state(const py::dict& d) {
    const InUse use = sim_->claim();
    State x = sim_->state();
    update_state(x, d);
    // A state set without the observer's p̂ starts its estimate at 0 (docs/model.md §18).
    if (!d.contains("p_hat")) sim_->start_controller_states(x);
    sim_->set_state(x);
  }
  double time() const {
    const InUse use = sim_->claim();
    return sim_->time();
  }
  std::size_t steps() const {
    const InUse use = sim_->claim();
    return sim_->steps();
  }
  std::size_t n() const { return sim_->model().n(); }
  std::size_t scenario_steps() const { return sim_->scenario_steps(); }
  const std::shared_ptr<Simulator>& shared() const { return sim_; }
  Array reference(double t) const {
    const InUse use = sim_->claim();
    return to_array(sim_->reference().position(t));
  }
  Claim claim() const {
    return Claim([sim = sim_] { return std::shared_ptr<void>(new InUse(sim->claim())); });
  }

  void set_external_force(py::object load, py::object vehicles) {
    const InUse use = sim_->claim();
    const std::size_t n = sim_->model().n();
    const Vec3 F_load = load.is_none() ? Vec3(Vec3::Zero()) : vec3(load, "load");
    std::vector<Vec3> F(n, Vec3::Zero());
    if (!vehicles.is_none()) {
      const Array a = as_finite_array(vehicles, {static_cast<py::ssize_t>(n), 3}, "vehicles");
      for (std::size_t i = 0; i < n; ++i) F[i] = Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2));
    }
    if (load.is_none() && vehicles.is_none())
      sim_->applied_forces().clear();
    else
      sim_->applied_forces().set(F_load, F);
  }

  void set_inputs(py::object action, const std::string& mode) {
    const InUse use = sim_->claim();
    const std::size_t n = sim_->model().n();
    if (mode == "none" || action.is_none()) {
      sim_->input_override().set(InputOverride::Mode::none);
      return;
    }
    if (mode != "add" && mode != "replace")
      throw py::value_error("mode: expected 'add', 'replace' or 'none', got '" + mode + "'");
    const Array a = as_array(action, {static_cast<py::ssize_t>(n), 4}, "action");
    for (std::size_t i = 0; i < n; ++i)
      for (py::ssize_t j = 0; j < 4; ++j)
        if (!std::isfinite(a.at(i, j)))
          throw py::value_error("action: vehicle " + std::to_string(i + 1) + "'s " +
                                (j == 0 ? std::string("f") : "M[" + std::to_string(j - 1) + "]") +
                                " is " + number_text(a.at(i, j)) + "; actions must be finite");
    std::vector<double> f(n);
    std::vector<Vec3> M(n);
    for (std::size_t i = 0; i < n; ++i) {
      f[i] = a.at(i, 0);
      M[i] = Vec3(a.at(i, 1), a.at(i, 2), a.at(i, 3));
    }
    sim_->input_override().set(
        mode == "add" ? InputOverride::Mode::add : InputOverride::Mode::replace, f, M);
  }

 private:
  std::shared_ptr<Simulator> sim_;
};

py::list fields_list(const ScenarioDocument& doc, const std::string& path) {
  py::list out;
  for (const FieldDoc& f : doc.fields(path)) {
    py::dict d;
    d["key"] = f.key;
    d["doc"] = f.doc;
    d["unit"] = f.unit;
    d["required"] = f.required;
    d["kind"] = f.kind;
    out.append(d);
  }
  return out;
}

}  // namespace

// The Simulator behind a multilift._multilift.Simulator, shared (env_bindings.cpp).
std::shared_ptr<Simulator> shared_simulator(py::handle core_simulator) {
  return core_simulator.cast<PySimulator&>().shared();
}

void bind_sweep(py::module_& m);      // sweep_bindings.cpp
void bind_env(py::module_& m);        // env_bindings.cpp
void bind_reference(py::module_& m);  // reference_bindings.cpp
void bind_qp(py::module_& m);         // qp_bindings.cpp

PYBIND11_MODULE(_multilift, m) {
  m.doc() = "The multilift C++ core; use it through the multilift package (docs/python.md).";
  m.attr("version") = version;

  static py::exception<ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  static py::exception<StepFailure> simulation_error(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      py::object err = py::handle(scenario_error.ptr())(e.what());
      err.attr("file") = e.file();
      err.attr("line") = e.line();
      err.attr("key") = e.key();
      err.attr("message") = e.message();
      // Every rejected key of the file (docs/scenarios.md, "All errors at once").
      py::list all;
      for (const ScenarioError& one : e.errors()) {
        py::dict d;
        d["file"] = one.file();
        d["line"] = one.line();
        d["key"] = one.key();
        d["message"] = one.message();
        all.append(d);
      }
      err.attr("errors") = all;
      err.attr("count") = e.count();
      PyErr_SetObject(scenario_error.ptr(), err.ptr());
    } catch (const StepFailure& e) {
      simulation_error(e.what());
    }
  });

  py::class_<Scenario>(m, "CompiledScenario", "A validated scenario (multilift::Scenario).")
      .def("json", [](const Scenario& s) { return scenario_json(s); })
      .def_property_readonly("n", [](const Scenario& s) { return s.vehicles.size(); })
      .def_property_readonly("name", [](const Scenario& s) { return s.name; })
      .def_property_readonly("source", [](const Scenario& s) { return s.source; })
      .def_property_readonly("duration", [](const Scenario& s) { return s.duration; })
      .def_property_readonly("step", [](const Scenario& s) { return s.integrator.step; })
      .def_property_readonly("log_stride", [](const Scenario& s) { return log_stride(s); })
      .def_property_readonly(
          "steps", [](const Scenario& s) { return step_count(s.duration, s.integrator.step); });

  py::class_<ScenarioDocument>(m, "Document",
                               "A scenario being edited (multilift::ScenarioDocument).")
      .def(py::init<const std::string&, const std::string&, const std::vector<std::string>&>(),
           py::arg("text"), py::arg("source"), py::arg("overrides") = std::vector<std::string>{})
      .def_static("from_file", &ScenarioDocument::from_file, py::arg("path"),
                  py::arg("overrides") = std::vector<std::string>{})
      .def("copy", &ScenarioDocument::copy)
      .def("set", &ScenarioDocument::set, py::arg("path"), py::arg("json"),
           py::arg("origin") = "set in Python")
      .def("set_override", &ScenarioDocument::set_override, py::arg("assignment"))
      .def("resolve", [](ScenarioDocument& d) { return d.resolve(); })
      .def("json", &ScenarioDocument::json)
      .def("fields", &fields_list, py::arg("path"))
      .def_property_readonly("pending", &ScenarioDocument::pending)
      .def_property_readonly("edits", &ScenarioDocument::edits)
      .def_property_readonly("source", &ScenarioDocument::source);

  Claim::bind(m);
  bind_sweep(m);
  bind_env(m);
  bind_reference(m);
  bind_qp(m);
  m.def("schema", &scenario_schema);
  m.def("keys_markdown", &scenario_keys_markdown);
  m.def("integrator_names", &integrator_names);
  m.def("log_channels", &log_channels);
  m.def("header_schema", &header_schema, py::arg("header"));
  m.def("run", &run, py::arg("scenario"), py::arg("out_dir") = py::none(),
        py::arg("reference") = py::none());
  m.def("run_many", &run_many, py::arg("scenarios"), py::arg("out_dirs"), py::arg("jobs"));

  py::class_<Model>(m, "Model", "Physical parameters of a scenario (multilift::Model).")
      .def(py::init([](const Scenario& s) { return make_model(s); }))
      .def_property_readonly("n", &Model::n)
      .def_property_readonly("m_y", &Model::m_y)
      .def_property_readonly("g", &Model::g)
      .def_property_readonly("total_mass", &Model::total_mass)
      .def_property_readonly(
          "m",
          [](const Model& mo) { return stack1(mo.n(), [&](std::size_t i) { return mo.m(i); }); })
      .def_property_readonly(
          "l",
          [](const Model& mo) { return stack1(mo.n(), [&](std::size_t i) { return mo.l(i); }); })
      .def_property_readonly(
          "J",
          [](const Model& mo) { return stack33(mo.n(), [&](std::size_t i) { return mo.J(i); }); })
      .def(
          "dynamics",
          [](const Model& mo, const py::dict& state, const py::dict& inputs) {
            State x(mo.n());
            update_state(x, state);
            const auto [u, F] = inputs_from(inputs, mo.n());
            return accelerations_dict(mo, x, u, F);
          },
          py::arg("state"), py::arg("inputs"));

  m.def("initial_state", [](const Scenario& s) { return state_dict(initial_state(s)); });

  py::class_<Controller>(m, "Controller")
      .def(py::init<const Scenario&>())
      .def_property_readonly("type", &Controller::type)
      .def_property_readonly("n", &Controller::n)
      .def("compute", &Controller::compute, py::arg("state"), py::arg("t"))
      .def("details", &Controller::details, py::arg("state"), py::arg("t"));

  py::class_<PySimulator>(m, "Simulator")
      .def(py::init<const Scenario&, py::object>(), py::arg("scenario"),
           py::arg("reference") = py::none())
      .def("reset", &PySimulator::reset)
      .def("step", &PySimulator::step, py::arg("count") = 1)
      .def("sample", &PySimulator::sample)
      .def_property_readonly("state", &PySimulator::state)
      .def("set_state", &PySimulator::set_state)
      .def_property_readonly("time", &PySimulator::time)
      .def_property_readonly("steps", &PySimulator::steps)
      .def_property_readonly("outcome", &PySimulator::outcome)
      .def_property_readonly("scenario_steps", &PySimulator::scenario_steps)
      .def_property_readonly("n", &PySimulator::n)
      .def("reference", &PySimulator::reference)
      .def("claim", &PySimulator::claim)
      .def("set_external_force", &PySimulator::set_external_force, py::arg("load") = py::none(),
           py::arg("vehicles") = py::none())
      .def("set_inputs", &PySimulator::set_inputs, py::arg("action"), py::arg("mode"));
}

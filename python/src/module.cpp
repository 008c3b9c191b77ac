// multilift._multilift: the C++ core for Python (see docs/python.md). Everything physical
// (loader, model, controllers, integrators, the run loop) is the library's; this file only
// converts between numpy arrays and the library's types, and collects samples into
// arrays. The Python package python/multilift wraps it in the documented API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/model/model.hpp"
#include "multilift/sim/scenario_inputs.hpp"
#include "multilift/sim/simulation.hpp"
#include "multilift/version.hpp"

namespace py = pybind11;
using namespace multilift;

namespace {

// A step of the Simulator that could not be taken: a control singularity or a state
// that stopped being finite. Raised as multilift.SimulationError (a RuntimeError).
class StepFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// ---- numpy <-> Eigen ---------------------------------------------------------------

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

Array as_array(py::handle h, std::vector<py::ssize_t> shape, const std::string& what) {
  Array a = Array::ensure(h);
  if (!a) throw py::value_error(what + ": expected an array of numbers");
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(k) == shape[k];
  if (!ok) {
    std::string want = "(";
    for (std::size_t k = 0; k < shape.size(); ++k)
      want += (k ? ", " : "") + std::to_string(shape[k]);
    want += shape.size() == 1 ? ",)" : ")";
    throw py::value_error(what + ": expected shape " + want + ", got " + shape_text(a));
  }
  return a;
}

Vec3 vec3(py::handle h, const std::string& what) {
  const Array a = as_array(h, {3}, what);
  return Vec3(a.at(0), a.at(1), a.at(2));
}

Array new_array(std::vector<py::ssize_t> shape) {
  Array a(shape);
  std::fill(a.mutable_data(), a.mutable_data() + a.size(), 0.0);
  return a;
}

Array to_array(const Vec3& v) {
  Array a({3});
  std::copy(v.data(), v.data() + 3, a.mutable_data());
  return a;
}

// Per vehicle vectors -> (n, 3).
template <class F>
Array stack3(std::size_t n, F get) {
  Array a = new_array({static_cast<py::ssize_t>(n), 3});
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = get(i);
    for (int k = 0; k < 3; ++k) *p++ = v[k];
  }
  return a;
}

// Per vehicle matrices -> (n, 3, 3), row-major.
template <class F>
Array stack33(std::size_t n, F get) {
  Array a = new_array({static_cast<py::ssize_t>(n), 3, 3});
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
  Array a = new_array({static_cast<py::ssize_t>(n)});
  for (std::size_t i = 0; i < n; ++i) a.mutable_data()[i] = get(i);
  return a;
}

// ---- states and inputs as dicts --------------------------------------------------------

py::dict state_dict(const State& x) {
  const std::size_t n = x.n();
  py::dict d;
  d["y"] = to_array(x.y);
  d["y_dot"] = to_array(x.y_dot);
  d["q"] = stack3(n, [&](std::size_t i) { return x.vehicles[i].q; });
  d["omega"] = stack3(n, [&](std::size_t i) { return x.vehicles[i].omega; });
  d["R"] = stack33(n, [&](std::size_t i) { return x.vehicles[i].R; });
  d["Omega"] = stack3(n, [&](std::size_t i) { return x.vehicles[i].Omega; });
  return d;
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

// Overwrites the entries of `x` given in `d` (y, y_dot, q, omega, R, Omega).
void update_state(State& x, const py::dict& d) {
  check_keys(d, {"y", "y_dot", "q", "omega", "R", "Omega"}, "state");
  const auto n = static_cast<py::ssize_t>(x.n());
  if (d.contains("y")) x.y = vec3(d["y"], "state['y']");
  if (d.contains("y_dot")) x.y_dot = vec3(d["y_dot"], "state['y_dot']");
  const auto per_vehicle = [&](const char* key, auto set) {
    if (!d.contains(key)) return;
    const Array a = as_array(d[key], {n, 3}, std::string("state['") + key + "']");
    for (py::ssize_t i = 0; i < n; ++i)
      set(x.vehicles[i], Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2)));
  };
  per_vehicle("q", [](VehicleState& v, const Vec3& q) { v.q = q; });
  per_vehicle("omega", [](VehicleState& v, const Vec3& w) { v.omega = w; });
  per_vehicle("Omega", [](VehicleState& v, const Vec3& w) { v.Omega = w; });
  if (d.contains("R")) {
    const Array a = as_array(d["R"], {n, 3, 3}, "state['R']");
    for (py::ssize_t i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) x.vehicles[i].R(r, c) = a.at(i, r, c);
  }
}

// Inputs from {f, M, u, F_ext_load, F_ext}; missing entries are zero. Giving u (n, 3)
// selects the simplified model: u_i is the thrust force itself.
Inputs inputs_from(const py::dict& d, std::size_t n_) {
  check_keys(d, {"f", "M", "u", "F_ext_load", "F_ext"}, "inputs");
  const auto n = static_cast<py::ssize_t>(n_);
  Inputs u(n_);
  if (d.contains("F_ext_load")) u.F_ext_load = vec3(d["F_ext_load"], "inputs['F_ext_load']");
  if (d.contains("f")) {
    const Array a = as_array(d["f"], {n}, "inputs['f']");
    for (py::ssize_t i = 0; i < n; ++i) u.vehicles[i].f = a.at(i);
  }
  const auto per_vehicle = [&](const char* key, auto set) {
    if (!d.contains(key) || d[key].is_none()) return;
    const Array a = as_array(d[key], {n, 3}, std::string("inputs['") + key + "']");
    for (py::ssize_t i = 0; i < n; ++i)
      set(u.vehicles[i], Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2)));
  };
  per_vehicle("M", [](VehicleInput& v, const Vec3& m) { v.M = m; });
  per_vehicle("F_ext", [](VehicleInput& v, const Vec3& f) { v.F_ext = f; });
  per_vehicle("u", [](VehicleInput& v, const Vec3& t) {
    v.thrust_is_vector = true;
    v.u = t;
    v.f = t.norm();
  });
  return u;
}

// ---- scenarios ---------------------------------------------------------------------------

Scenario parse(const std::string& text, const std::string& source,
               const std::vector<std::string>& overrides) {
  return parse_scenario(text, source, overrides);
}

// The Model, and the inputs of the run, as the CLI builds them; errors become ValueError
// prefixed with the scenario's source, as the CLI prints them.
std::unique_ptr<Model> make_model(const Scenario& s) {
  try {
    return std::make_unique<Model>(model_parameters(s));
  } catch (const std::exception& e) {
    throw py::value_error(s.source + ": " + e.what());
  }
}

std::unique_ptr<ScenarioInputs> make_inputs(const Scenario& s, const Model& model) {
  try {
    return make_input_source(s, model);
  } catch (const std::exception& e) {
    throw py::value_error(s.source + ": " + e.what());
  }
}

// log.every in steps, as the CLI rounds it (the CLI also warns when it is not whole).
std::size_t log_stride(const Scenario& s) {
  return static_cast<std::size_t>(std::max(1.0, std::round(s.log.every / s.integrator.step)));
}

// ---- runs -----------------------------------------------------------------------------------

// Collects every sample as one row of the CSV's columns (CsvWriter::column_names and the
// channel names, same values in the same order), optionally passing it on to a CsvWriter.
class RowSink final : public SampleSink {
 public:
  RowSink(const Model& model, std::size_t extra, std::size_t rows_expected, SampleSink* next)
      : model_(model), width_(CsvWriter::column_count(model.n()) + extra), next_(next) {
    data_.reserve(rows_expected * width_);
  }
  void write(const Sample& s) override {
    const std::size_t start = data_.size();
    data_.resize(start + width_);
    CsvWriter::pack_row(s, model_, data_.data() + start);
    if (next_) next_->write(s);
  }
  std::size_t width() const { return width_; }
  std::size_t rows() const { return data_.size() / width_; }
  std::vector<double>& data() { return data_; }

 private:
  const Model& model_;
  std::size_t width_;
  SampleSink* next_;
  std::vector<double> data_;
};

// The figures the CLI records in summary.json: energy, tension range and, for a
// controller, peak and final value of each error column (e_*, psi*).
Figures summary_figures(const std::vector<std::string>& names, const std::vector<double>& data) {
  const std::size_t w = names.size(), rows = w ? data.size() / w : 0;
  if (rows == 0) return {};
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t energy = col("energy");
  double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
  for (std::size_t k = 0; k < w; ++k) {
    if (names[k].rfind("tension", 0) != 0) continue;
    for (std::size_t r = 0; r < rows; ++r) {
      t_min = std::min(t_min, data[r * w + k]);
      t_max = std::max(t_max, data[r * w + k]);
    }
  }
  Figures f = {{"energy_initial", data[energy]},
               {"energy_final", data[(rows - 1) * w + energy]},
               {"tension_min", t_min},
               {"tension_max", t_max}};
  for (std::size_t k = col("x1_x"); k < w; ++k) {
    const std::string& c = names[k];
    if (c.rfind("e_", 0) != 0 && c.rfind("psi", 0) != 0) continue;
    double peak = 0.0;
    for (std::size_t r = 0; r < rows; ++r) peak = std::max(peak, data[r * w + k]);
    f.emplace_back("peak_" + c, peak);
    f.emplace_back("final_" + c, data[(rows - 1) * w + k]);
  }
  return f;
}

// Runs the scenario exactly as `multilift run` does; with `out_dir`, also writes its
// trajectory.csv and summary.json (the CLI's writers). Returns the rows and the outcome.
py::dict run(const Scenario& s, std::optional<std::string> out_dir) {
  const std::unique_ptr<Model> model = make_model(s);
  const std::unique_ptr<ScenarioInputs> inputs = make_inputs(s, *model);
  SimulationConfig config;
  config.duration = s.duration;
  config.step = s.integrator.step;
  config.log_stride = log_stride(s);
  config.method = s.integrator.method;

  Channels* channels = inputs->channels();
  std::vector<std::string> names = CsvWriter::column_names(model->n());
  const std::vector<std::string> extra = channels ? channels->names() : std::vector<std::string>{};
  names.insert(names.end(), extra.begin(), extra.end());

  std::unique_ptr<CsvWriter> csv;
  std::string summary_path;
  if (out_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*out_dir, ec);
    if (ec)
      throw std::runtime_error("cannot create the output folder " + *out_dir + ": " + ec.message());
    csv = std::make_unique<CsvWriter>((std::filesystem::path(*out_dir) / "trajectory.csv").string(),
                                      *model, extra);
    summary_path = (std::filesystem::path(*out_dir) / "summary.json").string();
  }
  const std::size_t expected = step_count(s.duration, s.integrator.step) / config.log_stride + 2;
  RowSink sink(*model, extra.size(), expected, csv.get());

  SimulationOutcome outcome;
  {
    py::gil_scoped_release release;
    try {
      outcome = simulate(*model, initial_state(s), *inputs, *inputs->reference(), config, sink,
                         nullptr, channels);
    } catch (const std::exception& e) {
      outcome.ok = false;
      outcome.error = e.what();
    }
  }
  const Figures figures = summary_figures(names, sink.data());
  const std::string summary = summary_json(s, outcome, figures);
  if (csv) {
    py::gil_scoped_release release;
    csv->close();
    write_text_file(summary_path, summary);
  }

  const std::size_t rows = sink.rows(), width = sink.width();
  Array data({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(width)});
  std::copy(sink.data().begin(), sink.data().end(), data.mutable_data());
  py::dict r;
  r["columns"] = names;
  r["data"] = data;
  r["ok"] = outcome.ok;
  r["error"] = outcome.error;
  r["steps"] = outcome.steps;
  r["t_final"] = outcome.t_final;
  r["wall_seconds"] = outcome.wall_seconds;
  r["final_state"] = state_dict(outcome.final_state);
  r["summary_json"] = summary;
  py::list fig;
  for (const auto& [name, value] : figures) fig.append(py::make_tuple(name, value));
  r["figures"] = fig;
  return r;
}

// ---- dynamics and controller alone ------------------------------------------------------------

py::dict accelerations_dict(const Model& model, const State& x, const Inputs& u) {
  const std::size_t n = model.n();
  Accelerations a(n);
  forward_dynamics(model, x, u, a);
  const Energy E = energy(model, x);
  py::dict d;
  d["y_ddot"] = to_array(a.y_ddot);
  d["omega_dot"] = stack3(n, [&](std::size_t i) { return a.omega_dot[i]; });
  d["Omega_dot"] = stack3(n, [&](std::size_t i) { return a.Omega_dot[i]; });
  d["tension"] = stack1(n, [&](std::size_t i) { return a.tension[i]; });
  d["kinetic"] = E.kinetic;
  d["potential"] = E.potential;
  d["energy"] = E.total();
  d["power"] = input_power(model, x, u);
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
    return full ? rotation_angle_between(x.vehicles[i].R, v[i].R_c) * 180.0 / std::numbers::pi
                : 0.0;
  });
  return d;
}

// The scenario's control law by itself: (t, state) -> inputs, with no loop around it.
class Controller {
 public:
  explicit Controller(const Scenario& s) : s_(s), model_(make_model(s)) {
    if (s.controller.type == "open-loop") {
      open_loop_ = true;
    } else {
      try {
        controller_ = std::make_unique<GeometricController>(*model_, s.controller.geometric,
                                                            make_reference(s));
      } catch (const std::exception& e) {
        throw py::value_error(s.source + ": " + e.what());
      }
    }
  }
  std::string type() const { return s_.controller.type; }
  std::size_t n() const { return model_->n(); }

  State state_of(const py::dict& d) const {
    State x = initial_state(s_);
    update_state(x, d);
    return x;
  }

  // (f (n,), M (n, 3)); ControlSingularity -> SimulationError.
  py::tuple compute(const py::dict& state, double t) {
    const State x = state_of(state);
    const std::size_t n = model_->n();
    if (open_loop_) {
      const OpenLoopSpec& ol = s_.controller.open_loop;
      return py::make_tuple(
          stack1(n, [&](std::size_t i) { return i < ol.thrust.size() ? ol.thrust[i] : 0.0; }),
          stack3(n, [&](std::size_t i) {
            return i < ol.moment.size() ? ol.moment[i] : Vec3(Vec3::Zero());
          }));
    }
    evaluate(t, x);
    return py::make_tuple(stack1(n, [&](std::size_t i) { return out_.vehicles[i].f; }),
                          stack3(n, [&](std::size_t i) { return out_.vehicles[i].M; }));
  }

  py::dict details(const py::dict& state, double t) {
    if (open_loop_) throw py::value_error("controller.type is open-loop: there is no feedback law");
    const State x = state_of(state);
    evaluate(t, x);
    return control_dict(out_, x, controller_->config().model == AttitudeModel::full);
  }

 private:
  void evaluate(double t, const State& x) {
    try {
      controller_->compute(t, x, out_);
    } catch (const std::exception& e) {
      std::ostringstream os;
      os.precision(6);
      os << e.what() << " at t = " << t << " s";
      throw StepFailure(os.str());
    }
  }

  Scenario s_;
  std::unique_ptr<Model> model_;
  bool open_loop_ = false;
  std::unique_ptr<GeometricController> controller_;
  ControlOutput out_;
};

// ---- the stepping simulator -----------------------------------------------------------------

// The scenario's inputs, then what Python adds: forces on the load and vehicles, and a
// per-vehicle correction to (or replacement of) the thrust f_i and moment M_i.
class PythonInputs final : public InputSource {
  InputSource& inner_;
  const Scenario& s_;

 public:
  enum class Mode { none, add, replace };
  PythonInputs(InputSource& inner, const Scenario& s)
      : inner_(inner),
        s_(s),
        F_vehicle(s.vehicles.size(), Vec3::Zero()),
        f(s.vehicles.size(), 0.0),
        M(s.vehicles.size(), Vec3::Zero()) {}
  void evaluate(double t, const State& x, Inputs& u) override {
    if (mode == Mode::replace) {
      // The scenario's law is not evaluated; its constant external forces still act.
      u.F_ext_load = s_.payload.external_force;
      for (std::size_t i = 0; i < f.size(); ++i) {
        VehicleInput& v = u.vehicles[i];
        v.thrust_is_vector = false;
        v.f = f[i];
        v.M = M[i];
        v.F_ext = s_.vehicles[i].external_force;
      }
    } else {
      inner_.evaluate(t, x, u);
    }
    if (mode == Mode::add) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        VehicleInput& v = u.vehicles[i];
        if (v.thrust_is_vector) {
          const double norm = v.u.norm();
          const Vec3 axis = norm > 0.0 ? Vec3(v.u / norm) : Vec3(-x.vehicles[i].R.col(2));
          v.u += f[i] * axis;
          v.f = v.u.norm();
        } else {
          v.f += f[i];
        }
        v.M += M[i];
      }
    }
    u.F_ext_load += F_load;
    for (std::size_t i = 0; i < F_vehicle.size(); ++i) u.vehicles[i].F_ext += F_vehicle[i];
  }

  Mode mode = Mode::none;
  Vec3 F_load = Vec3::Zero();
  std::vector<Vec3> F_vehicle;
  std::vector<double> f;
  std::vector<Vec3> M;
};

class Simulator {
 public:
  explicit Simulator(const Scenario& s) : s_(s), model_(make_model(s)) {
    integrator_ = make_integrator(s.integrator.method, *model_);
    N_ = step_count(s.duration, s.integrator.step);
    reset();
  }

  // Back to the scenario's initial state at t = 0, with fresh inputs (a held controller
  // sample is dropped); the external force and the input override are kept.
  void reset() {
    inputs_ = make_inputs(s_, *model_);
    auto old = std::move(python_);
    python_ = std::make_unique<PythonInputs>(*inputs_, s_);
    if (old) {
      python_->mode = old->mode;
      python_->F_load = old->F_load;
      python_->F_vehicle = old->F_vehicle;
      python_->f = old->f;
      python_->M = old->M;
    }
    x_ = initial_state(s_);
    k_ = 0;
  }

  // Time of step boundary k: k h, except that step N (the last of the scenario's run)
  // ends exactly at the duration, as in simulate(); beyond it, steps of h go on.
  double time_at(std::size_t k) const {
    const double h = s_.integrator.step;
    if (k < N_) return static_cast<double>(k) * h;
    return s_.duration + static_cast<double>(k - N_) * h;
  }

  void step(std::size_t count) {
    py::gil_scoped_release release;
    for (std::size_t j = 0; j < count; ++j) {
      const double t = time_at(k_), t_next = time_at(k_ + 1);
      const State x_prev = x_;
      try {
        integrator_->step(t, t_next - t, x_, *python_);
      } catch (const std::exception& e) {
        x_ = x_prev;
        throw StepFailure(at_time(e.what(), t));
      }
      double sum = x_.y.sum() + x_.y_dot.sum();
      for (const VehicleState& v : x_.vehicles)
        sum += v.q.sum() + v.omega.sum() + v.R.sum() + v.Omega.sum();
      if (!std::isfinite(sum)) {
        x_ = x_prev;
        throw StepFailure(at_time("the state became non-finite in the step starting", t));
      }
      ++k_;
    }
  }

  // What the run would log at the current time: inputs, tensions, energy, y_d and, for a
  // controller, its error channels (name -> value).
  py::dict sample() {
    const std::size_t n = model_->n();
    const double t = time();
    Inputs u(n);
    try {
      python_->evaluate(t, x_, u);
    } catch (const std::exception& e) {
      throw StepFailure(at_time(e.what(), t));
    }
    py::dict d = accelerations_dict(*model_, x_, u);
    d["t"] = t;
    d["y_d"] = to_array(inputs_->reference()->position(t));
    d["f"] = stack1(n, [&](std::size_t i) { return u.vehicles[i].f; });
    d["M"] = stack3(n, [&](std::size_t i) { return u.vehicles[i].M; });
    d["kinetic_internal"] = internal_kinetic_energy(*model_, x_);
    py::dict channels;
    if (Channels* c = inputs_->channels()) {
      std::vector<double> values(c->names().size());
      try {
        c->evaluate(t, x_, values.data());
      } catch (const std::exception& e) {
        throw StepFailure(at_time(e.what(), t));
      }
      for (std::size_t k = 0; k < values.size(); ++k) channels[py::str(c->names()[k])] = values[k];
    }
    d["channels"] = channels;
    return d;
  }

  py::dict state() const { return state_dict(x_); }
  void set_state(const py::dict& d) { update_state(x_, d); }
  double time() const { return time_at(k_); }
  std::size_t steps() const { return k_; }
  std::size_t n() const { return model_->n(); }
  std::size_t scenario_steps() const { return N_; }
  Vec3 reference(double t) const { return inputs_->reference()->position(t); }

  void set_external_force(py::object load, py::object vehicles) {
    const std::size_t n = model_->n();
    python_->F_load = load.is_none() ? Vec3(Vec3::Zero()) : vec3(load, "load");
    if (vehicles.is_none()) {
      std::fill(python_->F_vehicle.begin(), python_->F_vehicle.end(), Vec3::Zero());
    } else {
      const Array a = as_array(vehicles, {static_cast<py::ssize_t>(n), 3}, "vehicles");
      for (std::size_t i = 0; i < n; ++i)
        python_->F_vehicle[i] = Vec3(a.at(i, 0), a.at(i, 1), a.at(i, 2));
    }
  }

  void set_inputs(py::object action, const std::string& mode) {
    const std::size_t n = model_->n();
    if (mode == "none" || action.is_none()) {
      python_->mode = PythonInputs::Mode::none;
      return;
    }
    if (mode != "add" && mode != "replace")
      throw py::value_error("mode: expected 'add', 'replace' or 'none', got '" + mode + "'");
    const Array a = as_array(action, {static_cast<py::ssize_t>(n), 4}, "action");
    for (std::size_t i = 0; i < n; ++i) {
      python_->f[i] = a.at(i, 0);
      python_->M[i] = Vec3(a.at(i, 1), a.at(i, 2), a.at(i, 3));
    }
    python_->mode = mode == "add" ? PythonInputs::Mode::add : PythonInputs::Mode::replace;
  }

 private:
  static std::string at_time(const std::string& what, double t) {
    std::ostringstream os;
    os.precision(6);
    os << what << " at t = " << t << " s";
    return os.str();
  }

  Scenario s_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<ScenarioInputs> inputs_;
  std::unique_ptr<PythonInputs> python_;
  State x_;
  std::size_t k_ = 0, N_ = 0;
};

}  // namespace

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
      PyErr_SetObject(scenario_error.ptr(), err.ptr());
    } catch (const StepFailure& e) {
      simulation_error(e.what());
    }
  });

  py::class_<Scenario>(m, "CompiledScenario", "A validated scenario (multilift::Scenario).")
      .def_static("parse", &parse, py::arg("text"), py::arg("source"),
                  py::arg("overrides") = std::vector<std::string>{})
      .def("json", [](const Scenario& s) { return scenario_json(s); })
      .def_property_readonly("n", [](const Scenario& s) { return s.vehicles.size(); })
      .def_property_readonly("name", [](const Scenario& s) { return s.name; })
      .def_property_readonly("source", [](const Scenario& s) { return s.source; })
      .def_property_readonly("duration", [](const Scenario& s) { return s.duration; })
      .def_property_readonly("step", [](const Scenario& s) { return s.integrator.step; })
      .def_property_readonly("log_stride", &log_stride)
      .def_property_readonly(
          "steps", [](const Scenario& s) { return step_count(s.duration, s.integrator.step); });

  m.def("load_file", &load_scenario_file, py::arg("path"),
        py::arg("overrides") = std::vector<std::string>{});
  m.def("column_names", &CsvWriter::column_names, py::arg("n"));
  m.def("integrator_names", &integrator_names);
  m.def("run", &run, py::arg("scenario"), py::arg("out_dir") = py::none());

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
            return accelerations_dict(mo, x, inputs_from(inputs, mo.n()));
          },
          py::arg("state"), py::arg("inputs"));

  m.def("initial_state", [](const Scenario& s) { return state_dict(initial_state(s)); });

  py::class_<Controller>(m, "Controller")
      .def(py::init<const Scenario&>())
      .def_property_readonly("type", &Controller::type)
      .def_property_readonly("n", &Controller::n)
      .def("compute", &Controller::compute, py::arg("state"), py::arg("t"))
      .def("details", &Controller::details, py::arg("state"), py::arg("t"));

  py::class_<Simulator>(m, "Simulator")
      .def(py::init<const Scenario&>())
      .def("reset", &Simulator::reset)
      .def("step", &Simulator::step, py::arg("count") = 1)
      .def("sample", &Simulator::sample)
      .def_property_readonly("state", &Simulator::state)
      .def("set_state", &Simulator::set_state)
      .def_property_readonly("time", &Simulator::time)
      .def_property_readonly("steps", &Simulator::steps)
      .def_property_readonly("scenario_steps", &Simulator::scenario_steps)
      .def_property_readonly("n", &Simulator::n)
      .def("reference", [](const Simulator& s, double t) { return to_array(s.reference(t)); })
      .def("set_external_force", &Simulator::set_external_force, py::arg("load") = py::none(),
           py::arg("vehicles") = py::none())
      .def("set_inputs", &Simulator::set_inputs, py::arg("action"), py::arg("mode"));
}

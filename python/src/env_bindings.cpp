// multilift._multilift's EnvBatch: the C++ side of multilift.Env and multilift.VectorEnv
// (python/multilift/env.py, vector_env.py; docs/python.md). The batch steps every
// environment in one call, on its own threads, without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "claim.hpp"
#include "multilift/sim/env_batch.hpp"
#include "signal_poll.hpp"

namespace py = pybind11;
using namespace multilift;

// The Simulator of a multilift._multilift.Simulator (module.cpp).
std::shared_ptr<Simulator> shared_simulator(py::handle core_simulator);

namespace {

using Doubles = py::array_t<double, py::array::c_style>;
using Flags = py::array_t<bool, py::array::c_style>;

template <typename A>
A& checked(A& a, const std::vector<py::ssize_t>& shape, const char* what) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(k) == shape[k];
  if (!ok) throw py::value_error(std::string("EnvBatch.step: ") + what + " has the wrong shape");
  return a;
}

Vec3 vec3_of(const py::handle& h, const char* what) {
  const auto v = h.cast<std::vector<double>>();
  if (v.size() != 3) throw py::value_error(std::string(what) + ": expected 3 numbers");
  return Vec3(v[0], v[1], v[2]);
}

EnvTask task_of(const py::dict& d) {
  EnvTask task;
  task.observation.clear();
  for (const py::handle& name : d["observation"]) {
    try {
      task.observation.push_back(observation_part(name.cast<std::string>()));
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }
  task.substeps = d["substeps"].cast<std::size_t>();
  const auto mode = d["mode"].cast<std::string>();
  task.mode = mode == "replace" ? InputOverride::Mode::replace : InputOverride::Mode::add;
  task.weight_e_y = d["weight_e_y"].cast<double>();
  task.weight_e_ydot = d["weight_e_ydot"].cast<double>();
  task.weight_effort = d["weight_effort"].cast<double>();
  task.box_low = vec3_of(d["box_low"], "bounds");
  task.box_high = vec3_of(d["box_high"], "bounds");
  task.max_compression = d["max_compression"].cast<double>();
  return task;
}

// Every call that reads or changes the environments claims the batch and its
// simulators first (EnvBatch::Claim), the GIL held, as PySimulator's calls do: another
// thread's call meanwhile (of the batch or of one of its simulators) gets RuntimeError.
class PyEnvBatch {
 public:
  PyEnvBatch(const py::list& simulators, const std::vector<Scenario>& scenarios,
             const py::dict& task, unsigned threads) {
    std::vector<std::shared_ptr<Simulator>> sims;
    for (const py::handle& h : simulators) sims.push_back(shared_simulator(h));
    try {
      batch_ = std::make_unique<EnvBatch>(std::move(sims), scenarios, task_of(task), threads);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }

  std::size_t size() const { return batch_->size(); }
  std::size_t observation_size() const { return batch_->observation_size(); }
  std::size_t action_size() const { return batch_->action_size(); }
  unsigned threads() const { return batch_->threads(); }

  // Environment i's observation now into row i of obs; its |e_y| as info says it.
  bool observe(std::size_t i, Doubles obs) {
    index(i);
    checked(obs, {static_cast<py::ssize_t>(size()), static_cast<py::ssize_t>(observation_size())},
            "obs");
    return batch_->observe(i, obs.mutable_data() + i * observation_size());
  }

  void step(py::object actions, py::object active, Doubles obs, Doubles reward, Flags terminated,
            Flags truncated) {
    const auto N = static_cast<py::ssize_t>(size());
    checked(obs, {N, static_cast<py::ssize_t>(observation_size())}, "obs");
    checked(reward, {N}, "reward");
    checked(terminated, {N}, "terminated");
    checked(truncated, {N}, "truncated");
    Doubles a;
    if (!actions.is_none()) {
      a = actions.cast<Doubles>();
      checked(a, {N, static_cast<py::ssize_t>(action_size())}, "actions");
    }
    Flags mask;
    if (!active.is_none()) {
      mask = active.cast<Flags>();
      checked(mask, {N}, "active");
    }
    const EnvBatch::Claim use(*batch_);  // with the GIL: no other thread's call is inside
    multilift_python::SignalPoll poll;
    {
      py::gil_scoped_release release;
      batch_->step(actions.is_none() ? nullptr : a.data(),
                   active.is_none() ? nullptr : reinterpret_cast<const unsigned char*>(mask.data()),
                   obs.mutable_data(), reward.mutable_data(),
                   reinterpret_cast<unsigned char*>(terminated.mutable_data()),
                   reinterpret_cast<unsigned char*>(truncated.mutable_data()),
                   [&poll] { return poll(); });
    }
    if (poll.raised()) throw py::error_already_set();
  }

  std::string error(std::size_t i) const {
    index(i);
    const EnvBatch::Claim use(*batch_, i);
    return batch_->error(i);
  }
  double error_time(std::size_t i) const {
    index(i);
    const EnvBatch::Claim use(*batch_, i);
    return batch_->error_time(i);
  }

  // (t, steps, |e_y|) of every environment.
  py::tuple clocks() const {
    const EnvBatch::Claim use(*batch_);
    Doubles t(static_cast<py::ssize_t>(size())), e_y(static_cast<py::ssize_t>(size()));
    py::array_t<std::int64_t> k(static_cast<py::ssize_t>(size()));
    for (std::size_t i = 0; i < size(); ++i) {
      t.mutable_data()[i] = batch_->simulator(i).time();
      k.mutable_data()[i] = static_cast<std::int64_t>(batch_->simulator(i).steps());
      e_y.mutable_data()[i] = batch_->load_error(i);
    }
    return py::make_tuple(t, k, e_y);
  }

 private:
  void index(std::size_t i) const {
    if (i >= size())
      throw py::index_error("environment " + std::to_string(i) + " of " + std::to_string(size()));
  }
  std::unique_ptr<EnvBatch> batch_;

 public:
  multilift_python::Claim claim() const {
    EnvBatch* b = batch_.get();  // kept alive by the claim's Python object (keep_alive)
    return multilift_python::Claim([b] { return std::shared_ptr<void>(new EnvBatch::Claim(*b)); });
  }
};

}  // namespace

void bind_env(py::module_& m) {
  py::class_<PyEnvBatch>(m, "EnvBatch", "Environments stepped together (multilift::EnvBatch).")
      .def(py::init<const py::list&, const std::vector<Scenario>&, const py::dict&, unsigned>(),
           py::arg("simulators"), py::arg("scenarios"), py::arg("task"), py::arg("threads"))
      .def_property_readonly("size", &PyEnvBatch::size)
      .def_property_readonly("observation_size", &PyEnvBatch::observation_size)
      .def_property_readonly("action_size", &PyEnvBatch::action_size)
      .def_property_readonly("threads", &PyEnvBatch::threads)
      .def("observe", &PyEnvBatch::observe, py::arg("i"), py::arg("obs"))
      .def("step", &PyEnvBatch::step, py::arg("actions"), py::arg("active"), py::arg("obs"),
           py::arg("reward"), py::arg("terminated"), py::arg("truncated"))
      .def("error", &PyEnvBatch::error, py::arg("i"))
      .def("error_time", &PyEnvBatch::error_time, py::arg("i"))
      .def("clocks", &PyEnvBatch::clocks)
      .def("claim", &PyEnvBatch::claim, py::keep_alive<0, 1>());
}

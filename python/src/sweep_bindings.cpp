// multilift._multilift's sweep classes: SweepPlan, CaseResult, SweepJournal, run_sweep
// (used by python/multilift/sweep.py; docs/sweeps.md).
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

#include "multilift/sim/worker_pool.hpp"
#include "multilift/sweep/sweep_runner.hpp"

namespace py = pybind11;
using namespace multilift;

namespace {

// Cases on `jobs` threads, in the order given; the GIL is released meanwhile.
std::vector<CaseResult> run_cases(const SweepPlan& plan, const std::vector<std::size_t>& cases,
                                  unsigned jobs) {
  for (std::size_t i : cases)
    if (i >= plan.size())
      throw py::index_error("case " + std::to_string(i) + " of a sweep of " +
                            std::to_string(plan.size()) + " cases");
  std::vector<CaseResult> out(cases.size());
  py::gil_scoped_release release;
  WorkerPool pool(pool_threads(jobs, cases.size()));
  pool.run(cases.size(), [&](std::size_t k) { out[k] = plan.run(cases[k]); });
  return out;
}

// run_sweep on a thread of its own while this one takes the GIL every 5 ms,
// so that Ctrl-C (KeyboardInterrupt) stops the cases running and keeps the journal.
py::dict sweep_into(const SweepPlan& plan, const std::string& output, unsigned jobs, bool restart,
                    bool write_cases, py::object progress) {
  std::atomic<bool> stop{false}, done{false};
  SweepOptions o;
  o.output = output;
  o.jobs = jobs;
  o.restart = restart;
  o.write_cases = write_cases;
  o.stop = &stop;
  std::mutex m;
  SweepProgress latest;
  bool fresh = false;
  o.progress = [&](const SweepProgress& p) {
    const std::lock_guard lock(m);
    latest = p;
    fresh = true;
  };
  SweepSummary s;
  std::exception_ptr error;
  bool interrupted = false;
  // What `progress` raised: the sweep is stopped as by Ctrl-C and the error raised once
  // the thread has ended (raised here, it would leave the thread running: terminate).
  std::optional<py::error_already_set> progress_error;
  {
    py::gil_scoped_release release;
    std::thread t([&] {
      try {
        s = run_sweep(plan, o);
      } catch (...) {
        error = std::current_exception();
      }
      done.store(true);
    });
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      py::gil_scoped_acquire acquire;
      if (!interrupted && PyErr_CheckSignals() != 0) {
        interrupted = true;
        stop.store(true);
        PyErr_Clear();
      }
      SweepProgress p;
      {
        const std::lock_guard lock(m);
        if (!fresh) continue;
        p = latest;
        fresh = false;
      }
      if (progress.is_none() || progress_error) continue;
      try {
        progress(p.done, p.total, p.failed, p.elapsed);
      } catch (py::error_already_set& e) {
        progress_error = std::move(e);
        stop.store(true);
      }
    }
    t.join();
  }
  if (progress_error) throw *progress_error;
  if (error) std::rethrow_exception(error);
  if (interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  py::dict d;
  d["total"] = s.total;
  d["finished"] = s.finished;
  d["resumed"] = s.resumed;
  d["ok"] = s.ok;
  d["complete"] = s.complete;
  d["jobs"] = s.jobs;
  d["wall_seconds"] = s.wall_seconds;
  return d;
}

}  // namespace

void bind_sweep(py::module_& m) {
  py::register_exception<SweepChanged>(m, "SweepChanged", PyExc_RuntimeError);

  py::class_<CaseResult>(m, "CaseResult", "What one case of a sweep gave: a row of cases.csv.")
      .def_readonly("index", &CaseResult::index)
      .def_readonly("seed", &CaseResult::seed)
      .def_readonly("cells", &CaseResult::cells)
      .def_readonly("status", &CaseResult::status)
      .def_readonly("message", &CaseResult::message)
      .def_readonly("outcome", &CaseResult::outcome)
      .def_readonly("outcome_t", &CaseResult::outcome_t)
      .def_readonly("metrics", &CaseResult::metrics)
      .def_readonly("wall", &CaseResult::wall)
      .def("row", &CaseResult::row)
      .def(py::pickle(
          [](const CaseResult& r) {
            return py::make_tuple(r.index, r.seed, r.cells, r.status, r.message, r.metrics, r.wall,
                                  r.outcome, r.outcome_t);
          },
          [](const py::tuple& t) {
            CaseResult r;
            r.index = t[0].cast<std::size_t>();
            r.seed = t[1].cast<std::uint64_t>();
            r.cells = t[2].cast<std::vector<std::string>>();
            r.status = t[3].cast<std::string>();
            r.message = t[4].cast<std::string>();
            r.metrics = t[5].cast<std::vector<double>>();
            r.wall = t[6].cast<double>();
            r.outcome = t[7].cast<std::string>();
            r.outcome_t = t[8].cast<double>();
            return r;
          }));

  py::class_<SweepPlan>(m, "SweepPlan", "The cases of a sweep file (multilift::SweepPlan).")
      .def_static("load", &SweepPlan::load, py::arg("path"))
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source) {
            return SweepPlan(parse_sweep(text, source));
          },
          py::arg("text"), py::arg("source"))
      .def_static("from_blob", &SweepPlan::from_blob, py::arg("blob"))
      .def_property_readonly("blob", &SweepPlan::blob)
      .def_property_readonly("name", [](const SweepPlan& p) { return p.spec().name; })
      .def_property_readonly("file", [](const SweepPlan& p) { return p.spec().file; })
      .def_property_readonly("hash", &SweepPlan::hash)
      .def_property_readonly("columns", &SweepPlan::columns)
      .def_property_readonly("header", &SweepPlan::header)
      .def_property_readonly("grid_points", &SweepPlan::grid_points)
      .def_property_readonly("samples", [](const SweepPlan& p) { return p.spec().samples; })
      .def_property_readonly("save",
                             [](const SweepPlan& p) {
                               return p.spec().save == SweepSpec::Save::none   ? "none"
                                      : p.spec().save == SweepSpec::Save::full ? "full"
                                                                               : "summary";
                             })
      .def("__len__", &SweepPlan::size)
      .def("case_seed", &SweepPlan::case_seed, py::arg("case"))
      .def("scenario_json", &SweepPlan::scenario_json, py::arg("case"))
      .def(
          "run_case",
          [](const SweepPlan& p, std::size_t i) {
            if (i >= p.size()) throw py::index_error("no case " + std::to_string(i));
            py::gil_scoped_release release;
            return p.run(i);
          },
          py::arg("case"))
      .def("run_cases", &run_cases, py::arg("cases"), py::arg("jobs") = 1);

  py::class_<SweepJournal>(m, "SweepJournal",
                           "DIR/journal.csv of a sweep (multilift::SweepJournal).")
      .def(py::init<const SweepPlan&, const std::string&, bool>(), py::arg("plan"),
           py::arg("output"), py::arg("restart") = false, py::keep_alive<1, 2>())
      .def("pending", &SweepJournal::pending)
      .def("finished_count", &SweepJournal::finished_count)
      .def_property_readonly("resumed", &SweepJournal::resumed)
      .def("append", &SweepJournal::append, py::arg("result"))
      .def("write_tables", &SweepJournal::write_tables, py::arg("jobs"), py::arg("wall_seconds"));

  m.def("run_sweep", &sweep_into, py::arg("plan"), py::arg("output"), py::arg("jobs") = 0,
        py::arg("restart") = false, py::arg("write_cases") = false,
        py::arg("progress") = py::none());
  m.def("default_jobs", &default_jobs);
}

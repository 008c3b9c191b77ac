// multilift._multilift's references: a scenario's reference evaluated from Python, and a
// reference written in Python driving a run (python/multilift/reference.py;
// docs/references.md).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "multilift/reference/reference_spec.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/sim/simulator.hpp"
#include "reference_bridge.hpp"

namespace py = pybind11;
using namespace multilift;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// y_d and its derivatives to `order` at t, (order + 1, 3).
Array evaluate(const Reference& r, double t, int order) {
  if (order < 0 || order > Reference::max_order)
    throw py::value_error("order must be 0.." + std::to_string(Reference::max_order) + ", got " +
                          std::to_string(order));
  Vec3 d[Reference::max_order + 1];
  r.evaluate(t, order, d);
  Array a({static_cast<py::ssize_t>(order + 1), py::ssize_t{3}});
  for (int k = 0; k <= order; ++k)
    for (int c = 0; c < 3; ++c) a.mutable_at(k, c) = d[k][c];
  return a;
}

// A Python object with evaluate(t, order) -> (order + 1, 3) as a Reference. Every call
// takes the GIL; a Python exception, a wrong shape or a non-finite entry becomes a
// std::runtime_error, which fails the step that asked and names the time.
class PythonReference final : public Reference {
 public:
  explicit PythonReference(py::object obj) : obj_(std::move(obj)) {}
  ~PythonReference() override {
    py::gil_scoped_acquire gil;
    obj_ = py::object();
  }
  void evaluate(double t, int order, Vec3* d) const override {
    py::gil_scoped_acquire gil;
    try {
      const Array a = Array::ensure(obj_.attr("evaluate")(t, order));
      if (!a || a.ndim() != 2 || a.shape(0) != order + 1 || a.shape(1) != 3)
        throw std::runtime_error("the Python reference's evaluate(t, " + std::to_string(order) +
                                 ") must return an array of shape (" + std::to_string(order + 1) +
                                 ", 3)");
      for (int k = 0; k <= order; ++k)
        for (int c = 0; c < 3; ++c) {
          d[k][c] = a.at(k, c);
          if (!std::isfinite(d[k][c]))
            throw std::runtime_error("the Python reference's derivative " + std::to_string(k) +
                                     " is not finite");
        }
    } catch (py::error_already_set& e) {
      // Ctrl-C while the reference runs is the user's, not the reference's failure: it
      // is left pending, the run stops as interrupted, and the caller raises it again.
      if (e.matches(PyExc_KeyboardInterrupt)) {
        e.restore();
        throw SimulationError("interrupted (KeyboardInterrupt in the Python reference)",
                              Failure::interrupted);
      }
      throw std::runtime_error(std::string("the Python reference raised: ") + e.what());
    }
  }

 private:
  py::object obj_;
};

}  // namespace

std::shared_ptr<const Reference> python_reference(py::object obj) {
  if (obj.is_none()) return nullptr;
  if (!py::hasattr(obj, "evaluate"))
    throw py::type_error(
        "reference: expected an object with evaluate(t, order) (multilift.Reference)");
  return std::make_shared<PythonReference>(std::move(obj));
}

void bind_reference(py::module_& m) {
  py::class_<Reference, std::shared_ptr<Reference>>(m, "CompiledReference",
                                                    "A scenario's y_d(t) (multilift::Reference).")
      .def("evaluate", &evaluate, py::arg("t"), py::arg("order") = Reference::max_order);
  m.def(
      "reference",
      [](const Scenario& s) { return std::shared_ptr<Reference>(make_reference(s.reference)); },
      py::arg("scenario"));
}

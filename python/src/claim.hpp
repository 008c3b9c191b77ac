#pragma once
// A claim on a Simulator or an environment batch (multilift::InUse) held across Python
// code: `with core.claim(): ...` makes the calls inside one use of the object, which no
// other thread enters meanwhile (docs/python.md, "Threads").
#include <pybind11/pybind11.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <utility>

namespace multilift_python {

class Claim {
 public:
  // `take` claims the object (throwing std::logic_error, RuntimeError in Python, when
  // another thread uses it) and returns what holds the claim.
  explicit Claim(std::function<std::shared_ptr<void>()> take) : take_(std::move(take)) {}
  void enter() {
    if (held_) throw std::logic_error("claim: already entered");
    held_ = take_();
  }
  void exit() { held_.reset(); }

  static void bind(pybind11::module_& m) {
    pybind11::class_<Claim>(m, "Claim", "A claim on a Simulator or an EnvBatch (with ...:).")
        .def("__enter__", [](Claim& c) { c.enter(); })
        .def("__exit__", [](Claim& c, const pybind11::args&) { c.exit(); });
  }

 private:
  std::function<std::shared_ptr<void>()> take_;
  std::shared_ptr<void> held_;
};

}  // namespace multilift_python

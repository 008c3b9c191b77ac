#pragma once
// A pending Ctrl-C, asked from a loop that released the GIL (docs/python.md, "Ctrl-C").
#include <pybind11/pybind11.h>

#include <chrono>

namespace multilift_python {

// Takes the GIL and runs Python's signal handlers (only the main thread can), at most
// every 5 ms: the loops ask every 8 steps, and taking the GIL that often makes threads
// stepping side by side wait for each other (a VectorEnv of 256 on 2 threads ran at 1.65
// times the speed of 1 thread, against 1.92 with the limit). True once one raised; the
// exception then stays set on this thread for the caller to raise or fetch.
class SignalPoll {
 public:
  bool operator()() {
    if (raised_) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(5)) return false;
    last_ = now;
    pybind11::gil_scoped_acquire acquire;
    raised_ = PyErr_CheckSignals() != 0;
    return raised_;
  }
  bool raised() const { return raised_; }

 private:
  bool raised_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace multilift_python

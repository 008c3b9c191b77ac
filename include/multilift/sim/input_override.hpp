#pragma once
// Inputs changed from outside between steps (Python's Simulator.set_inputs, Env):
// added to those of the inner source, or used instead of them.
#include <memory>
#include <vector>

#include "multilift/control/input_source.hpp"

namespace multilift {

class InputOverride final : public InputSource {
 public:
  enum class Mode {
    none,     // the inner source's inputs, unchanged
    add,      // f_i and M_i added to the inner source's (in the simplified model, f_i
              // lengthens the thrust vector u_i)
    replace,  // (f_i, M_i) alone; the inner source is not evaluated
  };
  InputOverride(std::unique_ptr<InputSource> inner, std::size_t n);
  // Throws std::invalid_argument unless f and M have one entry per vehicle (for add
  // and replace).
  void set(Mode mode, const std::vector<double>& f = {}, const std::vector<Vec3>& M = {});
  Mode mode() const { return mode_; }
  // The mode and values of `other` (when its inner source is replaced by a fresh one).
  void take_settings(const InputOverride& other);
  void evaluate(double t, const State& x, Inputs& u) override;
  // Passed on to the inner source, except when it is replaced (it is not asked then; a
  // hold inside samples at the first step start after the replacement ends).
  bool start_step(double t, const State& x) override;
  const SolveTimes* allocation_times() const override { return inner_->allocation_times(); }
  // The inner source alone, without the override: the scenario's own inputs, which a
  // reset primes the rotors from (Simulator::prime), whatever input is held.
  InputSource& inner() { return *inner_; }

 private:
  std::unique_ptr<InputSource> inner_;
  Mode mode_ = Mode::none;
  std::vector<double> f_;
  std::vector<Vec3> M_;
};

}  // namespace multilift

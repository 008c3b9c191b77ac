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
  bool constrain(State& x) override { return inner_->constrain(x); }
  bool reapply(const State& x, Inputs& u) override;
  // From now on the inner source's last inputs are kept, for reapply. `u`, if given, are
  // those it gave when last asked, with the override at none (the loop's kept inputs,
  // ClosedLoop::kept_inputs). Simulator::input_override calls it once.
  void keep(const Inputs* u);
  bool keeps() const { return keep_; }
  // The inner source alone, without the override: the scenario's own inputs, which a
  // reset primes the rotors from (Simulator::prime), whatever input is held.
  InputSource& inner() { return *inner_; }

 private:
  // The override applied to the inner inputs in u, in place (add and none).
  void apply(const State& x, Inputs& u) const;

  std::unique_ptr<InputSource> inner_;
  Mode mode_ = Mode::none;
  std::vector<double> f_;
  std::vector<Vec3> M_;
  // Once the override is handed out (keep), the inner source's inputs of its last
  // evaluation are kept (a copy per evaluation), so that a change of the override made
  // between the loop's evaluation at an instant and its next use there (the next step's
  // first stage) is applied to them without asking the inner law again: asked again, a
  // law whose solve starts from its last (a force allocation with memory, docs/model.md
  // §19) gives other numbers. A run never changed from outside keeps nothing.
  bool keep_ = false, inner_kept_ = false;
  Inputs inner_u_;
};

}  // namespace multilift

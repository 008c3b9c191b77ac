#pragma once
// Zero-order hold: `controller.rate`. The inner source is sampled at t_k = k/rate, at the
// state of that instant, and its inputs are held on every stage of every step until
// t_{k+1}, as on a vehicle whose controller runs at `rate` Hz (docs/scenarios.md,
// docs/architecture.md "When the hold samples"). The period must be a whole number of
// integrator steps, so that every sample instant is the start of a step: the sample is
// taken when the Simulator starts that step (start_step, with the state x_k the step
// starts from), never at a stage inside a step. The vector field is then smooth on
// every step, and a sampled-data run converges at the integrator's order.
#include <memory>

#include "multilift/control/input_source.hpp"

namespace multilift {

class ZeroOrderHold final : public InputSource {
 public:
  ZeroOrderHold(std::unique_ptr<InputSource> inner, double rate, std::size_t n);
  // Samples at a sample instant (or at the first step start after one was passed, when
  // the inner source was not asked for a while: an override replaced it). At the instant
  // of the last sample with another state (the state was set from outside after a
  // sample there, a reset's perturbation), samples again at the new state.
  bool start_step(double t, const State& x) override;
  const SolveTimes* allocation_times() const override { return inner_->allocation_times(); }
  bool constrain(State& x) override { return inner_->constrain(x); }
  // The held inputs. A hold never told of a step start (driven outside the Simulator)
  // samples at the first evaluation that reaches a sample instant, whatever stage it is.
  void evaluate(double t, const State& x, Inputs& u) override;

 private:
  bool due(double t) const;
  void sample(double t, const State& x);

  std::unique_ptr<InputSource> inner_;
  double period_;
  long next_ = 0;         // index of the next sample
  bool told_ = false;     // start_step was called: samples are taken only there
  bool sampled_ = false;  // held_ holds a sample, taken at (sampled_t_, sampled_x_)
  double sampled_t_ = 0.0;
  State sampled_x_;
  Inputs held_;
};

}  // namespace multilift

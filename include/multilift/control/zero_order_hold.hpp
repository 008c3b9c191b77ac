#pragma once
// Zero-order hold: `controller.rate`. The inner source is sampled at t = k/rate, at the
// state of that instant, and held in between, as on a vehicle whose controller runs at
// `rate` Hz. The period must be a whole number of integrator steps, so that every
// sample falls on the first stage of a step.
#include <memory>

#include "multilift/control/input_source.hpp"

namespace multilift {

class ZeroOrderHold final : public InputSource {
 public:
  ZeroOrderHold(std::unique_ptr<InputSource> inner, double rate, std::size_t n);
  void evaluate(double t, const State& x, Inputs& u) override;

 private:
  std::unique_ptr<InputSource> inner_;
  double period_;
  long next_ = 0;  // index of the next sample
  Inputs held_;
};

}  // namespace multilift

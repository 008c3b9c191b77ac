#include "multilift/control/zero_order_hold.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace multilift {

ZeroOrderHold::ZeroOrderHold(std::unique_ptr<InputSource> inner, double rate, std::size_t n)
    : inner_(std::move(inner)), period_(1.0 / rate), held_(n) {}

bool ZeroOrderHold::due(double t) const {
  // Sample times are k·period, counted rather than summed; a sample is due once t has
  // reached it to within rounding of the step times. A time before the last sample's is
  // a run started again (the reset of a Simulator whose inputs are not made anew, a
  // library user's): the count starts again from there.
  return t >= static_cast<double>(next_) * period_ - 1e-9 * period_ || (sampled_ && t < sampled_t_);
}

void ZeroOrderHold::sample(double t, const State& x) {
  inner_->evaluate(t, x, held_);  // may throw: nothing below changes then
  next_ = static_cast<long>(std::floor(t / period_ + 1e-9)) + 1;
  sampled_ = true;
  sampled_t_ = t;
  sampled_x_ = x;  // reuses its storage: the state space does not change
}

bool ZeroOrderHold::start_step(double t, const State& x) {
  told_ = true;
  if (due(t)) {
    sample(t, x);
    return true;
  }
  // Compared bit for bit, as the closed loop's inputs are (sim/closed_loop.cpp): the row
  // logged at t_k and the step starting there see the same state and share one sample.
  const bool moved =
      sampled_ && std::bit_cast<std::uint64_t>(t) == std::bit_cast<std::uint64_t>(sampled_t_) &&
      (x.space().coordinates() != sampled_x_.space().coordinates() ||
       std::memcmp(x.data(), sampled_x_.data(), x.space().coordinates() * sizeof(double)) != 0 ||
       x.modes() != sampled_x_.modes());
  if (moved) sample(t, x);
  return moved;
}

void ZeroOrderHold::evaluate(double t, const State& x, Inputs& u) {
  if (!told_ && due(t)) sample(t, x);
  u = held_;
}

}  // namespace multilift

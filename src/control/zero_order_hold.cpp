#include "multilift/control/zero_order_hold.hpp"

#include <cmath>

namespace multilift {

ZeroOrderHold::ZeroOrderHold(std::unique_ptr<InputSource> inner, double rate, std::size_t n)
    : inner_(std::move(inner)), period_(1.0 / rate), held_(n) {}

void ZeroOrderHold::evaluate(double t, const State& x, Inputs& u) {
  // Sample times are k·period, counted rather than summed; a sample is due once t has
  // reached it to within rounding of the step times.
  if (t >= static_cast<double>(next_) * period_ - 1e-9 * period_) {
    inner_->evaluate(t, x, held_);
    next_ = static_cast<long>(std::floor(t / period_ + 1e-9)) + 1;
  }
  u = held_;
}

}  // namespace multilift

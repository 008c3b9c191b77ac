#include "multilift/model/state_space.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace multilift {

bool Factor::finite(std::size_t count, const double* x) const {
  // |x| <= max is false for NaN and ±inf only. The flags are or-ed, not summed: a sum of
  // large finite coordinates could overflow, and each add would wait on the one before.
  unsigned bad = 0;
  for (std::size_t k = 0, m = count * coordinates(); k < m; ++k)
    bad |= !(std::fabs(x[k]) <= std::numeric_limits<double>::max());
  return bad == 0;
}

void StateSpace::add(FactorBlock b) {
  // The controller's states are the tail of the state (controller_x() to the end).
  if (b.controller && b.factor->coordinates() != b.factor->algebra())
    throw std::logic_error("StateSpace: a controller block must be Euclidean");
  if (has_controller_states() && !b.controller)
    throw std::logic_error("StateSpace: the model's blocks come before the controller's");
  if (b.controller && !has_controller_states()) controller_x_ = nx_, controller_a_ = na_;
  b.x = nx_;
  b.a = na_;
  b.m = nm_;
  nx_ += b.count * b.factor->coordinates();
  nm_ += b.count * b.modes.size();
  na_ += b.count * b.factor->algebra();
  if (b.name == "payload") payload_x_ = b.x, payload_a_ = b.a;
  blocks_.push_back(std::move(b));
}

const FactorBlock* StateSpace::find(const std::string& name) const {
  for (const FactorBlock& b : blocks_)
    if (b.name == name) return &b;
  return nullptr;
}

std::shared_ptr<StateSpace> StateSpace::standard(std::size_t n) {
  auto s = std::shared_ptr<StateSpace>(new StateSpace(n));
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  s->add({"load", euclidean_factor(6), 1, false, {}, {{"y", 3, 1, 0}, {"y_dot", 3, 1, 3}}});
  s->add({"vehicles",
          vehicle_factor(),
          n,
          true,
          all,
          {{"q", 3, 1, 0}, {"omega", 3, 1, 3}, {"R", 3, 3, 6}, {"Omega", 3, 1, 15}}});
  return s;
}

}  // namespace multilift

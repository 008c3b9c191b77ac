#include "multilift/model/state.hpp"

#include <algorithm>

namespace multilift {

State::State(std::size_t n) : State(StateSpace::standard(n)) {}

State::State(std::shared_ptr<const StateSpace> space)
    : space_(std::move(space)),
      n_(space_->n()),
      x_(space_->coordinates()),
      modes_(space_->modes(), 0) {
  for (const FactorBlock& b : space_->blocks()) b.factor->initial(b.count, x_.data() + b.x);
}

State& State::operator=(const State& other) {
  if (this == &other) return *this;
  if (space_ != other.space_) {
    space_ = other.space_;
    n_ = other.n_;
  }
  x_ = other.x_;  // reuses the storage when the sizes agree
  modes_ = other.modes_;
  return *this;
}

bool State::finite() const {
  for (const FactorBlock& b : space_->blocks())
    if (!b.factor->finite(b.count, x_.data() + b.x)) return false;
  return true;
}

}  // namespace multilift

#include "multilift/control/open_loop.hpp"

#include <stdexcept>
#include <string>

namespace multilift {

void OpenLoop::evaluate(double, const State& x, Inputs& u) {
  if (x.n() != u_.vehicles.size())
    throw std::invalid_argument("open loop: the state has " + std::to_string(x.n()) +
                                " vehicles, the inputs " + std::to_string(u_.vehicles.size()));
  u = u_;
}

}  // namespace multilift

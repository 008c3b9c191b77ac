#include "multilift/sim/open_loop.hpp"

namespace multilift {

void OpenLoop::evaluate(double, const State&, Inputs& u) {
  u = u_;
}

}  // namespace multilift

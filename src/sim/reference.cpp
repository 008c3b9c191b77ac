#include "multilift/sim/reference.hpp"

namespace multilift {

void HoverReference::evaluate(double, int order, Vec3* d) const {
  d[0] = point_;
  for (int k = 1; k <= order; ++k) d[k].setZero();
}

}  // namespace multilift

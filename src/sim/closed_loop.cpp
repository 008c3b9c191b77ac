#include "multilift/sim/closed_loop.hpp"

namespace multilift {

ClosedLoop::ClosedLoop(const Model& model, InputSource& inputs, DisturbancePipeline* disturbances)
    : model_(model), inputs_(inputs), disturbances_(disturbances), u_(model.n()), F_(model.n()) {}

void ClosedLoop::evaluate(double t, const State& x, double* f) {
  inputs_.evaluate(t, x, u_);
  if (disturbances_) disturbances_->evaluate(t, x, F_);
  vector_field(model_, x, u_, F_, f);
}

}  // namespace multilift

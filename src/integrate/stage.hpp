#pragma once
// One evaluation of the vector field, shared by the integrators: inputs at (t, x),
// then the accelerations they cause.
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"

namespace multilift::detail {

struct StageBuffers {
  Inputs u;
  Accelerations a;
  explicit StageBuffers(std::size_t n) : u(n), a(n) {}
};

inline void evaluate_stage(const Model& model, InputSource& inputs, double t, const State& x,
                           StageBuffers& b) {
  inputs.evaluate(t, x, b.u);
  forward_dynamics(model, x, b.u, b.a);
}

}  // namespace multilift::detail

#pragma once
// The vector field of the closed loop, what the integrators advance: the inputs at
// (t, x), the environment's forces, then the accelerations (5)–(7) they cause.
#include "multilift/control/input_source.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/disturbance.hpp"

namespace multilift {

class ClosedLoop final : public VectorField {
 public:
  // `disturbances` may be null (no external forces). References are kept.
  ClosedLoop(const Model& model, InputSource& inputs, DisturbancePipeline* disturbances = nullptr);
  void evaluate(double t, const State& x, double* f) override;

  // What the last evaluation used.
  const Inputs& inputs() const { return u_; }
  const ExternalForces& forces() const { return F_; }

 private:
  const Model& model_;
  InputSource& inputs_;
  DisturbancePipeline* disturbances_;
  Inputs u_;
  ExternalForces F_;
};

}  // namespace multilift

#pragma once
// The vector field of the closed loop, what the integrators advance: the inputs at
// (t, x), the environment's forces, what the actuators make of the inputs, then the
// accelerations (5)–(7) they cause.
#include "multilift/control/input_source.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/actuation.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/disturbance.hpp"

namespace multilift {

class ClosedLoop final : public VectorField {
 public:
  // `disturbances` may be null (no external forces). References are kept.
  ClosedLoop(const Model& model, InputSource& inputs, DisturbancePipeline* disturbances = nullptr);
  void evaluate(double t, const State& x, double* f) override;

  // What acted at one evaluation, per vehicle.
  struct Record {
    std::vector<double> tension, f, M;  // t_i [N], f_i [N], |M_i| [N m]
    std::vector<char> saturated;
  };
  // The next evaluation also records the tensions and what acted (record()): the
  // Simulator asks for it at the first evaluation of each step, at the step's start for
  // the Runge–Kutta methods, to follow the whole run, not only the logged rows, at no
  // extra evaluation.
  void record_next() { record_ = true; }
  const Record& record() const { return rec_; }

  // u are the inputs at (t, x), just asked of the inputs for a logged row: the next
  // evaluation, if it is at t and at exactly x (the first stage of the step that follows
  // the row), takes them instead of asking the inputs again. Only for inputs that give
  // the same for the same (t, x); the next evaluation, whatever it is, ends this, and so
  // does forget_inputs().
  void know_inputs(double t, const State& x, const Inputs& u);
  void forget_inputs() { known_ = false; }

  // What the last evaluation used: the command, what acted, the forces.
  const Inputs& commanded() const { return u_; }
  const Inputs& inputs() const { return model_.any_rotors() ? act_.applied : u_; }
  const Actuation& actuation() const { return act_; }
  const ExternalForces& forces() const { return F_; }

 private:
  const Model& model_;
  InputSource& inputs_;
  DisturbancePipeline* disturbances_;
  Inputs u_;
  Actuation act_;
  ExternalForces F_;
  bool record_ = false;
  Record rec_;
  State view_;  // the controller's view with slack cables (link_view)
  bool known_ = false;
  double known_t_ = 0.0;
  State known_x_;
  Inputs known_u_;
};

}  // namespace multilift

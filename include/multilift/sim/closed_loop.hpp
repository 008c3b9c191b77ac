#pragma once
// The closed loop, evaluated in one place: the inputs at (t, x) (as the controller sees
// x, link_view), the environment's forces, what the actuators make of the inputs, then
// the accelerations (5)–(7) and tensions they cause. The integrators advance its vector
// field (evaluate); the logged rows, the links' guards and the tension problems read the
// whole evaluation (evaluate_all).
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
    // |M_i| the controller commanded [N m]: with rotors, what acted may be less (the
    // mixer's limits, the lag); 0 in the simplified model, which commands no moment.
    std::vector<double> M_command;
  };
  // The next evaluation also records the tensions and what acted (record()): the
  // Simulator asks for it at the first evaluation of each step, at the step's start for
  // the Runge–Kutta methods, to follow the whole run, not only the logged rows, at no
  // extra evaluation.
  void record_next() { record_ = true; }
  const Record& record() const { return rec_; }

  // Everything at one instant: the command, what the actuators made of it, the
  // environment's forces, the accelerations with the link tensions.
  struct Evaluation {
    Inputs command;
    Actuation actuation;
    ExternalForces forces;
    Accelerations accelerations;
    const Inputs* acting = nullptr;  // what acted: the command, or the rotors' output
  };
  // The closed loop at (t, x). Its inputs are kept with (t, x): the next evaluation, if
  // it is at t and at exactly x as the controller sees it (link_view; the first stage of
  // the step that starts at a logged row, a guard's instant), takes them instead of
  // asking the inputs again, so the inputs are asked once for one instant. The next
  // evaluation of the field, whatever it is, ends this, and so does forget_inputs() (the
  // inputs changed: an override, a state set from outside).
  const Evaluation& evaluate_all(double t, const State& x);
  // The start of a step at (t, x) (or a logged row there), before any evaluation at it:
  // passed to the inputs with the controller's view of x (link_view), so that a hold
  // samples at the state the step starts from (control/zero_order_hold.hpp). Inputs kept
  // from evaluate_all are dropped when the inputs say they changed (a new sample).
  void start_step(double t, const State& x);
  void forget_inputs() { known_ = false; }
  // The inputs changed from outside in a way they can apply to those kept
  // (InputSource::reapply, an override): the next evaluation at the kept instant has
  // them made again, not asked anew.
  void inputs_changed() { reapply_ = known_; }
  // The inputs kept for an instant by evaluate_all, null if none.
  const Inputs* kept_inputs() const { return known_ ? &all_.command : nullptr; }
  // After a step, with the state it reached: the inputs' own states (the integral
  // terms' estimates) kept within their bounds, InputSource::constrain.
  bool constrain(State& x) { return inputs_.constrain(x); }

 private:
  const Model& model_;
  InputSource& inputs_;
  DisturbancePipeline* disturbances_;
  // The inputs at (t, x), or those kept from evaluate_all there; returns x as the inputs
  // saw it (link_view).
  const State& inputs_at(double t, const State& x, Inputs& u);
  void controller_rates(const Inputs& u, double* f) const;
  Inputs u_;
  Actuation act_;
  ExternalForces F_;
  bool record_ = false;
  Record rec_;
  State view_;  // the controller's view with free links (link_view)
  Evaluation all_;
  bool known_ = false, reapply_ = false;
  double known_t_ = 0.0;
  State known_x_;  // the controller's view of the kept instant's x
};

}  // namespace multilift

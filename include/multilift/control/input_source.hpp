#pragma once
// What the vehicles command, as a function of time and state (a control law, constant
// inputs, a zero-order hold around either), and the channels a controller logs.
#include <memory>

#include "multilift/control/solve_times.hpp"
#include "multilift/model/state.hpp"
#include "multilift/spec/channels.hpp"

namespace multilift {

// Called at the integrator's stages and at logged rows and guard instants; it is asked
// once for one instant (the closed loop keeps the inputs of a row for the stage that
// starts there, sim/closed_loop.hpp). `u` is resized to x.n() vehicles if it has another
// size (allocating only then).
class InputSource {
 public:
  virtual ~InputSource() = default;
  virtual void evaluate(double t, const State& x, Inputs& u) = 0;
  // Told at the start of every integrator step and before every logged row, with the
  // state the step starts from (as the controller sees it), before any evaluation there.
  // A source that samples (the zero-order hold) samples here, so that a sample is taken
  // at the true state of its instant and not at an intermediate stage of a step. The
  // default does nothing: a law evaluated at every stage needs no such instant. True
  // when the inputs may now differ from those given before at the same (t, x) (a new
  // sample), so that none kept from an earlier evaluation are used.
  virtual bool start_step(double /*t*/, const State& /*x*/) { return false; }
  // Told after every step with the state it reached: a source with states of its own
  // (the integral terms' estimates, docs/model.md (17.4)) keeps them within their bounds
  // here. True if it changed x. The default has none.
  virtual bool constrain(State& /*x*/) { return false; }
  // The inputs of its last evaluation made again in u, at its state x as it saw it, after
  // a change from outside that leaves the sources it wraps as they were (an override,
  // InputOverride): true if made, false if it must be asked again. The default asks.
  virtual bool reapply(const State& /*x*/, Inputs& /*u*/) { return false; }
  // The wall times of the force allocation's solves (docs/model.md §19) of this source or
  // the law it wraps; null where it has none.
  virtual const SolveTimes* allocation_times() const { return nullptr; }
};

// Extra log channels computed from the time and the state at a logged instant: a
// controller's errors, a disturbance's values.
class ChannelSource {
 public:
  virtual ~ChannelSource() = default;
  virtual const std::vector<ChannelGroup>& groups() const = 0;
  // Writes every value of groups(), in column order. May throw like an InputSource.
  virtual void evaluate(double t, const State& x, double* out) = 0;
  // A source that reads the controller in the loop (a geometric law's, whose force
  // allocation the rows recall: docs/model.md §19, "What the log shows") follows the
  // one of `fresh`, a source of the same controller made anew with it: a reset makes a
  // new controller, and the columns keep this source. The default reads no controller.
  virtual void follow(ChannelSource& fresh) { (void)fresh; }
};

class GeometricController;

// What a controller entry of the registry makes: the inputs it applies and, if it has
// any, the channels it logs; for a geometric law, the law itself, inside whatever holds
// it (its twins read its force allocation's memory, docs/model.md §19, "What the log shows").
struct ControllerParts {
  std::unique_ptr<InputSource> inputs;
  std::unique_ptr<ChannelSource> channels;
  const GeometricController* law = nullptr;
};

}  // namespace multilift

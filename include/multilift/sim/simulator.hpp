#pragma once
// The Simulator: the one step loop of multilift. It owns the model, the input pipeline
// (the controller and its zero-order hold, then an override stage), the disturbances,
// the integrator, the state and the time; the command line, Python's run, Simulator
// and Env, the examples, the tests and the benchmarks all step through it
// (docs/architecture.md).
//
//   Simulator sim(load_scenario_file("scenarios/paper-relative-n4.yaml"));
//   CsvWriter csv("trajectory.csv", sim.schema());
//   sim.run(&csv);                       // to the duration, one row every log.every
//   // or: while (sim.time() < 1.0) sim.step();   sim.state(), sim.sample()
//
// Steps are counted: step k runs from k·h to (k+1)·h, except that the last step of the
// scenario's duration is shortened to end exactly there; steps beyond it continue with h.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "multilift/control/input_source.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/reference/reference.hpp"
#include "multilift/sim/closed_loop.hpp"
#include "multilift/sim/diagnostics.hpp"
#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/hybrid_step.hpp"
#include "multilift/sim/in_use.hpp"
#include "multilift/sim/input_override.hpp"
#include "multilift/sim/log_schema.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/sim/sensing.hpp"
#include "multilift/sim/termination.hpp"

namespace multilift {

class SampleChannels;

// running: steps remain; finished: the duration is reached; failed: a step could not be
// taken; ended: the flight was lost or crashed (termination, environment.ground) with
// termination.stop, so no step is taken after it (flight()).
enum class Status { running, finished, failed, ended };

// Why a run failed: a singularity of the control law ((17), (21), (27), (28)), a state
// or a law that stopped being finite (the closed loop diverging), an interruption, or
// anything else (an exception of a user's input source).
enum class Failure { none, singularity, non_finite, interrupted, other };
// "singularity", "non-finite", "interrupted", "other" ("" for none).
const char* failure_name(Failure f);

// A logged instant that could not be evaluated (a singularity of the control law at
// the logged state), with the time in the message.
class SimulationError : public std::runtime_error {
 public:
  explicit SimulationError(const std::string& message, Failure kind = Failure::other)
      : std::runtime_error(message), kind_(kind) {}
  Failure kind() const { return kind_; }

 private:
  Failure kind_;
};

// Receives the rows of a run, schema().width() numbers each, valid during the call.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void write(std::span<const double> row) = 0;
};

struct RunControl {
  std::atomic<double>* progress = nullptr;  // set to the fraction done, for a progress line
  const std::atomic<bool>* stop = nullptr;  // when set (by a signal handler): the run ends
                                            // after the current step, as "interrupted"
  // Asked every 8 steps (Python: a pending Ctrl-C); true ends the run as `stop` does.
  std::function<bool()> interrupt;
};

// The length of a run, its step and how often it is logged.
struct RunClock {
  double duration = 0.0;       // [s]
  double step = 1e-3;          // h [s]
  std::size_t log_stride = 1;  // steps between logged rows
};

// Number of steps of a run: the duration divided by h, rounded up, with a tolerance of
// 1e-9 steps so that 2.0 / 1e-3 gives 2000 and not 2001. Throws std::invalid_argument
// beyond 1e12 steps.
std::size_t step_count(double duration, double h);

// Per vehicle (from 0) the intervals [t0, t1] its cable was slack, from the events,
// the last one ending at t_end if still slack.
std::vector<std::vector<std::pair<double, double>>> slack_intervals(
    const std::vector<CableEvent>& events, std::size_t n, double t_end);

// What a run did, for summary.json.
struct RunOutcome {
  bool ok = true;     // the flight completed: not failed, lost or crashed
  std::string error;  // when !ok: what went wrong, and when (the flight's reason)
  std::size_t steps = 0;
  double t_final = 0.0;
  State final_state;
  double wall_seconds = 0.0;                                // stepping and logging, without set-up
  std::vector<std::pair<std::string, double>> diagnostics;  // RunDiagnostics::figures()
  std::vector<std::string> warnings;                        // Simulator::warnings()
  std::vector<CableEvent> cable_events;                     // in time order
  FlightOutcome flight;                                     // completed, lost, crashed, failed
  // The allocation's solves in the loop (docs/model.md §19), with method qp only: their
  // number and wall times, which differ from run to run.
  std::optional<SolveTimes> allocation_times;
};

// What a run of the scenario warns of before its first step: log.every rounded to whole
// steps, the reference, the attitude gains (with the run's model). The Simulator's
// warnings() start with them; `multilift validate` says them.
std::vector<std::string> scenario_warnings(const Scenario& s, const Model& model);

// One Simulator is used by one thread at a time: a second thread entering step(),
// advance_to(), run(), sample(), reset() or set_state() while the first is inside gets
// std::logic_error ("used from two threads at once"), not a corrupted state. The
// getters (state(), time(), ...), input_override() and applied_forces() take no claim
// of their own: code that shares a Simulator with a thread that may step it holds
// claim() around them (the Python bindings do, in every call). Use one Simulator per
// thread (docs/architecture.md).
class Simulator {
 public:
  // A scenario's run: its model, controller (with its hold), reference, disturbances
  // and integrator. Throws SpecError or std::invalid_argument for settings the loader
  // would not accept (a Scenario built in code).
  // `reference`, if given, replaces the scenario's (a reference written in Python).
  explicit Simulator(const Scenario& s, std::shared_ptr<const Reference> reference = nullptr);
  // For library users: any input source (a controller of one's own), from x0, with the
  // integrator named `method`. The reference (for the y_d columns) is a hover at x0's
  // load position until set_reference().
  Simulator(std::shared_ptr<const Model> model, std::unique_ptr<InputSource> inputs,
            const State& x0, const std::string& method, RunClock clock);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Further parts, before the first step.
  void set_reference(std::shared_ptr<const Reference> reference);
  // The termination criteria (a scenario's `termination` unless replaced here).
  void set_termination(const TerminationSpec& spec);
  void add_disturbance(std::unique_ptr<Disturbance> d);
  void add_channels(std::unique_ptr<ChannelSource> channels);

  // One step. False if it could not be taken (a control singularity, a state that
  // stopped being finite): the state stays at the start of the step, status() is
  // failed and error() says what happened and when. A later step may be tried again.
  bool step();
  // Up to `count` steps, stopping at the first that fails, or when `interrupt` (asked
  // every 8 steps) returns true; returns the steps taken.
  std::size_t step(std::size_t count, const std::function<bool()>& interrupt = {});
  // Steps until time() reaches t (to rounding); false if a step failed. Throws
  // std::invalid_argument for a t that is not finite or more than 1e12 steps ahead.
  bool advance_to(double t);
  // Steps to the duration, writing a row to `sink` (if any) at t = 0 (when no step has
  // been taken), every log stride and at the end. False if the run failed or was
  // interrupted (error() says so). Never throws for a failing run.
  bool run(SampleSink* sink = nullptr, const RunControl& control = {});

  // Back to the initial state at t = 0, with fresh inputs (a held controller sample is
  // dropped) and delay history; the input override and the applied forces are kept, but
  // lagged rotors are primed from the scenario's own inputs, not the override's, so that
  // the run after a reset does not depend on what an earlier one held.
  void reset();

  const State& state() const { return x_; }
  // Throws std::invalid_argument if x is not of the model's state space, or is off its
  // manifold by more than 1e-9 (| |q_i| - 1 |, the entries of R^T R - I); the constructors
  // judge the initial state so.
  void set_state(const State& x);
  // Sets the controller's states of x that start from the plant's state (the observer's
  // p̂, start_controller_states in control/controllers.hpp), for a state about to be set.
  void start_controller_states(State& x) const;
  // The time reached: that of the step count, or of the ground contact that ended the
  // flight inside the last step.
  double time() const { return stopped_inside_ ? t_stopped_ : time_at(k_); }
  double time_at(std::size_t k) const;
  std::size_t steps() const { return k_; }
  std::size_t scenario_steps() const { return N_; }
  const RunClock& clock() const { return clock_; }
  Status status() const { return status_; }
  const std::string& error() const { return error_; }
  Failure failure() const { return failure_; }
  RunOutcome outcome() const;
  // How the flight went so far: completed (nothing violated yet), lost or crashed (the
  // first violation, even with termination.stop false), or failed.
  FlightOutcome flight() const;

  // Every log channel at the current instant, in schema() order. Throws
  // SimulationError if the inputs or a channel cannot be evaluated there.
  std::span<const double> sample();
  const LogSchema& schema() const { return *schema_; }
  // What the last sample() used and gave: the inputs that acted (with rotors, what the
  // rotors made of the command), the command, the rotors.
  const Inputs& sampled_inputs() const {
    return model_->any_rotors() ? sampled_.actuation.applied : sampled_.command;
  }
  const Inputs& sampled_commands() const { return sampled_.command; }
  const Actuation& sampled_actuation() const { return sampled_.actuation; }
  const ExternalForces& sampled_forces() const { return sampled_.forces; }
  const Accelerations& sampled_accelerations() const { return sampled_.accelerations; }

  // What the run did at every step so far (summary.json's peak_M1, ...).
  const RunDiagnostics& diagnostics() const { return diagnostics_; }
  // The warnings of this run: its scenario's (early_warnings()), then those of
  // diagnostics().
  std::vector<std::string> warnings() const;
  // Its scenario's warnings (scenario_warnings), known before its first step: what a
  // command says before it runs, and the first of warnings().
  const std::vector<std::string>& early_warnings() const { return scenario_warnings_; }

  // The tensions t_i [N] at the start of the last step taken, from its first
  // evaluation (what diagnostics() follows); empty before the first step.
  const std::vector<double>& step_tensions() const;

  // The cable events so far, in time order (empty without cables).
  const std::vector<CableEvent>& cable_events() const;
  // How many times a link switched mode so far (every kind: a cable going slack or
  // taut, an elastic cable starting or stopping to pull).
  std::size_t link_switches() const { return hybrid_ ? hybrid_->switches() : 0; }
  // Per cable (vehicle from 0): the time spent slack so far.
  std::vector<double> slack_times() const;

  // Called after every step taken.
  void on_step(std::function<void(const Simulator&)> hook) { hook_ = std::move(hook); }

  // The override may change: the inputs held over from a logged row or a step's end
  // are made again with it, from its inner source's (InputOverride::keep), without
  // asking the law at that instant twice.
  InputOverride& input_override() {
    if (!override_->keeps()) override_->keep(field_->kept_inputs());
    field_->inputs_changed();
    return *override_;
  }
  AppliedForces& applied_forces() { return *applied_; }
  // The geometric law in the loop, inside any hold, sensor and override (until the next
  // reset, which makes a new one); null for other controllers. For a twin of it that must
  // show its numbers (GeometricController::recall_allocation).
  const GeometricController* geometric_law() const { return law_; }
  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& model_ptr() const { return model_; }
  const Reference& reference() const { return *reference_; }

  // Marks the Simulator as in use by this thread until the InUse returned is gone
  // (every stepping call takes one; this thread's calls nest in it, another thread's
  // are refused with std::logic_error).
  InUse claim() const { return InUse(user_, "Simulator"); }

 private:
  mutable UserSlot user_{};
  bool step_once();
  std::span<const double> sample_now();
  void finish_setup();
  void fail(std::string message, Failure kind);
  // From the scenario's initial state (at construction and reset): lagged rotors start
  // at the thrusts the first command of the scenario's own inputs (the override's inner
  // source) mixes to. If that command cannot be evaluated,
  // the first step or sample tries again and fails with the reason.
  void prime();
  void try_prime();
  // The hybrid step of a model whose links switch (made with the closed loop), and the
  // links' state at the start of a run.
  void make_hybrid();
  void add_columns(std::unique_ptr<SampleChannels> c);
  void start_links();
  std::vector<std::string> cable_warnings() const;
  // After a step from t: the ground contact and the termination criteria.
  void judge(double t);

  std::shared_ptr<const Model> model_;
  std::shared_ptr<const Reference> reference_;
  std::function<ControllerParts()> make_inputs_;  // empty for a library-built simulator
  ControllerSpec controller_;                     // the scenario's, for start_controller_states
  std::unique_ptr<StateHistory> history_;         // for a delayed measurement
  InputOverride* override_ = nullptr;             // owned by inputs_
  std::unique_ptr<InputSource> inputs_;
  std::vector<std::unique_ptr<ChannelSource>> channels_;
  // The controller's own, first of channels_ where it has any: a reset makes it follow
  // the new controller (ChannelSource::follow).
  ChannelSource* controller_channels_ = nullptr;
  const GeometricController* law_ = nullptr;  // geometric_law()
  DisturbancePipeline disturbances_;
  AppliedForces* applied_ = nullptr;  // owned by disturbances_
  std::unique_ptr<ClosedLoop> field_;
  std::unique_ptr<Integrator> integrator_;
  RunClock clock_;
  std::size_t N_ = 0, k_ = 0;
  State x0_, x_, x_prev_;
  Status status_ = Status::running;
  std::string error_;
  Failure failure_ = Failure::none;
  double wall_seconds_ = 0.0;
  std::unique_ptr<LogSchema> schema_;
  std::vector<double> row_;
  ClosedLoop::Evaluation sampled_;  // what the last sample() evaluated
  RunDiagnostics diagnostics_;
  std::vector<bool> inverted_;  // links the controller means to invert
  bool prime_rotors_ = false;
  std::function<void(const Simulator&)> hook_;
  std::unique_ptr<HybridStep> hybrid_;  // null when no link switches
  // The columns of a row, group by group, and the values each writes.
  std::vector<std::unique_ptr<SampleChannels>> columns_;
  std::vector<std::size_t> column_widths_;
  State view_;
  // How the flight ends (termination.hpp).
  TerminationSpec termination_;
  TerminationCheck check_;
  bool has_ground_ = false;
  double ground_z_ = 0.0;
  std::vector<Vec3> load_points_;  // a rigid-body load's, that can touch the ground
  bool point_law_on_body_ = false;  // a formation law on a rigid body held off its centre
  std::vector<std::string> scenario_warnings_;  // scenario_warnings of its scenario
  FlightOutcome verdict_;  // the first violation; completed while there is none
  bool stopped_inside_ = false;
  double t_stopped_ = 0.0;
};

}  // namespace multilift

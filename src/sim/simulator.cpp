#include "multilift/sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "multilift/control/controller_config.hpp"
#include "multilift/control/controllers.hpp"
#include "multilift/control/zero_order_hold.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "multilift/sim/sample_channels.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {
namespace {

// A y_d given in code (Python's multilift.Reference) with the scenario's load attitude,
// reference.attitude or the waypoints' yaw, which the rigid-body law reads from it.
class WithLoadAttitude final : public Reference {
 public:
  WithLoadAttitude(std::shared_ptr<const Reference> y_d, LoadAttitude attitude)
      : y_d_(std::move(y_d)) {
    set_attitude(std::move(attitude));
  }
  void evaluate(double t, int order, Vec3* d) const override { y_d_->evaluate(t, order, d); }

 private:
  std::shared_ptr<const Reference> y_d_;
};

std::string at_time(const std::string& what, double t) {
  std::ostringstream os;
  os.precision(6);
  os << what << " at t = " << t << " s";
  return os.str();
}

// A reference for runs without one: the load held where it starts.
std::shared_ptr<const Reference> hover_at(const State& x) {
  return std::make_shared<HoverReference>(Vec3(x.y()));
}

}  // namespace

std::size_t step_count(double duration, double h) {
  // A step that is not a positive finite number gave one step (ceil of a NaN or a
  // negative ratio): a Scenario built in code with step -1e-3 ran one 10 s step.
  if (!(h > 0.0 && std::isfinite(h)))
    throw std::invalid_argument(
        "integrator.step must be a positive finite number of seconds, found " + number_text(h));
  // At least one step for any duration > 0: a ratio below the tolerance would round to
  // none, and a run of no step reports its initial state at the duration.
  const double steps = duration > 0.0 ? std::max(1.0, std::ceil(duration / h - 1e-9))
                                      : std::ceil(duration / h - 1e-9);
  if (!(steps >= 0.0 && steps <= 1e12))
    throw std::invalid_argument("duration / integrator.step = " + number_text(steps) +
                                " steps; at most 1e12 are supported");
  return static_cast<std::size_t>(steps);
}

Simulator::Simulator(const Scenario& s, std::shared_ptr<const Reference> given)
    : model_(std::make_shared<Model>(model_parameters(s))),
      reference_(!given ? std::shared_ptr<const Reference>(make_reference(s.reference))
                 : attitude_key(s.reference).empty()
                     ? std::move(given)
                     : std::make_shared<WithLoadAttitude>(std::move(given),
                                                          load_attitude(s.reference))),
      disturbances_(make_disturbances(s, *model_)),
      clock_{s.duration, s.integrator.step, log_stride(s)},
      x0_(initial_state(s)) {
  const ControllerSpec spec = s.controller;
  controller_ = s.controller;
  const std::shared_ptr<const Model> model = model_;
  const std::shared_ptr<const Reference> reference = reference_;
  const bool sensed = s.has_sensing && (s.sensing.noise.any() || s.sensing.delay > 0.0);
  if (!sensed) {
    make_inputs_ = [spec, model, reference] { return make_controller(spec, *model, reference); };
  } else {
    // The sensor stands between the hold and the law: it measures at each update.
    const double rate = controller_rate(spec), h = s.integrator.step;
    if (!(rate > 0.0)) throw SpecError("sensing", "noise and delay need controller.rate > 0");
    if (s.sensing.delay > 0.0)
      history_ = std::make_unique<StateHistory>(
          static_cast<std::size_t>(std::llround(s.sensing.delay / h)), x0_);
    const SensingSpec sensing = s.sensing;
    const StateHistory* history = history_.get();
    make_inputs_ = [spec, model, reference, sensing, rate, h, history] {
      ControllerParts parts = make_controller(spec, *model, reference, false);
      parts.inputs = std::make_unique<ZeroOrderHold>(
          std::make_unique<Sensor>(std::move(parts.inputs), sensing, rate, h, history), rate,
          model->n());
      return parts;
    };
  }
  ControllerParts parts = make_inputs_();
  law_ = parts.law;
  auto over = std::make_unique<InputOverride>(std::move(parts.inputs), model_->n());
  override_ = over.get();
  inputs_ = std::move(over);
  if (parts.channels) {
    controller_channels_ = parts.channels.get();
    channels_.push_back(std::move(parts.channels));
  }
  integrator_ = make_integrator(s.integrator.method, model_->space_ptr());
  if (const ControllerConfig* g = geometric_config(s.controller)) inverted_ = g->inverted;
  // The formation laws read y, q_i, ω_i as if every link ended at y (docs/model.md §15).
  if ((std::holds_alternative<RelativeSpec>(s.controller) ||
       std::holds_alternative<InertialSpec>(s.controller)) &&
      model_->rigid_body())
    for (std::size_t i = 0; i < model_->n() && !point_law_on_body_; ++i)
      point_law_on_body_ = !model_->rho(i).isZero(0.0);
  prime_rotors_ = model_->any_lagged_rotors();
  scenario_warnings_ = scenario_warnings(s, *model_);
  if (s.has_termination) termination_ = s.termination;
  if (s.environment.has_ground) {
    has_ground_ = true;
    ground_z_ = s.environment.ground.z;
    // A run that starts on or under the ground has no flight to judge.
    const auto below = [&](const Vec3& p, const std::string& who) {
      if (p.z() >= ground_z_)
        throw SpecError("environment.ground.z",
                        who + " starts at z = " + number_text(p.z()) +
                            " m, on or below the ground z = " + number_text(ground_z_) +
                            " m (e3 points down: the ground must have a larger z)");
    };
    load_points_ = payload_points(s);
    below(x0_.y(), "the load");
    for (const Vec3& p : load_points_) below(x0_.y() + x0_.R0() * p, "the load");
    for (std::size_t i = 0; i < model_->n(); ++i)
      below(vehicle_position(*model_, x0_, i), "vehicle " + std::to_string(i + 1));
  }
  finish_setup();
  try_prime();
  start_links();
}

namespace {

// A state set by hand (the library constructor, set_state, a Scenario filled in code)
// off its manifold stepped on without an error: a q_i of 0 stayed 0 (docs/model.md §6).
// Within 1e-9, as the loader takes unit vectors and rotations; a NaN is left to the step,
// which reports it.
void check_on_manifold(const State& x, const char* what) {
  for (const FactorBlock& b : x.space().blocks())
    for (std::size_t e = 0; e < b.count; ++e) {
      const double d = b.factor->off_manifold(e, x.data() + b.x);
      if (!(d > 1e-9)) continue;
      std::string parts;
      for (const Part& p : b.parts) parts += (parts.empty() ? "" : ", ") + p.name;
      throw std::invalid_argument(
          std::string("Simulator: ") + what + ": " +
          (b.per_vehicle ? "vehicle " + std::to_string(b.vehicles[e] + 1) + "'s " : "the ") +
          b.name + " (" + parts + ") is off " + b.factor->name() + " by " + number_text(d) +
          " (| |q| - 1 |, or the largest entry of R^T R - I; at most 1e-9)");
    }
}

// The members that follow the model read it as they are made: a null one is refused
// before them (it crashed the constructor).
std::shared_ptr<const Model> non_null(std::shared_ptr<const Model> model) {
  if (!model) throw std::invalid_argument("Simulator: no model");
  return model;
}

}  // namespace

Simulator::Simulator(std::shared_ptr<const Model> model, std::unique_ptr<InputSource> inputs,
                     const State& x0, const std::string& method, RunClock clock)
    : model_(non_null(std::move(model))),
      reference_(hover_at(x0)),
      disturbances_(model_->n()),
      clock_(clock),
      x0_(x0) {
  if (!inputs) throw std::invalid_argument("Simulator: no input source");
  if (x0.n() != model_->n())
    throw std::invalid_argument("Simulator: the initial state has " + std::to_string(x0.n()) +
                                " vehicles, the model " + std::to_string(model_->n()));
  if (x0.space().coordinates() != model_->space().coordinates())
    throw std::invalid_argument("Simulator: the initial state is not of the model's state space");
  if (!(clock_.step > 0.0 && std::isfinite(clock_.step)) || !(clock_.duration >= 0.0))
    throw std::invalid_argument("Simulator: the step must be finite and > 0, the duration >= 0");
  auto over = std::make_unique<InputOverride>(std::move(inputs), model_->n());
  override_ = over.get();
  inputs_ = std::move(over);
  integrator_ = make_integrator(method, model_->space_ptr());
  finish_setup();
  start_links();
}

Simulator::~Simulator() = default;

void Simulator::finish_setup() {
  auto applied = std::make_unique<AppliedForces>(model_->n());
  applied_ = applied.get();
  disturbances_.add(std::move(applied));
  field_ = std::make_unique<ClosedLoop>(*model_, *inputs_, &disturbances_);
  check_ = TerminationCheck(termination_, *model_);
  make_hybrid();
  N_ = step_count(clock_.duration, clock_.step);
  if (clock_.log_stride == 0) clock_.log_stride = 1;
  check_on_manifold(x0_, "the initial state");
  x_ = x0_;
  x_prev_ = x0_;
  sampled_ = {Inputs(model_->n()), Actuation(model_->n()), ExternalForces(model_->n()),
              Accelerations(model_->n())};
  diagnostics_ = RunDiagnostics(model_->n());
  schema_ = std::make_unique<LogSchema>(model_->n());
  columns_.clear();
  column_widths_.clear();
  for (auto& c : model_channels(*model_)) add_columns(std::move(c));
  for (const auto& c : channels_) add_columns(source_channels(*c, true));
  for (const auto& d : disturbances_.stages())
    if (ChannelSource* c = d->channels()) add_columns(source_channels(*c, false));
  row_.assign(schema_->width(), 0.0);
}

void Simulator::make_hybrid() {
  hybrid_ = model_->any_free_flight() || has_ground_
                ? std::make_unique<HybridStep>(*model_, *integrator_, *field_)
                : nullptr;
  if (has_ground_) hybrid_->set_ground(ground_z_, termination_.stop, load_points_);
}

void Simulator::set_termination(const TerminationSpec& spec) {
  if (k_ != 0) throw std::logic_error("Simulator: set the termination before the first step");
  termination_ = spec;
  check_ = TerminationCheck(termination_, *model_);
  make_hybrid();
  start_links();
}

void Simulator::start_links() {
  if (hybrid_) hybrid_->start(time(), x_);
}

void Simulator::set_reference(std::shared_ptr<const Reference> reference) {
  if (!reference) throw std::invalid_argument("Simulator: no reference");
  reference_ = std::move(reference);
}

void Simulator::add_columns(std::unique_ptr<SampleChannels> c) {
  std::size_t width = 0;
  for (const ChannelGroup& g : c->groups()) width += schema_->width(g);
  schema_->append(c->groups());
  columns_.push_back(std::move(c));
  column_widths_.push_back(width);
}

void Simulator::add_disturbance(std::unique_ptr<Disturbance> d) {
  if (!d) throw std::invalid_argument("Simulator::add_disturbance: no disturbance");
  if (k_ != 0) throw std::logic_error("Simulator: add disturbances before the first step");
  if (ChannelSource* c = d->channels()) add_columns(source_channels(*c, false));
  disturbances_.add(std::move(d));
  row_.assign(schema_->width(), 0.0);
}

void Simulator::add_channels(std::unique_ptr<ChannelSource> channels) {
  if (!channels) throw std::invalid_argument("Simulator::add_channels: no channel source");
  if (k_ != 0) throw std::logic_error("Simulator: add channels before the first step");
  add_columns(source_channels(*channels, true));
  channels_.push_back(std::move(channels));
  row_.assign(schema_->width(), 0.0);
}

double Simulator::time_at(std::size_t k) const {
  // From the count, so no drift; the scenario's last step ends exactly at its duration.
  if (k < N_) return static_cast<double>(k) * clock_.step;
  return clock_.duration + static_cast<double>(k - N_) * clock_.step;
}

const char* failure_name(Failure f) {
  switch (f) {
    case Failure::none:
      return "";
    case Failure::singularity:
      return "singularity";
    case Failure::non_finite:
      return "non-finite";
    case Failure::interrupted:
      return "interrupted";
    case Failure::other:
      return "other";
  }
  return "";
}

namespace {
Failure failure_of(const std::exception& e) {
  if (dynamic_cast<const ControlOverflow*>(&e)) return Failure::non_finite;
  if (dynamic_cast<const ControlSingularity*>(&e)) return Failure::singularity;
  if (const auto* s = dynamic_cast<const SimulationError*>(&e)) return s->kind();
  return Failure::other;
}
}  // namespace

void Simulator::fail(std::string message, Failure kind) {
  status_ = Status::failed;
  error_ = std::move(message);
  failure_ = kind;
}

void Simulator::try_prime() {
  if (!prime_rotors_) return;
  try {
    prime();
  } catch (const std::exception&) {
    prime_rotors_ = true;  // the first step or sample tries again, and fails as a run
  }
}

void Simulator::prime() {
  prime_rotors_ = false;
  Inputs& u = sampled_.command;
  // From the scenario's own inputs, not through the override: an input held from an
  // earlier episode must not reach the rotors of this one (reset() is reproducible).
  InputSource& own = override_->inner();
  const State& xv = link_view(*model_, x_, view_);
  own.start_step(time(), xv);
  own.evaluate(time(), xv, u);
  for (std::size_t i = 0; i < model_->n(); ++i) {
    if (model_->rotor_x(i) == Model::npos) continue;
    const Mix m = model_->rotors(i)->mix(u.vehicles[i].f, u.vehicles[i].M);
    Eigen::Map<Vec4>(x_.data() + model_->rotor_x(i)) = m.T;
  }
}

bool Simulator::step() {
  const InUse use = claim();
  return step_once();
}

bool Simulator::step_once() {
  const double t = time_at(k_), t_next = time_at(k_ + 1);
  if (status_ == Status::ended) return false;  // the flight is over (flight())
  x_prev_ = x_;
  const std::size_t events_before = hybrid_ ? hybrid_->events().size() : 0;
  const std::size_t switches_before = hybrid_ ? hybrid_->switches() : 0;
  const HybridStep::GroundContact contact_before =
      hybrid_ ? hybrid_->ground_contact() : HybridStep::GroundContact{};
  // A failed step leaves the state (its modes with it) and the links' record as they were.
  const auto undo = [&] {
    x_ = x_prev_;
    if (!hybrid_) return;
    hybrid_->events().resize(events_before);
    hybrid_->set_switches(switches_before);
    hybrid_->set_ground_contact(contact_before);
  };
  try {
    if (prime_rotors_ && k_ == 0) {
      prime();
      x_prev_ = x_;
    }
    field_->start_step(t, x_);  // a hold samples here, at x_n (zero_order_hold.hpp)
    field_->record_next();
    if (hybrid_)
      hybrid_->step(t, t_next - t, x_);
    else
      integrator_->step(t, t_next - t, x_, *field_);
  } catch (const std::exception& e) {
    undo();
    fail(at_time(e.what(), t), failure_of(e));
    return false;
  }
  if (!x_.finite()) {
    undo();
    fail(at_time("the state became non-finite in the step starting", t), Failure::non_finite);
    return false;
  }
  // (17.4) A step integrates the rates of its start and stages, so an estimate would
  // pass its bound by up to what a step (or a hold's period) adds, and drift outward
  // along it: it is put back onto the bound here (docs/model.md §17).
  const bool bounded = field_->constrain(x_);
  // A step that reached the ground with termination.stop ends there.
  const bool stopped = hybrid_ && hybrid_->stopped();
  const double t_reached = stopped ? hybrid_->ground_contact().t : t_next;
  if (history_) history_->push(t_reached, x_);
  const ClosedLoop::Record& r = field_->record();
  diagnostics_.add(t_reached - t, x_prev_, r.f, r.M, r.tension, r.saturated, r.M_command);
  diagnostics_.reach(x_);
  if (bounded) diagnostics_.add_bounded(t_reached, t_reached - t);
  ++k_;
  status_ = k_ >= N_ ? Status::finished : Status::running;
  error_.clear();
  failure_ = Failure::none;
  if (stopped) {
    stopped_inside_ = true;
    t_stopped_ = t_reached;
  }
  judge(t);
  if (hook_) hook_(*this);
  return true;
}

void Simulator::judge(double t) {
  if (verdict_.result == FlightResult::completed && hybrid_ &&
      hybrid_->ground_contact().reached) {
    const HybridStep::GroundContact& c = hybrid_->ground_contact();
    verdict_ = {FlightResult::crashed, ground_reason(c.body, ground_z_, c.t), c.t};
  }
  if (verdict_.result == FlightResult::completed && check_.any()) {
    // State x at `at`, with the tensions of the step's first evaluation (at t): lost?
    const auto lost_at = [&](double at, const State& x) {
      double when = at;
      std::string why = check_.check(at, x, *reference_, t, field_->record().tension, when);
      if (why.empty()) return false;
      verdict_ = {FlightResult::lost, std::move(why), when};
      return true;
    };
    // The first step judges its start as well (its first evaluation is there): a limit
    // already passed at t = 0 was reported a step late, with the error after it.
    if (!(k_ == 1 && lost_at(t, x_prev_))) lost_at(time(), x_);
  }
  if (verdict_.result != FlightResult::completed && termination_.stop) status_ = Status::ended;
}

FlightOutcome Simulator::flight() const {
  if (status_ == Status::failed) {
    if (verdict_.result != FlightResult::completed) {  // lost first (stop: false), then failed
      FlightOutcome f = verdict_;
      f.reason += "; then the run failed: " + error_;
      return f;
    }
    return {FlightResult::failed, error_, time()};
  }
  if (verdict_.result != FlightResult::completed) return verdict_;
  return {FlightResult::completed, "", time()};
}

const std::vector<double>& Simulator::step_tensions() const {
  static const std::vector<double> none;
  return k_ == 0 ? none : field_->record().tension;
}

std::size_t Simulator::step(std::size_t count, const std::function<bool()>& interrupt) {
  const InUse use = claim();
  std::size_t taken = 0;
  while (taken < count && step_once())
    if ((++taken & 7) == 0 && interrupt && interrupt()) break;
  return taken;
}

bool Simulator::advance_to(double t) {
  // A target no run reaches stepped for ever (advance_to(inf)), and a NaN one returned at
  // once as if reached.
  if (!std::isfinite(t))
    throw std::invalid_argument("Simulator::advance_to: t must be finite, found " + number_text(t));
  if (t > time()) (void)step_count(t - time(), clock_.step);  // more steps than any run: refused
  const InUse use = claim();
  while (time() < t - 1e-9 * clock_.step)
    if (!step_once()) return false;
  return true;
}

bool Simulator::run(SampleSink* sink, const RunControl& control) {
  const InUse use = claim();
  const auto start = std::chrono::steady_clock::now();
  // A logged row evaluates the closed loop at the state the next step starts from, as
  // that step's first stage does: the stage takes the row's inputs (ClosedLoop::evaluate_all).
  const auto log_row = [&] { sink->write(sample_now()); };
  try {
    if (sink && k_ == 0) log_row();
    while (k_ < N_ && status_ != Status::ended) {
      const std::size_t k = k_;
      if (!step_once()) break;
      // The flight's end is logged: the last row is where it ended.
      const bool logged = sink && (k_ % clock_.log_stride == 0 || k_ == N_ ||
                                   status_ == Status::ended);
      if (logged) log_row();
      if (control.progress && (k & 1023) == 0)
        control.progress->store(static_cast<double>(k) / static_cast<double>(N_));
      if ((control.stop && (k & 63) == 0 && control.stop->load(std::memory_order_relaxed)) ||
          (control.interrupt && (k & 7) == 0 && control.interrupt())) {
        if (sink && !logged) sink->write(sample_now());  // the last state reached
        fail(at_time("interrupted", time()), Failure::interrupted);
        break;
      }
    }
  } catch (const SimulationError& e) {
    fail(e.what(), e.kind());
  }
  field_->forget_inputs();
  wall_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (control.progress) control.progress->store(1.0);
  return status_ != Status::failed;
}

void Simulator::reset() {
  const InUse use = claim();
  if (make_inputs_) {
    ControllerParts parts = make_inputs_();
    law_ = parts.law;
    auto over = std::make_unique<InputOverride>(std::move(parts.inputs), model_->n());
    over->take_settings(*override_);
    override_ = over.get();
    inputs_ = std::move(over);
    if (controller_channels_ && parts.channels) controller_channels_->follow(*parts.channels);
    field_ = std::make_unique<ClosedLoop>(*model_, *inputs_, &disturbances_);
    make_hybrid();
  }
  field_->forget_inputs();
  x_ = x0_;
  k_ = 0;
  status_ = Status::running;
  verdict_ = {};
  stopped_inside_ = false;
  error_.clear();
  failure_ = Failure::none;
  wall_seconds_ = 0.0;
  diagnostics_.clear();
  if (history_) history_->clear(0.0, x0_);
  // Only a scenario's run is primed: a library user's initial state holds its thrusts.
  prime_rotors_ = make_inputs_ && model_->any_lagged_rotors();
  try_prime();
  start_links();
}

std::vector<std::string> scenario_warnings(const Scenario& s, const Model& model) {
  std::vector<std::string> w;
  std::string stride;
  log_stride(s, &stride);
  if (!stride.empty()) w.push_back(stride);
  if (std::string r = reference_warning(s.reference); !r.empty()) w.push_back(std::move(r));
  for (std::string& g : attitude_gain_warnings(s.controller, model)) w.push_back(std::move(g));
  if (s.has_sensing && s.sensing.delay >= s.duration)
    w.push_back("sensing.delay = " + number_text(s.sensing.delay) +
                " s is not below the duration " + number_text(s.duration) +
                " s: the law sees the initial state for the whole run (docs/model.md §11)");
  return w;
}

std::vector<std::string> Simulator::warnings() const {
  std::vector<std::string> w = scenario_warnings_;
  for (std::string& d : diagnostics_.warnings(*model_, inverted_)) w.push_back(std::move(d));
  if (point_law_on_body_)
    w.push_back(
        "the formation controller flies the rigid-body load as a point at its centre: its "
        "attachment points are taken for the centre and its attitude is not controlled "
        "(docs/model.md §15)");
  for (std::string& c : cable_warnings()) w.push_back(std::move(c));
  if (const SolveTimes* s = inputs_ ? inputs_->allocation_times() : nullptr; s && s->softened())
    w.push_back("the force allocation was softened in " + std::to_string(s->softened()) +
                " of its " + std::to_string(s->count()) +
                " solves: no link forces within its bounds gave the desired wrench, so the "
                "nearest that did were applied, missing it by up to " +
                number_text(s->max_residual()) +
                " (alloc_slack, the residual |P mu - b| in N and N m; docs/model.md (19.6)), "
                "held off it by " +
                allocation_bound_keys(s->softened_bounds()) +
                ": the load does not track as the law intends there");
  return w;
}

void Simulator::start_controller_states(State& x) const {
  multilift::start_controller_states(controller_, *model_, x);
}

void Simulator::set_state(const State& x) {
  const InUse use = claim();
  if (x.space().coordinates() != model_->space().coordinates() || x.n() != model_->n())
    throw std::invalid_argument("Simulator: the state is not of the model's state space");
  check_on_manifold(x, "the state set");
  for (std::size_t i = 0; i < model_->n(); ++i)
    if (model_->free_flight(i) && !model_->link(i).takes_mode(x.mode(model_->link_mode(i))))
      throw std::invalid_argument("Simulator: vehicle " + std::to_string(i + 1) + "'s link (" +
                                  model_->link(i).type() + ") has no mode " +
                                  std::to_string(x.mode(model_->link_mode(i))) +
                                  " (docs/model.md §13-14)");
  x_ = x;
  field_->forget_inputs();
  prime_rotors_ = false;                      // the state given holds the rotor thrusts
  if (history_) history_->clear(time(), x_);  // a delayed measurement starts from here
}

RunOutcome Simulator::outcome() const {
  const FlightOutcome f = flight();
  RunOutcome out{f.result == FlightResult::completed,
                 f.reason,
                 k_,
                 time(),
                 x_,
                 wall_seconds_,
                 diagnostics_.figures(),
                 warnings(),
                 cable_events(),
                 f,
                 std::nullopt};
  if (const SolveTimes* times = inputs_ ? inputs_->allocation_times() : nullptr)
    out.allocation_times = *times;
  return out;
}

std::span<const double> Simulator::sample() {
  const InUse use = claim();
  return sample_now();
}

std::span<const double> Simulator::sample_now() {
  const double t = time();
  const Model& model = *model_;
  double* p = row_.data();
  try {
    if (prime_rotors_ && k_ == 0) prime();
    field_->start_step(t, x_);  // the row at a sample instant shows the new sample
    // Free links: the direction and its rate as the controller sees them (link_view).
    const State& xv = link_view(model, x_, view_);
    {
      const ClosedLoop::Evaluation& e = field_->evaluate_all(t, x_);
      sampled_.command = e.command;
      sampled_.actuation = e.actuation;
      sampled_.forces = e.forces;
      sampled_.accelerations = e.accelerations;
    }
    sampled_.acting = &sampled_inputs();
    const Instant instant{t, model, x_, xv, sampled_, *reference_};
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      columns_[k]->write(instant, p);
      p += column_widths_[k];
    }
  } catch (const SimulationError&) {
    throw;
  } catch (const std::exception& e) {
    throw SimulationError(at_time(e.what(), t), failure_of(e));
  }
  // A finite state can still log an overflow (an energy of 1e400 J): no row holds one.
  double sum = 0.0;
  for (double v : row_) sum += v * 0.0;  // NaN for any inf or NaN, else 0
  if (sum != 0.0) {
    std::size_t k = 0;
    while (k < row_.size() && std::isfinite(row_[k])) ++k;
    throw SimulationError(
        at_time("the logged quantity " + schema_->columns()[k] + " is not finite (" +
                    (std::isnan(row_[k]) ? std::string("nan")
                     : row_[k] > 0       ? "inf"
                                         : "-inf") +
                    "): the magnitudes of the scenario overflow double precision",
                t),
        Failure::non_finite);
  }
  return {row_.data(), row_.size()};
}

}  // namespace multilift

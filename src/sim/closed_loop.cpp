#include "multilift/sim/closed_loop.hpp"

#include <bit>
#include <cstdint>
#include <cstring>

namespace multilift {

ClosedLoop::ClosedLoop(const Model& model, InputSource& inputs, DisturbancePipeline* disturbances)
    : model_(model),
      inputs_(inputs),
      disturbances_(disturbances),
      u_(model.n()),
      act_(model.n()),
      F_(model.n()),
      rec_{std::vector<double>(model.n(), 0.0), std::vector<double>(model.n(), 0.0),
           std::vector<double>(model.n(), 0.0), std::vector<char>(model.n(), 0),
           std::vector<double>(model.n(), 0.0)},
      all_{Inputs(model.n()), Actuation(model.n()), ExternalForces(model.n()),
           Accelerations(model.n())} {}

const State& ClosedLoop::inputs_at(double t, const State& x, Inputs& u) {
  // What the inputs are given: x, with each free link's direction and rate as the
  // controller sees them (link_view). It, not x, decides whether the inputs kept are
  // those of this instant: a step's end that resets a slack link's stored direction
  // (hold_directions) leaves the view as it was, and asking the inputs again there would
  // have a law with memory (an allocation's smoothing, warm start or barrier) solve
  // twice at one instant.
  const State& seen = model_.any_free_flight() ? link_view(model_, x, view_) : x;
  // Compared bit for bit: a time or a view that differs in any digit (or in a mode) is
  // asked again.
  const bool known =
      known_ && std::bit_cast<std::uint64_t>(t) == std::bit_cast<std::uint64_t>(known_t_) &&
      seen.space().coordinates() == known_x_.space().coordinates() &&
      std::memcmp(seen.data(), known_x_.data(), seen.space().coordinates() * sizeof(double)) == 0 &&
      seen.modes() == known_x_.modes();
  known_ = false;
  const bool reapply = reapply_;
  reapply_ = false;
  if (known && (!reapply || inputs_.reapply(seen, all_.command)))
    u = all_.command;
  else
    inputs_.evaluate(t, seen, u);
  return seen;
}

void ClosedLoop::start_step(double t, const State& x) {
  if (inputs_.start_step(t, model_.any_free_flight() ? link_view(model_, x, view_) : x))
    known_ = false;
}

const ClosedLoop::Evaluation& ClosedLoop::evaluate_all(double t, const State& x) {
  Evaluation& e = all_;
  const State& seen = inputs_at(t, x, e.command);  // the kept inputs, when they are at (t, x)
  known_t_ = t;
  known_x_ = seen;
  known_ = true;
  if (disturbances_)
    disturbances_->evaluate(t, x, e.forces);
  else
    e.forces.clear();
  e.acting = &actuate(model_, x, e.command, e.actuation, nullptr);
  forward_dynamics(model_, x, *e.acting, e.forces, e.accelerations);
  return e;
}

// The controller's states move at the rates its inputs came with, or stay (docs/model.md
// §17): the model's field leaves their slots, after all of its own, to this.
void ClosedLoop::controller_rates(const Inputs& u, double* f) const {
  const StateSpace& s = model_.space();
  if (!s.has_controller_states()) return;
  const std::size_t a = s.controller_a(), count = s.algebra() - a;
  for (std::size_t k = 0; k < count; ++k) f[a + k] = u.rates.size() == count ? u.rates[k] : 0.0;
}

void ClosedLoop::evaluate(double t, const State& x, double* f) {
  inputs_at(t, x, u_);
  if (disturbances_) disturbances_->evaluate(t, x, F_);
  const Inputs& acting = actuate(model_, x, u_, act_, f);
  if (record_) {
    vector_field(model_, x, acting, F_, f, rec_.tension.data());
    for (std::size_t i = 0; i < model_.n(); ++i) {
      const VehicleInput& a = acting.vehicles[i];
      rec_.f[i] = a.thrust_is_vector ? a.u.norm() : a.f;
      rec_.M[i] = a.thrust_is_vector ? 0.0 : a.M.norm();
      rec_.saturated[i] = model_.any_rotors() && act_.saturated[i];
      const VehicleInput& c = u_.vehicles[i];
      rec_.M_command[i] = c.thrust_is_vector ? 0.0 : c.M.norm();
    }
    record_ = false;
  } else {
    vector_field(model_, x, acting, F_, f);
  }
  controller_rates(u_, f);
}

}  // namespace multilift

#include "multilift/control/geometric_controller.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "law_kernel.hpp"
#include "load_observer.hpp"

#include "multilift/model/dynamics.hpp"

namespace multilift {

GeometricController::GeometricController(const Model& model, ControllerConfig config,
                                         std::shared_ptr<const Reference> reference,
                                         std::shared_ptr<const Model> keep)
    : keep_(std::move(keep)),
      model_(model),
      config_(std::move(config)),
      reference_(std::move(reference)) {
  if (!reference_) throw std::invalid_argument("GeometricController: no reference trajectory");
  validate(config_, model_.n());
  kernel_ = detail::make_law_kernel(model_, config_, *reference_);
  out_.vehicles.resize(model_.n());
}

GeometricController::~GeometricController() = default;

const SolveTimes* GeometricController::allocation_times() const {
  return kernel_->allocation_times();
}

bool GeometricController::constrain(State& x) {
  return config_.has_integral && kernel_->bound_estimates(x);
}

void GeometricController::compute(double t, const State& x, ControlOutput& out) {
  solve(t, x, out, true);
}

void GeometricController::recall_allocation(const GeometricController& flying, bool before_last) {
  kernel_->recall_allocation(*flying.kernel_, before_last);
}

void GeometricController::solve(double t, const State& x, ControlOutput& out, bool everything) {
  const std::size_t n = model_.n();
  if (x.n() != n)
    throw std::invalid_argument("GeometricController: the state has " + std::to_string(x.n()) +
                                " vehicles, the model " + std::to_string(n));
  out.vehicles.resize(n);
  kernel_->solve(t, x, out, everything);
}

void GeometricController::evaluate(double t, const State& x, Inputs& u) {
  solve(t, x, out_, false);  // the inputs need f_i, M_i and u_i only
  if (u.vehicles.size() != model_.n()) u.vehicles.resize(model_.n());
  for (std::size_t i = 0; i < model_.n(); ++i) {
    VehicleInput& ui = u.vehicles[i];
    const VehicleControl& v = out_.vehicles[i];
    ui.f = v.f;
    ui.M = v.M;
    ui.thrust_is_vector = config_.model == AttitudeModel::simplified;
    ui.u = v.u;
  }
  // The rates of the controller's states, in the order of controller_blocks(), as many
  // as the state has.
  const StateSpace& space = model_.space();
  if (!space.has_controller_states()) return;
  u.rates.resize(space.algebra() - space.controller_a());
  double* r = u.rates.data();
  if (config_.has_integral) r = kernel_->integral_rates(r);
  if (config_.has_observer)  // (18.2), with the thrusts just commanded
    r = detail::put_vec(
        r, detail::momentum_rate(model_, x, out_, config_.model == AttitudeModel::simplified));
  if (r != u.rates.data() + u.rates.size())
    throw std::logic_error("GeometricController: the state's controller blocks are not the law's");
}

}  // namespace multilift

#include "multilift/control/geometric_controller.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <stdexcept>
#include <string>
#include "attitude_law.hpp"
#include "formation_law.hpp"

#include "multilift/model/dynamics.hpp"

namespace multilift {

struct GeometricController::Workspace {
  detail::FormationJets jets;
  std::vector<detail::AttitudeJets> attitude;
  // The time of the reference jets in `jets`: they depend on t alone, and the stages of a
  // step share times (t + h/2 twice, t + h with the next step's first), so half of the
  // evaluations find them made. Compared bit for bit (-0 is not 0 to sin); false: none.
  std::uint64_t reference_t = 0;
  bool has_reference = false;
  explicit Workspace(std::size_t n) : jets(n), attitude((n + detail::lanes - 1) / detail::lanes) {}
};

GeometricController::GeometricController(const Model& model, ControllerConfig config,
                                         std::shared_ptr<const Reference> reference,
                                         std::shared_ptr<const Model> keep)
    : keep_(std::move(keep)),
      model_(model),
      config_(std::move(config)),
      reference_(std::move(reference)) {
  if (!reference_) throw std::invalid_argument("GeometricController: no reference trajectory");
  validate(config_, model_.n());
  ws_ = std::make_unique<Workspace>(model_.n());
  set_b1(0.0);
  out_.vehicles.resize(model_.n());
}

GeometricController::~GeometricController() = default;

void GeometricController::compute(double t, const State& x, ControlOutput& out) {
  solve(t, x, out, true);
}

void GeometricController::solve(double t, const State& x, ControlOutput& out, bool everything) {
  const std::size_t n = model_.n();
  if (x.n() != n)
    throw std::invalid_argument("GeometricController: the state has " + std::to_string(x.n()) +
                                " vehicles, the model " + std::to_string(n));
  out.vehicles.resize(n);
  detail::FormationJets& J = ws_->jets;
  const auto t_bits = std::bit_cast<std::uint64_t>(t);
  if (!ws_->has_reference || t_bits != ws_->reference_t) {
    ws_->has_reference = false;  // until made whole: set_reference_jets may throw
    detail::set_reference_jets(config_, *reference_, t, J);
    ws_->reference_t = t_bits;
    ws_->has_reference = true;
  }
  detail::solve_closed_loop(model_, config_, x, J);
  const bool exact = config_.feedforward == Feedforward::exact;
  if (everything) {
    out.y_d = J.Yd.value();
    out.e_y = x.y() - out.y_d;
    out.e_ydot = x.y_dot() - J.Yd_dot.value();
    out.F_d = J.F_d.value();
  }
  detail::for_each_vehicle(n, [&](std::size_t i, auto l) {
    VehicleControl& v = out.vehicles[i];
    if (everything) {
      v.q_d = detail::value_of(J.q_d, i, l);
      v.omega_d = detail::value_of(J.omega_d, i, l);
      v.omega_d_dot = exact ? detail::value_of(J.omega_d_dot, i, l) : Vec3::Zero();
      v.e_q = detail::value_of(J.e_q, i, l);
      v.e_omega = detail::value_of(J.e_omega, i, l);
      v.mu = detail::value_of(J.mu, i, l);
    }
    v.u = detail::value_of(J.u, i, l);
    if (config_.model != AttitudeModel::full) {
      v.R_c = Mat3::Identity();
      v.Omega_c.setZero();
      v.Omega_c_dot.setZero();
      v.e_R.setZero();
      v.e_Omega.setZero();
      v.f = v.u.norm();
      v.M.setZero();
    }
  });
  if (config_.model == AttitudeModel::full) {
    if (config_.b1_rate != 0.0) set_b1(t);  // without turning it is set once, a constant
    detail::attitude_laws(config_.gains, model_, x, J.u, config_.b1_rate == 0.0, exact,
                          ws_->attitude, out.vehicles);
  }
}

void GeometricController::set_b1(double t) {
  const std::size_t n = model_.n();
  if (config_.b1.size() < n) return;  // the simplified model has none
  for (std::size_t p = 0; p < ws_->attitude.size(); ++p)
    for (std::size_t l = 0; l < detail::lanes; ++l)  // a repeated lane repeats the last vehicle
      ws_->attitude[p].b1.set_lane(
          l, detail::turning_about_e3(config_.b1[std::min(detail::lanes * p + l, n - 1)],
                                      config_.b1_rate, t));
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
}

}  // namespace multilift

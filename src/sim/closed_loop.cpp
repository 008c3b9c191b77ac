#include "multilift/sim/closed_loop.hpp"

namespace multilift {

ClosedLoop::ClosedLoop(const Model& model, InputSource& inputs, DisturbancePipeline* disturbances)
    : model_(model),
      inputs_(inputs),
      disturbances_(disturbances),
      u_(model.n()),
      act_(model.n()),
      F_(model.n()),
      rec_{std::vector<double>(model.n(), 0.0), std::vector<double>(model.n(), 0.0),
           std::vector<double>(model.n(), 0.0), std::vector<char>(model.n(), 0)} {}

void ClosedLoop::evaluate(double t, const State& x, double* f) {
  inputs_.evaluate(t, model_.any_cables() ? link_view(model_, x, view_) : x, u_);
  if (disturbances_) disturbances_->evaluate(t, x, F_);
  const Inputs& acting = actuate(model_, x, u_, act_, f);
  if (record_) {
    vector_field(model_, x, acting, F_, f, rec_.tension.data());
    for (std::size_t i = 0; i < model_.n(); ++i) {
      const VehicleInput& a = acting.vehicles[i];
      rec_.f[i] = a.thrust_is_vector ? a.u.norm() : a.f;
      rec_.M[i] = a.thrust_is_vector ? 0.0 : a.M.norm();
      rec_.saturated[i] = model_.any_rotors() && act_.saturated[i];
    }
    record_ = false;
  } else {
    vector_field(model_, x, acting, F_, f);
  }
}

}  // namespace multilift

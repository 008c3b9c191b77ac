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
           std::vector<double>(model.n(), 0.0), std::vector<char>(model.n(), 0)} {}

void ClosedLoop::know_inputs(double t, const State& x, const Inputs& u) {
  known_t_ = t;
  known_x_ = x;
  known_u_ = u;
  known_ = true;
}

void ClosedLoop::evaluate(double t, const State& x, double* f) {
  // Compared bit for bit: a time or a state that differs in any digit is asked again.
  const bool known =
      known_ && std::bit_cast<std::uint64_t>(t) == std::bit_cast<std::uint64_t>(known_t_) &&
      x.space().coordinates() == known_x_.space().coordinates() &&
      std::memcmp(x.data(), known_x_.data(), x.space().coordinates() * sizeof(double)) == 0;
  known_ = false;
  if (known)
    u_ = known_u_;
  else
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

#include "multilift/sim/open_loop.hpp"

#include <stdexcept>

namespace multilift {

void OpenLoop::evaluate(double, const State&, Inputs& u) {
  u = u_;
}

std::unique_ptr<InputSource> make_input_source(const Scenario& s, const Model& model) {
  if (s.controller.type != "open-loop")
    throw std::invalid_argument("unknown controller type '" + s.controller.type + "'");
  Inputs u(model.n());
  u.F_ext_load = s.payload.external_force;
  for (std::size_t i = 0; i < model.n(); ++i) {
    const auto& ol = s.controller.open_loop;
    u.vehicles[i].f = i < ol.thrust.size() ? ol.thrust[i] : 0.0;
    u.vehicles[i].M = i < ol.moment.size() ? ol.moment[i] : Vec3::Zero();
    u.vehicles[i].F_ext = s.vehicles[i].external_force;
  }
  return std::make_unique<OpenLoop>(std::move(u));
}

std::unique_ptr<Reference> make_reference(const Scenario& s) {
  return std::make_unique<HoverReference>(s.payload.position);
}

}  // namespace multilift

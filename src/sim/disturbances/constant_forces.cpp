// Constant external forces on the load and on the vehicles, from `payload.external_force`
// and `vehicles[i].external_force`, and a constant moment on a rigid-body load from
// `payload.external_moment` (body frame).
#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/scenario.hpp"

namespace multilift {

void ConstantForces::add(double, const State&, ExternalForces& F) {
  F.load += load_;
  F.load_moment += load_moment_;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) F.vehicles[i] += vehicles_[i];
}

std::unique_ptr<Disturbance> make_constant_forces(const Scenario& s, const Model&) {
  bool any = !s.payload.external_force.isZero(0.0) || !s.payload.external_moment.isZero(0.0);
  std::vector<Vec3> vehicles;
  for (const VehicleSpec& v : s.vehicles) {
    vehicles.push_back(v.external_force);
    any = any || !v.external_force.isZero(0.0);
  }
  if (!any) return nullptr;
  return std::make_unique<ConstantForces>(s.payload.external_force, std::move(vehicles),
                                          s.payload.external_moment);
}

}  // namespace multilift

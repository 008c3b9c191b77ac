#include "multilift/model/actuation.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace multilift {

const Inputs& actuate_rotors(const Model& model, const State& x, const Inputs& u, Actuation& act,
                             double* field) {
  const std::size_t n = model.n();
  if (act.applied.vehicles.size() != n) act = Actuation(n);
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleInput& c = u.vehicles[i];
    VehicleInput& a = act.applied.vehicles[i];
    a = c;
    const Rotors* rotors = model.rotors(i);
    if (!rotors) continue;
    const RotorParameters& p = rotors->parameters();
    if (c.thrust_is_vector) {
      if (rotors->lagged())
        throw std::invalid_argument("vehicle " + std::to_string(i + 1) +
                                    ": the simplified model has no rotors to lag");
      const double norm = c.u.norm();
      const double limited = std::clamp(norm, 4.0 * p.thrust_min, 4.0 * p.thrust_max);
      act.saturated[i] = limited != norm;
      // A thrust below the least the rotors give points up (-e3) when it has no direction.
      a.u = norm > 0.0 ? Vec3(c.u * (limited / norm)) : Vec3(-limited * e3);
      a.f = limited;
      act.commanded[i] = act.thrusts[i] = Vec4::Constant(limited / 4.0);
      continue;
    }
    const Mix mix = rotors->mix(c.f, c.M);
    act.commanded[i] = mix.T;
    if (rotors->lagged()) {
      const Vec4 T = rotor_thrusts(model, x, i);
      act.thrusts[i] = T;
      if (field)
        Eigen::Map<Vec4>(field + model.rotor_a(i)) =
            (mix.T - T) / p.time_constant;  // Ṫ = (T_c - T)/τ
      rotors->unmix(T, a.f, a.M);
    } else {
      act.thrusts[i] = mix.T;
      a.f = mix.f;
      a.M = mix.M;
    }
    // A lagged rotor only approaches a limit, so saturation is judged on the command.
    act.saturated[i] = mix.saturated;
  }
  return act.applied;
}

}  // namespace multilift

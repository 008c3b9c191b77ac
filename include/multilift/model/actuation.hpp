#pragma once
// What acts on each vehicle, from what its controller commands (docs/model.md §8).
// Without rotors the command acts as it is, as in the paper. With rotors the mixer maps
// (f_i, M_i) to four rotor thrusts within their limits (rotors.hpp); when the motors
// lag, the thrusts T_i are part of the state and follow the mixed command T_c,
//
//   Ṫ_i = (T_c,i - T_i) / τ_i,
//
// and the thrust and moment that act are A T_i. In the simplified model (a thrust
// vector u_i, no attitude) only the magnitude is limited: |u_i| ∈ [4 T_min, 4 T_max].
#include <vector>

#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

struct Actuation {
  Inputs applied;               // what acts
  std::vector<Vec4> commanded;  // T_c of each vehicle with rotors (zero for the others)
  std::vector<Vec4> thrusts;    // the rotor thrusts that act
  std::vector<char> saturated;  // a rotor at a limit or the command cut down to fit

  Actuation() = default;
  explicit Actuation(std::size_t n)
      : applied(n), commanded(n, Vec4::Zero()), thrusts(n, Vec4::Zero()), saturated(n, 0) {}
};

// What acts for the command u at x: u itself when no vehicle has rotors (`act` is then
// left as it is), else act.applied, with `act` filled. If `field` is not null, also
// writes Ṫ_i of every lagged vehicle into it (the algebra layout of model.space()).
// Throws std::invalid_argument for a lagged vehicle in the simplified model, which has
// no rotors to lag. Allocates nothing once `act` is sized.
const Inputs& actuate_rotors(const Model& model, const State& x, const Inputs& u, Actuation& act,
                             double* field);
// Inline, for the integrators' stages of a run without rotors.
inline const Inputs& actuate(const Model& model, const State& x, const Inputs& u, Actuation& act,
                             double* field) {
  return model.any_rotors() ? actuate_rotors(model, x, u, act, field) : u;
}

// The rotor thrusts of vehicle i in the state (lagged vehicles only).
inline Eigen::Map<const Vec4> rotor_thrusts(const Model& model, const State& x, std::size_t i) {
  return Eigen::Map<const Vec4>(x.data() + model.rotor_x(i));
}

}  // namespace multilift

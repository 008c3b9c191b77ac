#pragma once
// The attitude law (27)–(30) for one vehicle, given the jet of its desired force u_i.
#include "jet.hpp"
#include "multilift/control/controller_config.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/model/state.hpp"

namespace multilift::detail {

// Fills R_c, Ω_c, Ω̇_c (exact from the jets of u_i and b_1i, or zero without
// feedforward), e_R, e_Ω, f and M of `out`. Throws ControlSingularity where (27) or
// (28) is undefined.
// R, Omega: the vehicle's attitude R_i and body rate Ω_i; b1_constant: b1 has no
// derivatives (b1_rate = 0).
void attitude_law(const Gains& k, const Mat3& J_i, const Mat3& R, const Vec3& Omega, const JVec& u,
                  const JVec& b1, bool b1_constant, bool exact_feedforward, std::size_t vehicle,
                  VehicleControl& out);

}  // namespace multilift::detail

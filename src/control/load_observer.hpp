#pragma once
// The disturbance observer of a point load (docs/model.md §18): a first-order estimate of
// the net external force on the load from the measured state and the thrusts the law
// commands, by the momentum of (5), so that no acceleration is differentiated.
#include "multilift/control/controller_config.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift::detail {

// (18.1) p = M_q ẏ, with M_q (8) of the model's masses (the law's, its estimates) at x;
// a vehicle whose cable is slack in x (link_free) is left out, here and in (18.2).
Vec3 load_momentum(const Model& model, const State& x);

// (18.3) F̂_y = bandwidth (p - p̂), p̂ the observer's state at x.data() + p_hat_x.
Vec3 observed_force(const Model& model, const ObserverGains& o, const State& x,
                    std::size_t p_hat_x);

// (18.2) The rate of p̂: the rate (5) gives p without a disturbance, plus F̂_y, with the
// thrust vectors the law commands in `out` (u_i in the simplified model, -f_i R_i e3 on
// the measured attitude in the full one, f_i as the mixer of a vehicle with rotors makes
// it within their limits).
Vec3 momentum_rate(const Model& model, const State& x, const ControlOutput& out, bool simplified);

}  // namespace multilift::detail

#pragma once
// The formation law (12)–(26) of the simplified model, evaluated on jets along its own
// closed loop, so that q_id, ω_id, ω̇_id and u_i come with their exact time derivatives.
#include <vector>

#include "jet.hpp"
#include "multilift/control/controller_config.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference.hpp"

namespace multilift::detail {

struct FormationJets {
  // Along the simplified closed loop from the current state: load position, link
  // directions and link angular velocities.
  JVec Y;
  std::vector<JVec> Q, W;
  // y_d, ẏ_d, ÿ_d; and q_id(t) in the inertial mode, which does not depend on the state.
  JVec Yd, Yd_dot, Yd_ddot;
  std::vector<JVec> q_d_given;

  // Results of a pass.
  JVec F_d, sum_mu, y_ddot;
  std::vector<JVec> q_d, omega_d, omega_d_dot, e_q, e_omega, mu, omega_dot, u;

  explicit FormationJets(std::size_t n);
};

// Jet of Rz(rate·t) v₀, a vector turning about e3 (inertial q_id(t), b_1i(t)).
JVec turning_about_e3(const Vec3& v0, double rate, double t);

// Sets the reference jets and, in the inertial mode, the jets of q_id(t).
void set_reference_jets(const ControllerConfig& c, const Reference& ref, double t,
                        FormationJets& J);

// One evaluation of (15)–(24) on the current state jets: everything the closed loop
// needs. Throws ControlSingularity where (17) or (21) is undefined.
void formation_pass(const Model& model, const ControllerConfig& c, FormationJets& J);

// The control forces u_i, (12), (25), (26), from the results of a pass.
void control_forces(const Model& model, FormationJets& J);

// Makes the state jets those of the simplified closed loop through x: repeats passes,
// each fixing at least one more Taylor coefficient, until nothing the outputs use
// changes, then computes u_i. The results are then exact to the orders the attitude
// law needs: u_i to order 2, ω_id to order 1.
void solve_closed_loop(const Model& model, const ControllerConfig& c, const State& x,
                       FormationJets& J);

}  // namespace multilift::detail

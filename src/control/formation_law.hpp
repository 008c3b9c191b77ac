#pragma once
// The formation law (12)–(26) of the simplified model, evaluated on jets along its own
// closed loop, so that q_id, ω_id, ω̇_id and u_i come with their exact time derivatives.
#include <array>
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

  // The law's quantities (coefficients to the orders solve_closed_loop states).
  JVec F_d, sum_mu, y_ddot;
  std::vector<JVec> q_d, omega_d, omega_d_dot, e_q, e_omega, mu, omega_dot, u;

  // Intermediates, kept between the orders of one evaluation: the frame (17) and its
  // norms, the adjugate solve of (21), and per link the factors of (19)/(21) and (24).
  JVec s_d, F_over, Fxs, Fxs_over, col1, col2, col3, lambda;
  Jet F_dot_F, F_norm, Fxs_dot_Fxs, Fxs_norm;
  // The bounded load error σ(e_y) of controller.error_bound, and its factors.
  JVec E_y, E_sat;
  Jet sat_w, sat_r;
  Jet a, b, c, d, e, f, A, B, C, D, E, F, det;
  std::vector<Jet> along, q_dot_omega_d, q_dot_omega_d_dot;
  std::vector<JVec> dq_d, q_dot;

  // A formation changing in time: the jets of r_id(t), and per link the factor
  // 1/((r_id·e3)|Σ r_jd|) of (19) and its product with F_d·q_i.
  std::vector<JVec> r_d;
  std::vector<Jet> inv_den, mu_scale;
  // A formation fixed in the frame: the factor 1/((r_id·e3)|Σ r_jd|) of (19).
  std::vector<double> mu_factor;
  std::vector<std::array<Vec3, 8>> r_d_series;  // scratch of formation_at

  explicit FormationJets(std::size_t n);
};

// Jet of Rz(rate·t) v₀, a vector turning about e3 (inertial q_id(t), b_1i(t)).
JVec turning_about_e3(const Vec3& v0, double rate, double t);

// Sets the reference jets and, in the inertial mode, the jets of q_id(t).
void set_reference_jets(const ControllerConfig& c, const Reference& ref, double t,
                        FormationJets& J);

// The control forces u_i, (12), (25), (26), from the results of a pass.
void control_forces(const Model& model, FormationJets& J);

// Makes the state jets those of the simplified closed loop through x and evaluates
// (15)–(26) along it, order by order: the coefficient k + 1 of the state follows from
// the coefficients <= k of the law, so one sweep over the orders computes every
// coefficient once (docs/model.md, "Feedforward"). The results are exact to the orders
// the outputs use: y to order 5, F_d and q_id to 4, μ_i and ÿ to 3, ω_id to 3, ω̇_id,
// ω̇_i and u_i to 2 (the attitude law needs u_i to order 2, ω_id to order 1). Throws
// ControlSingularity where (17) or (21) is undefined, ControlOverflow when the terms
// are not finite.
void solve_closed_loop(const Model& model, const ControllerConfig& c, const State& x,
                       FormationJets& J);

}  // namespace multilift::detail

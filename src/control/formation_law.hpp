#pragma once
// The formation law (12)–(26) of the simplified model, evaluated on jets along its own
// closed loop, so that q_id, ω_id, ω̇_id and u_i come with their exact time derivatives.
#include <array>
#include <type_traits>
#include <utility>
#include <vector>

#include "jet.hpp"
#include "multilift/control/controller_config.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference.hpp"

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {

struct FormationJets {
  // Along the simplified closed loop from the current state: the load position, and per
  // group ("pair") of vehicles (lanes·p + l, l < lanes; jet.hpp, Lanes) the link
  // directions and angular velocities. Where n is not a multiple of lanes, the last
  // group's spare lanes repeat vehicle n - 1 and are left out of every sum.
  JVec Y;
  std::vector<LJVec> Q, W;
  // y_d, ẏ_d, ÿ_d; and q_id(t) in the inertial mode, which does not depend on the state.
  JVec Yd, Yd_dot, Yd_ddot;
  std::vector<LJVec> q_d_given;

  // The law's quantities (coefficients to the orders solve_closed_loop states); the links'
  // per pair of vehicles.
  JVec F_d, sum_mu, y_ddot;
  std::vector<LJVec> q_d, omega_d, omega_d_dot, e_q, e_omega, mu, omega_dot, u;

  // Intermediates, kept between the orders of one evaluation: the frame (17) and its
  // norms, the adjugate solve of (21), and per pair the factors of (19)/(21) and (24).
  JVec s_d, F_over, Fxs, Fxs_over, col1, col2, col3, lambda;
  Jet F_dot_F, F_norm, Fxs_dot_Fxs, Fxs_norm;
  Reciprocal F_norm_r, Fxs_norm_r, det_r, sat_r_r;
  // The bounded load error σ(e_y) of controller.error_bound, and its factors.
  JVec E_y, E_sat;
  Jet sat_w, sat_r;
  Jet a, b, c, d, e, f, A, B, C, D, E, F, det;
  std::vector<LJet> along, q_dot_omega_d, q_dot_omega_d_dot;
  std::vector<LJVec> dq_d, q_dot;

  // A formation changing in time: the jets of r_id(t), and per pair the factor
  // 1/((r_id·e3)|Σ r_jd|) of (19) and its product with F_d·q_i.
  std::vector<LJVec> r_d;
  std::vector<LJet> inv_den, mu_scale;
  std::vector<std::array<Vec3, 8>> r_d_series;  // scratch of formation_at
  // Per pair: r_id, 1/((r_id·e3)|Σ r_jd|) of (19) (0 in a repeated lane), m_i l_i, m_i/m_y.
  std::vector<LVec> r;
  struct Factors {
    Lanes mu_factor{}, ml{}, m_over_my{}, sign{};
  };
  std::vector<Factors> factors;
  double inv_m_y = 0.0;        // 1/m_y of (13)
  bool any_inverted = false;   // Remark 2: sign is -1 in the lanes of vehicles below
  std::vector<JVec> r_d_jets;  // r_id(t) per vehicle

  explicit FormationJets(std::size_t n);
  std::size_t vehicles() const { return n_; }

 private:
  std::size_t n_;
};

// Vehicle i's value of a quantity held per pair, i in lane l.
template <std::size_t l>
Vec3 value_of(const std::vector<LJVec>& v, std::size_t i, std::integral_constant<std::size_t, l>) {
  return lane(v[i / lanes].coefficient(0), l);
}

// Jet of Rz(rate·t) v₀, a vector turning about e3 (inertial q_id(t), b_1i(t)).
JVec turning_about_e3(const Vec3& v0, double rate, double t);

// The factors that depend on the model and the configuration alone (r, factors,
// any_inverted), once: neither changes during the law's life.
void set_constants(const Model& model, const ControllerConfig& c, FormationJets& J);

// Sets the reference jets and, in the inertial mode, the jets of q_id(t).
void set_reference_jets(const ControllerConfig& c, const Reference& ref, double t,
                        FormationJets& J);

// The control forces u_i, (12), (25), (26), from the results of a pass.
void control_forces(FormationJets& J);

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

}  // namespace MULTILIFT_LANE_NS
}  // namespace multilift::detail

#pragma once
// The formation law (12)–(26) of the simplified model, evaluated on jets along its own
// closed loop, so that q_id, ω_id, ω̇_id and u_i come with their exact time derivatives.
#include <array>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "barrier_allocation.hpp"
#include "force_allocation.hpp"
#include "jet.hpp"
#include "multilift/control/controller_config.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference.hpp"

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {

// The load terms (15), (16) and (13), to the orders solve_closed_loop states.
struct LoadTerms {
  JVec F_d;     // (16)
  JVec sum_mu;  // Σ_i μ_i of (13)
  JVec y_ddot;  // (13)
  // The bounded load error σ(e_y) = e_y / sqrt(w), w = 1 + |e_y|²/b², of
  // controller.error_bound, in place of e_y (15) in (16); r = sqrt(w) and its Reciprocal.
  JVec e_y, sigma;
  Jet sigma_w, sigma_r;
  Reciprocal sigma_r_r;
};

// The relative configuration frame Q = [col1, col2, col3] of (17), from F_d and s_d, with
// the norms it divides by and their Reciprocals.
struct Frame {
  JVec s_d;                   // s_d(t) of (17)
  JVec F_over;                // F_d/|F_d|
  Jet F_dot_F, F_norm;        // F_d·F_d, |F_d|
  Reciprocal F_norm_r;        // of |F_d|
  JVec Fxs, Fxs_over;         // F̂_d s_d = F_d × s_d, F̂_d s_d/|F̂_d s_d|
  Jet Fxs_dot_Fxs, Fxs_norm;  // |F̂_d s_d|², |F̂_d s_d|
  Reciprocal Fxs_norm_r;      // of |F̂_d s_d|
  JVec col1, col2, col3;  // -F̂_d² s_d/|F̂_d² s_d| = col2 × col3, -F̂_d s_d/|F̂_d s_d|, -F_d/|F_d|
};

// The solve of (21): M = S Sᵀ = Σ_i q_i q_iᵀ, S = [q_1 … q_n], symmetric; λ = M⁻¹F_d by the
// adjugate, adj(M) F_d / det M, and then μ_i = (q_i·λ) q_i, as [Sᵀλ]_i = q_i·λ.
struct InertialSolve {
  Jet M_xx, M_yy, M_zz, M_xy, M_xz, M_yz;  // the entries of S Sᵀ
  // The entries of adj(S Sᵀ), symmetric as S Sᵀ: its cofactors, e.g.
  // adj_xx = M_yy M_zz - M_yz², adj_xy = M_xz M_yz - M_xy M_zz.
  Jet adj_xx, adj_yy, adj_zz, adj_xy, adj_xz, adj_yz;
  Jet det;           // det(S Sᵀ) = M_xx adj_xx + M_xy adj_xy + M_xz adj_xz
  Reciprocal det_r;  // of det
  JVec lambda;       // (S Sᵀ)⁻¹ F_d
};

// The factors of group p's vehicles that depend on the model and the configuration alone
// (set_constants).
struct LinkConstants {
  LVec r;             // r_id of (18)
  Lanes mu_factor{};  // 1/((r_id·e3)|Σ r_jd|) of (19), 0 in a repeated lane
  Lanes ml{};         // m_i l_i
  Lanes m_over_my{};  // m_i/m_y
  Lanes sign{};       // Remark 2: -1 in the lanes of vehicles below the load
};

// The terms of one group ("pair") of vehicles, lanes·p + l, l < lanes (jet.hpp, Lanes).
// Where n is not a multiple of lanes, the last group's spare lanes repeat vehicle n - 1
// and are left out of every sum.
struct LinkTerms {
  // Along the simplified closed loop from the current state: q_i, ω_i and q̇_i = ω_i × q_i (1).
  LJVec q, omega, q_dot;
  LJVec q_d_given;     // q_id(t) in the inertial mode, which does not depend on the state
  LJVec q_d;           // (18), or q_d_given
  LJVec q_d_dot;       // q̇_id
  LJVec omega_d;       // ω_id = q_id × q̇_id
  LJVec omega_d_dot;   // ω̇_id
  LJVec e_q, e_omega;  // (23)
  LJVec mu;            // (19) or (21)
  LJVec omega_dot;     // ω̇_i of (24)
  LJet along;          // F_d·q_i of (19), or q_i·λ of (21)
  LJet q_dot_omega_d, q_dot_omega_d_dot;  // q_i·ω_id and q_i·ω̇_id of (23), (24)
  // A formation changing in time: the jets of r_id(t), of the factor
  // 1/((r_id·e3)|Σ r_jd|) of (19) (0 in a repeated lane), and of its product with F_d·q_i.
  LJVec r_d;
  LJet mu_factor_d, mu_scale;
  LinkConstants constants;

  // Declared here, not left implicit: see LinkIntegral.
  LinkTerms() = default;
};

// The integral term across the link of one group (docs/model.md §17, (17.3)): Δ̄_i along
// the loop and the sum e_ωi + c_q e_qi it integrates (its part across the link, taken
// from u_i by (16.6'), is made where u_i is). Δ̄_i's rate at t, that of the controller's
// state, is D's coefficient 1.
struct LinkIntegral {
  LJVec D, D_sum;
  bool inside = false;  // every lane's |Δ̄_i| below half the bound (link_integral_at)

  // The default constructors of the types a std::vector of the law holds are declared
  // with the type, in law_avx.cpp's AVX region, so that they are AVX code there. Left
  // implicit, GCC declares one where it is first needed: in std::vector's code, which it
  // instantiates at the end of the file, past the region; when the inliner leaves that
  // constructor out of line (the law with the links' integral (17.3) grew the file
  // enough), GCC 12 fails on its 32-byte zero stores without AVX (internal compiler
  // error in convert_move, expr.cc:220).
  LinkIntegral() = default;
};

// The allocation QP's terms of one group (docs/model.md §19, "The point load"): the
// formation's q_id (18) and link force (19.18), the QP's link force μ_id (19.16) with its
// norm, and the part of the QP's change of it along q_i that joins μ_i (19.20).
struct LinkAllocation {
  LJVec q_f;                // q_id of (18), the formation's
  LJet along_f, scale_f;    // F_d·q_id; with r_id(t), times the factor of (19)
  LJVec mu_f;               // μ_ref,i (19.18), (19) at q_i = q_id
  LJVec mu_d;               // μ_id (19.16)
  LJet mu_d2, mu_d_norm;    // |μ_id|², |μ_id|
  LReciprocal mu_d_norm_r;  // of |μ_id|
  LJet along_d, scale_d;    // F_d·q_id (q_id·λ_d inertial), and with r_id(t), at the QP's q_id
  LJVec delta;              // μ_id − (19) or (21) at q_i = q_id (19.20)
  LJet along_delta;         // delta·q_i

  LinkAllocation() = default;  // with the type, as LinkIntegral's
};

struct FormationJets {
  JVec Y;  // y along the simplified closed loop from the current state
  // y_d, ẏ_d, ÿ_d.
  JVec Yd, Yd_dot, Yd_ddot;
  LoadTerms load;
  Frame frame;
  InertialSolve solve;
  InertialSolve solve_d;  // the same of the QP's q_id (19.20), with an inertial allocation
  std::vector<LinkTerms> links;  // per group of vehicles
  std::vector<LJVec> u;          // (26) per group, what the attitude law takes

  // A formation changing in time: r_id(t) per vehicle, and the scratch of formation_at.
  std::vector<JVec> r_d_jets;
  std::vector<std::array<Vec3, 8>> r_d_series;
  double inv_m_y = 0.0;       // 1/m_y of (13)
  bool any_inverted = false;  // Remark 2: some vehicle is below the load

  // The integral terms (docs/model.md §17): Δ̄_y along the loop (its coefficient 1 the
  // rate of the state at t), with its bound (17.4); where the estimates are in the state;
  // the bound of every estimate.
  JVec D_y;
  bool D_y_bounded = false;
  Vec3 D_y_unit = Vec3::Zero();
  std::size_t integral_x = 0, integral_links_x = 0;
  double limit = 0.0;
  std::vector<LinkIntegral> link_integrals;  // per group, with integral terms only
  // Per vehicle lanes·p + l, whether Δ̄_i is at its bound (17.4) and along what.
  std::vector<char> D_bounded;
  std::vector<Vec3> D_unit;
  // The disturbance observer (docs/model.md §18): its estimate F̂_y at the state, held
  // along the loop, and where its state p̂ is.
  Vec3 F_hat = Vec3::Zero();
  std::size_t observer_x = 0;
  // The disturbance the loop takes the load to feel, held at t (§17, §18): Δ̄_y(t), F̂_y
  // or their sum; set by solve_closed_loop with either.
  Vec3 held = Vec3::Zero();
  // The allocation QP (§19) with method qp, or with a barrier (19.10) in its place, and
  // its reference μ_ref at one order (3n).
  std::optional<ForceAllocation> allocation;
  std::optional<PointBarrierAllocation> barrier;
  bool allocating() const { return allocation || barrier; }
  std::vector<LinkAllocation> link_allocations;  // per group, with the QP only
  Eigen::VectorXd alloc_ref;
  std::vector<Mat3> alloc_inertial;  // inertial mode: q_id q_idᵀ (S_d S_dᵀ)⁻¹ (19.23)
  // A turning inertial formation (19.24): the jets of Rz(ψ) e1, Rz(ψ) e2 at t, ψ = w t, of
  // F_d in the turning frame, Rz(ψ)ᵀF_d, and per vehicle of A_i Rz(ψ)ᵀF_d.
  bool alloc_turning = false;
  JVec alloc_c1, alloc_c2, alloc_G;
  std::vector<JVec> alloc_H;

  explicit FormationJets(std::size_t n);
  std::size_t vehicles() const { return n_; }

 private:
  std::size_t n_;
};

// Vehicle i's value of a quantity of its group's LinkTerms, i in lane l.
template <std::size_t l>
Vec3 value_of(const FormationJets& J, LJVec LinkTerms::*v, std::size_t i,
              std::integral_constant<std::size_t, l>) {
  return lane((J.links[i / lanes].*v).coefficient(0), l);
}

// Below half the bound an estimate D0 is not at it, however |D0| rounds: no square root.
inline bool below_half(const Vec3& D0, double limit) {
  return D0.squaredNorm() < 0.25 * limit * limit;
}

// (17.4) at order 0, for an estimate D0 = D(t) not below half its bound: whether it is at
// the bound with r pointing outward, and then the unit D0/|D0|. Out of line: a run that
// keeps its estimates within bounds never gets here.
[[gnu::noinline]] inline bool at_bound(const Vec3& D0, double limit, const Vec3& r, Vec3& unit) {
  const double d = D0.norm();
  const bool bounded = d >= limit && D0.dot(r) > 0.0;
  if (bounded) unit = D0 / d;
  return bounded;
}

// (17.4) Coefficient k of an estimate's rate r where the estimate D is bounded by
// `limit`: at the bound with r pointing outward (decided at order 0, where D0 = D(t)),
// the outward part along the unit D0/|D0| is removed, from every coefficient (the
// projection frozen at t), so |D| stops growing.
inline Vec3 bounded_rate(int k, const Vec3& D0, double limit, const Vec3& r, bool& bounded,
                         Vec3& unit) {
  if (k == 0) bounded = !below_half(D0, limit) && at_bound(D0, limit, r, unit);
  return bounded ? Vec3(r - unit.dot(r) * unit) : r;
}

// Jet of Rz(rate·t) v₀, a vector turning about e3 (inertial q_id(t), b_1i(t)).
JVec turning_about_e3(const Vec3& v0, double rate, double t);

// The jets of a rigid-body load's desired attitude R_0d(t) = Rz(ψ(t)) R (docs/model.md
// (16.8)) at t: its columns R_0d e_j, and ψ̇, ψ̈ (ψ̈ to order Jet::N - 1, its top
// coefficient 0). A linear ψ = w t through turning_about_e3; otherwise cos ψ, sin ψ from
// ψ's derivatives to Reference::max_order. Defined in rigid_body_law.cpp.
void load_attitude_jets(const LoadAttitude& attitude, double t, JVec (&Rd)[3], Jet& psi_dot,
                        Jet& psi_ddot);

// The factors that depend on the model and the configuration alone (LinkConstants,
// inv_m_y, any_inverted), once: neither changes during the law's life.
void set_constants(const Model& model, const ControllerConfig& c, FormationJets& J);

// Sets the reference jets and, in the inertial mode, the jets of q_id(t).
void set_reference_jets(const ControllerConfig& c, const Reference& ref, double t,
                        FormationJets& J);

// The control forces u_i, (12), (25), (26), from the results of a pass, with the
// integral terms' parts (§17) when c has them.
void control_forces(const ControllerConfig& c, FormationJets& J);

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

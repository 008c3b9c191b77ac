#pragma once
// The force allocation as a quadratic program (docs/model.md §19). For the rigid-body
// controller: the link forces μ̄_i (body frame) of least Σ|μ̄_i|² + smoothing·|μ̄ − μ̄_prev|²
// that give the desired wrench, P μ̄ = [R_0ᵀF_d; M_d] (16.4); for a point load's formation
// laws: the inertial link forces nearest the formation's, Σ μ_i = F_d (19.16). Each link
// force is taut, below a ceiling and inside a cone about the vertical, (19.2)–(19.5). At
// order 0 the QP is solved by DenseQp; the Taylor coefficients of the solution along the
// law's jets follow from the KKT system of the active set, differentiated order by order
// (19.7)–(19.9), (19.17).
//
// Every constraint is a row w·μ_i ≥ b on one link's inertial force μ_i = R_0 μ̄_i with a
// constant inertial w, so in the body-frame variables its row is R_0ᵀw: a jet through
// R_0 alone. The equalities' rows P are constant; their right side, the wrench, is a jet.
#include <span>
#include <vector>

#include <Eigen/Core>

#include "multilift/control/controller_config.hpp"
#include "multilift/control/solve_times.hpp"
#include "multilift/geometry/types.hpp"
#include "multilift/model/model.hpp"
#include "qp/dense_qp.hpp"

namespace multilift::detail {

// (16.4) P = [I … I; ρ̂_1 … ρ̂_n], 6 × 3n: the force and moment on the load of the link
// forces μ̄_i at the attachment points ρ_i, both in the body frame.
Eigen::MatrixXd wrench_matrix(const std::vector<Vec3>& rho);
// (19.16) [I … I], 3 × 3n: the force on a point load of its n link forces.
Eigen::MatrixXd sum_matrix(std::size_t n);
// (19.4) Per vehicle, the thrust its rotors leave after its weight, the most its link can
// pull up; +∞ for a vehicle without rotors.
std::vector<double> link_ceilings(const Model& model);

// (19.21) One side of a plane between two vehicles: the row (n + R_0ᵀw)·μ̄_i ≥ b on link
// i's force, n constant in the QP's variables' frame (the load's for a rigid body,
// inertial for a point load), w inertial; with the other vehicle's row it keeps their
// desired positions `separation` apart.
struct SeparationRow {
  int link = 0;
  Vec3 n = Vec3::Zero(), w = Vec3::Zero();
  double b = 0.0;
};
// (19.21), (19.22) The rows of every pair of links, vehicle i at a_i + l_i d_i in the QP's
// frame (a_i its attachment, 0 for a point load): planes through the midpoint of p_i, p_j,
// normal to their horizontal separation. A rigid body's planes are those of its
// attachment points (p = a = ρ, in the load's frame), a point load's those of its vehicles
// hovering (p_i = −l_i q_id, a = 0).
std::vector<SeparationRow> separation_rows(const std::vector<Vec3>& a, const std::vector<Vec3>& p,
                                           const std::vector<double>& l,
                                           const AllocationConfig& config);
// (19.22) Those of a point load's links: planes midway between the vehicles of the
// formation hovering and normal to their horizontal separation, q_id = Q r_id, Q of
// (17) at F_d = −|F_d| e3 with the heading s_d.
std::vector<SeparationRow> separation_rows(const std::vector<Vec3>& r_d, const Vec3& s_d,
                                           const std::vector<double>& l,
                                           const AllocationConfig& config);

class ForceAllocation {
 public:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  // The orders of μ̄ kept: 0 (the QP) to max_order (the KKT sensitivity).
  static constexpr int max_order = 4;

  // rho: the attachment points ρ_i; ceiling[i]: the largest upward component vehicle i's
  // link may take, besides T_max cos θ (its rotors' thrust left after its weight, (19.4)),
  // +∞ for a vehicle without rotors (an empty list: none has rotors). Throws SpecError
  // (key controller.allocation.tension.min) when a ceiling is not above T_min.
  ForceAllocation(const std::vector<Vec3>& rho, const AllocationConfig& config,
                  const std::vector<double>& ceiling,
                  const std::vector<SeparationRow>& planes = {});
  // A point load's n links (docs/model.md §19, "The point load"): the inertial link forces
  // μ_i of least Σ|μ_i − μ_ref,i|² + smoothing·|μ − μ_prev|² with Σ μ_i = F_d (19.16).
  ForceAllocation(std::size_t n, const AllocationConfig& config,
                  const std::vector<double>& ceiling,
                  const std::vector<SeparationRow>& planes = {});

  // Order 0: the QP at R_0 (its columns R_0 e_j) and the wrench b = [F_b; M_d] (19.1).
  // Throws ControlSingularity when the solver stops at its iteration limit.
  void solve(const Mat3& R0, const Vec6& b);
  // The same QP with every bound raised by margin ≥ 0 (0: the QP itself), so that its
  // solution, where it is not softened, is at least margin inside each: the barrier's
  // start where the vertical link forces are not inside a plane's row (docs/model.md
  // (19.14)). Also for the point load's, below.
  void solve(const Mat3& R0, const Vec6& b, double margin);
  // Order k ≥ 1 (after orders 0 … k − 1): coefficient k of R_0 and of b (19.9).
  void derive(int k, const Mat3& Rk, const Vec6& bk);
  // The point load's: at order 0 with F_d and the reference μ_ref (3n), then coefficient
  // k ≥ 1 of both (19.17).
  void solve(const Vec3& F, const Eigen::Ref<const Eigen::VectorXd>& ref);
  void solve(const Vec3& F, const Eigen::Ref<const Eigen::VectorXd>& ref, double margin);
  void derive(int k, const Vec3& Fk, const Eigen::Ref<const Eigen::VectorXd>& ref_k);
  // What a solve carries to the next (docs/model.md §19, "What the log shows"): whether
  // there was one, its μ̄ (the smoothing's μ̄_prev, (19.1), (19.16)) and its active set
  // (the warm start). The state before the last solve is kept, so that a twin of this
  // allocation (the log's law) can repeat that solve to the bit: recall() makes this
  // allocation's memory what `flying`'s was before its last solve (before_last), or what it
  // is now (for a twin that evaluates where `flying` evaluates next). Neither allocates.
  struct Memory {
    bool has_previous = false;
    Eigen::VectorXd mu_bar;
    std::vector<int> active;
  };
  void prepare(Memory& m) const;  // sized for this allocation, so that save() allocates nothing
  void save(Memory& m) const;
  void restore(const Memory& m);
  void recall(const ForceAllocation& flying, bool before_last);

  // Coefficient k of μ̄ (3n: link i at 3i).
  Eigen::Map<const Eigen::VectorXd> mu_bar(int k) const {
    return {x_.col(k).data(), static_cast<Eigen::Index>(3 * n_)};
  }

  // The last solve: steps of the dual method, active inequalities, whether the wrench
  // had to be softened (19.6) and the residual |P μ̄ − b| then.
  int iterations() const { return iterations_; }
  // The wall times of every solve() so far (summary.json's "allocation").
  const SolveTimes& times() const { return times_; }
  int active_count() const { return static_cast<int>(active_.size()); }
  bool softened() const { return softened_; }
  double slack() const { return slack_; }
  // The kinds of bound active at the last solve (AllocationBound bits): when softened,
  // those that kept the link forces off the wrench.
  std::uint32_t active_bounds() const { return bounds_of(active_); }

  // The problem of the last solve, for tests of its optimality conditions (1.2) of
  // docs/qp.md: G = g I, a, Cₑ = P, bₑ, Cᵢ, bᵢ in the 3n variables μ̄, and the
  // multipliers. When softened, they are the softened problem's restricted to μ̄
  // (lambda then is W s, docs/model.md (19.6)).
  int inequalities() const { return mi_; }
  double g() const { return g_; }
  double weight() const { return weight_; }  // W of (19.6)
  const Eigen::VectorXd& a() const { return a_; }
  const Eigen::MatrixXd& Ce() const { return P_; }
  const Eigen::MatrixXd& Ci() const { return Ci_; }
  const Eigen::VectorXd& bi() const { return bi_; }
  const Eigen::VectorXd& be() const { return b0_; }
  const Eigen::VectorXd& lambda() const { return lambda_; }
  const Eigen::VectorXd& mu() const { return mu_; }
  const std::vector<int>& active() const { return active_; }
  // Inequality r's link, constant inertial normal w and bound b: w·μ_i ≥ b (19.2)–(19.5).
  int link(int r) const { return link_[static_cast<std::size_t>(r)]; }
  const Vec3& normal(int r) const { return w_[static_cast<std::size_t>(r)]; }
  // Whether inequality r is a plane's (19.21), and its part n constant in the variables'
  // frame (zero for the bounds (19.2)–(19.5)): its row is n + R_0ᵀw.
  bool plane(int r) const { return r >= first_plane_; }
  Vec3 plane_normal(int r) const {
    return plane(r) ? plane_n_[static_cast<std::size_t>(r - first_plane_)] : Vec3::Zero();
  }
  double bound(int r) const { return b_(r); }

 private:
  ForceAllocation(const Eigen::MatrixXd& P, const AllocationConfig& config,
                  const std::vector<double>& ceiling, const std::vector<SeparationRow>& planes);
  void solve_qp();
  // The kinds of bound of inequality rows `rows` (AllocationBound bits).
  std::uint32_t bounds_of(std::span<const int> rows) const;
  void factor_kkt();
  // (19.9) with r₁, r₂ holding what the equalities and the objective give; Rk null
  // where the rows are constant.
  void derive_kkt(int k, const Mat3* Rk);

  std::size_t n_;
  int nv_ = 0, me_ = 6, mi_ = 0;  // 3n variables; equalities (rows of P); inequalities
  double g_ = 1.0, smoothing_ = 0.0, weight_ = 0.0;
  bool warm_ = true, has_previous_ = false, softened_ = false;
  Memory before_;  // the memory before the last solve (recall)
  int iterations_ = 0;
  double slack_ = 0.0;
  // Per inequality: its link, its inertial normal w and bound b (19.2)–(19.5); from
  // first_plane_ on, the planes' (19.21), whose rows add n, constant in the variables.
  std::vector<int> link_;
  std::vector<AllocationBound> kind_;  // the key each row comes from
  std::vector<Vec3> w_, plane_n_;
  int first_plane_ = 0;
  Eigen::VectorXd b_;
  Eigen::MatrixXd P_;                        // 6 × 3n, (16.4)
  Eigen::MatrixXd Ci_, G_, Gs_, Ces_, Cis_;  // rows R_0ᵀw; g I; the softened problem's
  Eigen::VectorXd bi_, a_, as_, lambda_, mu_;
  Eigen::VectorXd b0_;   // the equalities' right side at order 0
  Eigen::MatrixXd ref_;  // the point load's μ_ref, coefficients 0 … max_order
  qp::DenseQp qp_, soft_;
  std::vector<int> active_, warm_set_;
  // The KKT system of the active set at order 0 (19.8): C₀ (6 + |A| rows over the
  // variables), ν₀, and the Cholesky factor of S = C₀ G⁻¹ C₀ᵀ; the coefficients x_k, ν_k.
  int nvar_ = 0;  // variables of the solved problem: 3n, or 3n + 6 when softened
  double ginv_s_ = 0.0;
  Eigen::MatrixXd C0_, S_, x_, nu_;
  Eigen::VectorXd r1_, r2_;
  // Coefficient j of the active inequality p's row R_0ᵀw at p·(max_order + 1) + j
  // (j ≥ 1): each computed once, at derive(j), for the orders after it.
  std::vector<Vec3> rows_;
  SolveTimes times_;
};

}  // namespace multilift::detail

#pragma once
// The rigid-body controller's force allocation as a quadratic program (docs/model.md §19):
// the link forces μ̄_i (body frame) of least Σ|μ̄_i|² + smoothing·|μ̄ − μ̄_prev|² that
// give the desired wrench, P μ̄ = [R_0ᵀF_d; M_d] (16.4), with each link force taut, below
// a ceiling and inside a cone about the vertical, (19.2)–(19.5). At order 0 the QP is
// solved by DenseQp; the Taylor coefficients of μ̄ along the law's jets follow from the
// KKT system of the active set, differentiated order by order (19.7)–(19.9).
//
// Every constraint is a row w·μ_i ≥ b on one link's inertial force μ_i = R_0 μ̄_i with a
// constant inertial w, so in the body-frame variables its row is R_0ᵀw: a jet through
// R_0 alone. The equalities' rows P are constant; their right side, the wrench, is a jet.
#include <vector>

#include <Eigen/Core>

#include "multilift/control/controller_config.hpp"
#include "multilift/geometry/types.hpp"
#include "qp/dense_qp.hpp"

namespace multilift::detail {

// (16.4) P = [I … I; ρ̂_1 … ρ̂_n], 6 × 3n: the force and moment on the load of the link
// forces μ̄_i at the attachment points ρ_i, both in the body frame.
Eigen::MatrixXd wrench_matrix(const std::vector<Vec3>& rho);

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
                  const std::vector<double>& ceiling);

  // Order 0: the QP at R_0 (its columns R_0 e_j) and the wrench b = [F_b; M_d] (19.1).
  // Throws ControlSingularity when the solver stops at its iteration limit.
  void solve(const Mat3& R0, const Vec6& b);
  // Order k ≥ 1 (after orders 0 … k − 1): coefficient k of R_0 and of b (19.9).
  void derive(int k, const Mat3& Rk, const Vec6& bk);
  // Coefficient k of μ̄ (3n: link i at 3i).
  Eigen::Map<const Eigen::VectorXd> mu_bar(int k) const {
    return {x_.col(k).data(), static_cast<Eigen::Index>(3 * n_)};
  }

  // The last solve: steps of the dual method, active inequalities, whether the wrench
  // had to be softened (19.6) and the residual |P μ̄ − b| then.
  int iterations() const { return iterations_; }
  int active_count() const { return static_cast<int>(active_.size()); }
  bool softened() const { return softened_; }
  double slack() const { return slack_; }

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
  const Vec6& be() const { return b0_; }
  const Eigen::VectorXd& lambda() const { return lambda_; }
  const Eigen::VectorXd& mu() const { return mu_; }
  const std::vector<int>& active() const { return active_; }
  // Inequality r's link, constant inertial normal w and bound b: w·μ_i ≥ b (19.2)–(19.5).
  int link(int r) const { return link_[static_cast<std::size_t>(r)]; }
  const Vec3& normal(int r) const { return w_[static_cast<std::size_t>(r)]; }
  double bound(int r) const { return b_(r); }

 private:
  void factor_kkt();

  std::size_t n_;
  int nv_ = 0, mi_ = 0;  // 3n variables; inequalities
  double g_ = 1.0, smoothing_ = 0.0, weight_ = 0.0;
  bool warm_ = true, has_previous_ = false, softened_ = false;
  int iterations_ = 0;
  double slack_ = 0.0;
  // Per inequality: its link, its inertial normal w and bound b (19.2)–(19.5).
  std::vector<int> link_;
  std::vector<Vec3> w_;
  Eigen::VectorXd b_;
  Eigen::MatrixXd P_;                        // 6 × 3n, (16.4)
  Eigen::MatrixXd Ci_, G_, Gs_, Ces_, Cis_;  // rows R_0ᵀw; g I; the softened problem's
  Eigen::VectorXd bi_, a_, as_, lambda_, mu_;
  Vec6 b0_ = Vec6::Zero();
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
};

}  // namespace multilift::detail

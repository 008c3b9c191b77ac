#pragma once
// The force allocation with a logarithmic barrier in place of the QP's inequalities
// (docs/model.md §19, (19.10)–(19.15)): the link forces that minimise the QP's objective
// − τ Σ_j log(c_j·μ_i − b_j) on its equalities. For a rigid body (M = 6) the body-frame
// μ̄ of least Σ|μ̄_i|² + s|μ̄ − μ̄_prev|² with P μ̄ = b, a smooth function of (R_0, F_d,
// M_d); for a point load (M = 3) the inertial μ of least Σ|μ_i − μ_ref,i|² +
// s|μ − μ_prev|² with Σ μ_i = F_d (19.16), a smooth function of (F_d, μ_ref). Either is
// strictly inside every bound (19.2)–(19.5) and separation plane (19.21), (19.22),
// within O(τ) of the QP's. At order 0 a damped Newton method with an infeasible start
// solves it (Boyd & Vandenberghe, Convex Optimization, §10.3, the centring step of §11.3
// at the fixed weight τ); its Taylor coefficients along the law's jets follow by the
// implicit function theorem, each order one solve with the Newton matrix at the solution
// (19.13).
//
// The Newton matrix is block diagonal over the links (every inequality bears on one link
// force), so the equality-constrained step goes through the M × M Schur complement
// S = P H⁻¹ Pᵀ, with 3 × 3 blocks H_i: everything has a fixed size or is sized when the
// allocation is made, and solve() and derive() allocate nothing.
#include <array>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "force_allocation.hpp"

namespace multilift::detail {

template <int M>
class Barrier {
  static_assert(M == 6 || M == 3);

 public:
  using Vec6 = ForceAllocation::Vec6;
  using VecM = Eigen::Matrix<double, M, 1>;
  using MatM = Eigen::Matrix<double, M, M>;
  static constexpr int max_order = ForceAllocation::max_order;

  // M = 6: a rigid body's, as ForceAllocation's, the planes (19.21) included; M = 3: a
  // point load's n links, as ForceAllocation's (19.16). config.barrier is τ > 0.
  Barrier(const std::vector<Vec3>& rho, const AllocationConfig& config,
          const std::vector<double>& ceiling, const std::vector<SeparationRow>& planes = {});
  Barrier(std::size_t n, const AllocationConfig& config, const std::vector<double>& ceiling,
          const std::vector<SeparationRow>& planes = {});

  // M = 6: order 0 at R_0 and the wrench b = [R_0ᵀF_d; M_d]; order k ≥ 1 (after orders
  // 0 … k − 1) from coefficient k of R_0 and of b (19.13). M = 3: order 0 at F_d and the
  // reference μ_ref (3n), then coefficient k of both. Throws ControlSingularity when no
  // link forces strictly inside the bounds give the wrench (the QP would soften it,
  // (19.6)), or when Newton's method does not converge.
  void solve(const Mat3& R0, const Vec6& b);
  void derive(int k, const Mat3& Rk, const Vec6& bk);
  void solve(const Vec3& F, const Eigen::Ref<const Eigen::VectorXd>& ref);
  void derive(int k, const Vec3& Fk, const Eigen::Ref<const Eigen::VectorXd>& ref_k);
  Eigen::Map<const Eigen::VectorXd> mu_bar(int k) const {
    return {x_.col(k).data(), static_cast<Eigen::Index>(nv_)};
  }
  // As ForceAllocation's: what a solve carries to the next (the start of Newton's method
  // and the smoothing's μ̄_prev, the QP's own memory for the start (19.14)), kept as it
  // was before the last solve; recall() makes this barrier's memory what `flying`'s was
  // then (before_last), so that it repeats that solve to the bit, or what it is now.
  void recall(const Barrier& flying, bool before_last);

  // Newton steps of the last solve; the inequalities within √(τ/2) of their bound (where
  // the barrier's multiplier τ/(2 r_j) exceeds the slack r_j: the ones that bind in effect).
  int iterations() const { return iterations_; }
  // The wall times of every solve() so far (summary.json's "allocation").
  const SolveTimes& times() const { return times_; }
  int active_count() const;
  double slack() const { return 0.0; }  // never softened: it stops instead (19.10)

  // For tests of the conditions (19.11) at the last solve: the inequalities' rows c_j
  // (the variables' frame, link link(j)) and bounds, slacks r_j = c_j·μ_i − b_j and
  // multipliers τ/(2 r_j), the equalities' multiplier λ, G = g I, a; the QP of the same
  // bounds.
  int inequalities() const { return mi_; }
  int link(int j) const { return qp_.link(j); }
  const Vec3& row(int j) const { return c_[static_cast<std::size_t>(j)][0]; }
  double bound(int j) const { return qp_.bound(j); }
  double slack(int j) const { return r_[static_cast<std::size_t>(j)][0]; }
  double multiplier(int j) const { return half_tau_ * inv_[static_cast<std::size_t>(j)][0]; }
  VecM lambda() const { return lambda_.col(0); }
  double g() const { return g_; }
  double tau() const { return 2.0 * half_tau_; }
  const Eigen::VectorXd& a() const { return a_; }
  ForceAllocation& qp() { return qp_; }
  const ForceAllocation& qp() const { return qp_; }

 private:
  // What both constructors share, once qp_ is made; Pi_ is set by each.
  void init(const AllocationConfig& config);
  // Order 0 at R_0 (the identity for a point load) and b, with a_ set; `qp_start` solves
  // the QP with every bound raised by its argument (0: the QP itself) for the start.
  template <class QpStart>
  void solve_at(const Mat3& R0, const VecM& b, QpStart&& qp_start);
  // Order k from the rows' coefficient Rk (null where they are constant) and b_k, grad_
  // holding the objective's linear term's coefficient k, a_k (0 where a is held).
  void derive_at(int k, const Mat3* Rk, const VecM& bk);
  // The slacks r_j, their reciprocals, the gradient (19.12) of the barrier objective at x
  // into grad_, and, with newton, H's blocks, their inverses and S's factor. False when x
  // is outside the barrier's domain (some r_j ≤ 0).
  bool evaluate(const Eigen::VectorXd& x, bool newton);
  // x moved toward the point of vertical links until every slack is at least sigma
  // (19.14); false (x left alone) where that point is not strictly inside a plane's row.
  bool inside(Eigen::VectorXd& x, const Mat3& R0, double sigma) const;
  // |r(x, λ)| of (19.11) with grad_ at x; done when it is within tolerance; with
  // `relative`, the larger of its parts over the size of their terms.
  double residual(const Eigen::VectorXd& x, const VecM& lambda, const VecM& b, bool& done,
                  double* relative = nullptr) const;
  // Damped Newton steps (19.12) from xk_ and lambda; false when they do not converge.
  bool newton(VecM& lambda, const VecM& b);

  std::size_t n_;
  int nv_ = 0, mi_ = 0;
  double g_ = 1.0, smoothing_ = 0.0, half_tau_ = 0.0;
  bool has_previous_ = false;
  int iterations_ = 0;
  struct Memory {
    bool has_previous = false;
    Eigen::VectorXd x0;
    VecM lambda0 = VecM::Zero();
    ForceAllocation::Memory qp;
  };
  void save(Memory& m) const;
  Memory before_;       // the memory before the last solve (recall)
  ForceAllocation qp_;  // the bounds, and the QP whose solution starts the first solve
  std::vector<std::vector<int>> rows_of_;  // the inequalities of each link
  // P's columns of link i: [I; ρ̂_i] (M = 6), I (M = 3).
  std::vector<Eigen::Matrix<double, M, 3>> Pi_;
  std::vector<double> upward_;  // the strictly feasible upward component of each link
  // Per inequality j, coefficients 0..max_order: its row c_j = n_j + R_0ᵀw_j, slack r_j,
  // 1/r_j.
  std::vector<std::array<Vec3, max_order + 1>> c_;
  std::vector<std::array<double, max_order + 1>> r_, inv_;
  std::vector<Mat3> Hinv_;
  Eigen::LLT<MatM> S_;
  Eigen::MatrixXd x_;  // 3n × (max_order + 1): μ̄'s coefficients
  Eigen::Matrix<double, M, max_order + 1> lambda_;
  Eigen::VectorXd a_, grad_, trial_, dx_, xk_;
  SolveTimes times_;
};

// The rigid body's (body-frame μ̄, the wrench's six equalities) and the point load's
// (inertial μ, Σ μ_i = F_d).
using BarrierAllocation = Barrier<6>;
using PointBarrierAllocation = Barrier<3>;

}  // namespace multilift::detail

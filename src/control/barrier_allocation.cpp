// The force allocation with a logarithmic barrier and its derivatives along the law's jets
// (docs/model.md §19, (19.10)–(19.15)). See barrier_allocation.hpp.
#include "barrier_allocation.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "multilift/geometry/so3.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::detail {

namespace {
// Newton's method (19.12): the residual (19.11) is met when its dual part is within
// 1e-12 of the size of its terms and the wrench within 1e-12 of |b|: far above the
// rounding of evaluating it (1e-16 times those sizes) and far below what the
// sensitivity (19.13) needs; the steps converge quadratically near the solution, so
// the last one usually leaves 1e-15.
constexpr double tolerance = 1e-12;
// Where no step lowers the residual any more and it is within this of its terms' size,
// rounding is what is left: near a binding bound the barrier's terms τ/(2 r_j) c_j carry
// the rounding of the small slack r_j = c_j·μ_i − b_j, up to 1e-16 |b_j|/r_j relative,
// which at small τ reaches the tolerance above. The point is taken.
constexpr double rounding_floor = 1e-10;
constexpr int max_iterations = 100;
// Backtracking on the residual's norm (Boyd & Vandenberghe, Algorithm 10.2): accept t
// when |r(x + tΔx)| ≤ (1 − α t)|r(x)|, else halve t.
constexpr double alpha = 0.01, beta = 0.5;
// The strictly feasible start of each link, vertical with this much more than T_min
// when nothing caps it from above [N].
constexpr double upward_margin = 1.0;
}  // namespace

template <>
Barrier<6>::Barrier(const std::vector<Vec3>& rho, const AllocationConfig& config,
                    const std::vector<double>& ceiling, const std::vector<SeparationRow>& planes)
    : n_(rho.size()),
      nv_(static_cast<int>(3 * rho.size())),
      g_(1.0 + config.smoothing),
      smoothing_(config.smoothing),
      half_tau_(0.5 * config.barrier),
      qp_(rho, config, ceiling, planes) {
  for (std::size_t i = 0; i < n_; ++i) {
    Eigen::Matrix<double, 6, 3> Pi;
    Pi.topRows<3>().setIdentity();
    Pi.bottomRows<3>() = hat(rho[i]);
    Pi_.push_back(Pi);
  }
  init(config);
}

template <>
Barrier<3>::Barrier(std::size_t n, const AllocationConfig& config,
                    const std::vector<double>& ceiling, const std::vector<SeparationRow>& planes)
    : n_(n),
      nv_(static_cast<int>(3 * n)),
      g_(1.0 + config.smoothing),
      smoothing_(config.smoothing),
      half_tau_(0.5 * config.barrier),
      qp_(n, config, ceiling, planes) {
  Pi_.assign(n_, Mat3::Identity());  // Σ μ_i = F_d (19.16)
  init(config);
}

template <int M>
void Barrier<M>::init(const AllocationConfig& config) {
  if (!(config.barrier > 0.0))
    throw SpecError("controller.allocation.barrier",
                    "the barrier allocation needs tau > 0, found " + number_text(config.barrier));
  mi_ = qp_.inequalities();
  rows_of_.assign(n_, {});
  for (int j = 0; j < mi_; ++j) rows_of_[static_cast<std::size_t>(qp_.link(j))].push_back(j);
  // The vertical link forces −u_i e3 (inertial) meet (19.2)–(19.5) strictly: u_i between
  // T_min and the ceiling, and inside the cone (h_j·μ_i = 0 < κ u_i). A plane's row
  // (19.21) they meet only where the load's attitude allows (inside()).
  upward_.assign(n_, 0.0);
  for (std::size_t i = 0; i < n_; ++i) {
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    for (int j : rows_of_[i]) {
      if (qp_.plane(j)) continue;
      if (qp_.normal(j) == -e3) lo = std::max(lo, qp_.bound(j));
      if (qp_.normal(j) == e3) hi = std::min(hi, -qp_.bound(j));
    }
    upward_[i] = std::isfinite(hi) ? 0.5 * (lo + hi) : lo + upward_margin;
  }
  c_.assign(static_cast<std::size_t>(mi_), {});
  r_.assign(static_cast<std::size_t>(mi_), {});
  inv_.assign(static_cast<std::size_t>(mi_), {});
  Hinv_.assign(n_, Mat3::Identity());
  x_ = Eigen::MatrixXd::Zero(nv_, max_order + 1);
  lambda_.setZero();
  a_ = Eigen::VectorXd::Zero(nv_);
  grad_ = Eigen::VectorXd::Zero(nv_);
  trial_ = Eigen::VectorXd::Zero(nv_);
  dx_ = Eigen::VectorXd::Zero(nv_);
  xk_ = Eigen::VectorXd::Zero(nv_);
  before_.x0 = Eigen::VectorXd::Zero(nv_);
  qp_.prepare(before_.qp);
}

template <int M>
int Barrier<M>::active_count() const {
  const double near = std::sqrt(half_tau_);
  int count = 0;
  for (int j = 0; j < mi_; ++j) count += r_[static_cast<std::size_t>(j)][0] <= near;
  return count;
}

// (19.11) r_j = c_j·μ̄_i − b_j, the gradient of the barrier objective (½ of (19.10))
//   G μ̄ + a − (τ/2) Σ_j c_j / r_j,
// and with newton its Hessian H = G + (τ/2) Σ_j c_j c_jᵀ / r_j², block diagonal over the
// links, and S = P H⁻¹ Pᵀ = Σ_i P_i H_i⁻¹ P_iᵀ factorised (19.12).
template <int M>
bool Barrier<M>::evaluate(const Eigen::VectorXd& x, bool newton) {
  for (int j = 0; j < mi_; ++j) {
    const auto s = static_cast<std::size_t>(j);
    const double r = c_[s][0].dot(x.segment<3>(3 * qp_.link(j))) - qp_.bound(j);
    if (!(r > 0.0)) return false;  // outside the barrier's domain
    r_[s][0] = r;
    inv_[s][0] = 1.0 / r;
  }
  grad_ = g_ * x + a_;
  for (int j = 0; j < mi_; ++j) {
    const auto s = static_cast<std::size_t>(j);
    grad_.segment<3>(3 * qp_.link(j)) -= half_tau_ * inv_[s][0] * c_[s][0];
  }
  if (!newton) return true;
  MatM S = MatM::Zero();
  for (std::size_t i = 0; i < n_; ++i) {
    Mat3 H = g_ * Mat3::Identity();
    for (int j : rows_of_[i]) {
      const auto s = static_cast<std::size_t>(j);
      H += (half_tau_ * inv_[s][0] * inv_[s][0]) * c_[s][0] * c_[s][0].transpose();
    }
    Hinv_[i] = H.inverse();  // symmetric positive definite, at least g I
    S += Pi_[i] * Hinv_[i] * Pi_[i].transpose();
  }
  S_.compute(S);
  return true;
}

// |r(x, λ)|² of (19.11): the gradient less Pᵀλ, and P μ̄ − b; sets done when both parts
// are within tolerance of their terms' size.
template <int M>
double Barrier<M>::residual(const Eigen::VectorXd& x, const VecM& lambda, const VecM& b,
                           bool& done, double* relative) const {
  VecM primal = -b;
  double dual2 = 0.0, dual_max = 0.0, size = 1.0 + std::abs(g_) * x.lpNorm<Eigen::Infinity>() +
                                              a_.lpNorm<Eigen::Infinity>();
  for (std::size_t i = 0; i < n_; ++i) {
    const Vec3 xi = x.segment<3>(3 * static_cast<Eigen::Index>(i));
    primal += Pi_[i] * xi;
    const Vec3 back = Pi_[i].transpose() * lambda;
    const Vec3 d = grad_.segment<3>(3 * static_cast<Eigen::Index>(i)) - back;
    dual2 += d.squaredNorm();
    dual_max = std::max(dual_max, d.lpNorm<Eigen::Infinity>());
    size = std::max(size, 1.0 + back.lpNorm<Eigen::Infinity>());
  }
  for (int j = 0; j < mi_; ++j)
    size = std::max(size, 1.0 + half_tau_ * inv_[static_cast<std::size_t>(j)][0]);
  const double wrench = primal.template lpNorm<Eigen::Infinity>() /
                        (1.0 + b.template lpNorm<Eigen::Infinity>());
  done = dual_max <= tolerance * size && wrench <= tolerance;
  if (relative) *relative = std::max(dual_max / size, wrench);
  return std::sqrt(dual2 + primal.squaredNorm());
}

// (19.14) x moved along the segment to the vertical link forces x_c by the least θ that
// leaves every slack ≥ σ: r_j is affine in x, so on the segment
// r_j(θ) = r_j(x) + θ (r_j(x_c) − r_j(x)). x_c is strictly inside (19.2)–(19.5) whatever
// R_0; a plane's row it may not be (a link that must lean out, or a tilted load), and
// then x is left alone and the result is false.
template <int M>
bool Barrier<M>::inside(Eigen::VectorXd& x, const Mat3& R0, double sigma) const {
  const Vec3 down = R0.row(2).transpose();  // R_0ᵀe3
  double theta = 0.0;
  for (int j = 0; j < mi_; ++j) {
    const int l = qp_.link(j);
    const double at = c_[static_cast<std::size_t>(j)][0].dot(x.segment<3>(3 * l)) - qp_.bound(j);
    if (at >= sigma) continue;
    // x_c's slack: (w_j·(−e3)) u_l − b_j, whatever R_0, and a plane's −u_l n·R_0ᵀe3.
    const double u = upward_[static_cast<std::size_t>(l)];
    double rc = -qp_.normal(j).dot(e3) * u - qp_.bound(j);
    if (qp_.plane(j)) {
      rc -= u * qp_.plane_normal(j).dot(down);
      if (!(rc > 0.0)) return false;
    }
    theta = rc > sigma ? std::max(theta, (sigma - at) / (rc - at)) : 1.0;
  }
  if (theta == 0.0) return true;
  theta = std::min(1.0, theta);
  for (std::size_t i = 0; i < n_; ++i) {
    const auto at = 3 * static_cast<Eigen::Index>(i);
    const Vec3 xc = -upward_[i] * down;
    x.segment<3>(at) += theta * (xc - x.segment<3>(at));
  }
  return true;
}

// (19.12) Damped Newton steps with an infeasible start from xk_, λ: the step solves
//   H Δx − Pᵀλ⁺ = −∇,   P Δx = b − P μ̄
// through S λ⁺ = b − P μ̄ + P H⁻¹ ∇ and Δx = H⁻¹(Pᵀλ⁺ − ∇); once a full step is taken the
// wrench holds and the method is Newton's on the equality-constrained problem (§10.2).
template <int M>
bool Barrier<M>::newton(VecM& lambda, const VecM& b) {
  if (!evaluate(xk_, true)) return false;
  bool done = false;
  double relative = 0.0;  // of xk_: the residual's parts over their terms' size
  double norm = residual(xk_, lambda, b, done, &relative);
  // Stopped short of the tolerance: at the rounding floor the point is taken.
  const auto at_floor = [&] {
    if (!(relative <= rounding_floor)) return false;
    evaluate(xk_, true);
    return true;
  };
  // Once within tolerance, one more full step (the polish): near the solution Newton's
  // method squares the error, so it leaves rounding alone. The derivatives (19.13) are
  // taken at this point with a Newton matrix whose curvature grows as 1/r_j², so an
  // error left in μ̄ comes back in them amplified.
  bool polished = false;
  for (iterations_ = 0; !(done && polished); ++iterations_) {
    if (S_.info() != Eigen::Success) return false;
    if (iterations_ == max_iterations) return at_floor();
    const bool polishing = done;
    VecM rhs = b;
    for (std::size_t i = 0; i < n_; ++i) {
      const auto at = 3 * static_cast<Eigen::Index>(i);
      rhs += Pi_[i] * (Hinv_[i] * grad_.segment<3>(at) - xk_.segment<3>(at));
    }
    const VecM next = S_.solve(rhs);
    for (std::size_t i = 0; i < n_; ++i) {
      const auto at = 3 * static_cast<Eigen::Index>(i);
      dx_.segment<3>(at) = Hinv_[i] * (Pi_[i].transpose() * next - grad_.segment<3>(at));
    }
    const VecM dl = next - lambda;
    double t = 1.0, trial_norm = 0.0;
    for (;;) {
      trial_ = xk_ + t * dx_;
      bool trial_done = false;
      if (evaluate(trial_, false)) {
        trial_norm = residual(trial_, lambda + t * dl, b, trial_done);
        if (trial_norm <= (1.0 - alpha * t) * norm) break;
        // The polish keeps a full step that does not raise the residual: at rounding
        // level the sufficient decrease cannot be asked for.
        if (polishing && trial_norm <= norm) break;
      }
      if (polishing) {  // the polish did not help: keep the point within tolerance
        evaluate(xk_, true);
        return true;
      }
      t *= beta;
      if (t < 1e-14) return at_floor();
    }
    xk_ = trial_;
    lambda += t * dl;
    norm = trial_norm;
    evaluate(xk_, true);  // the Newton matrix at the new point, for the next step or (19.13)
    residual(xk_, lambda, b, done, &relative);
    polished = polishing;
  }
  return true;
}

template <int M>
void Barrier<M>::save(Memory& m) const {
  m.has_previous = has_previous_;
  m.x0 = x_.col(0);
  m.lambda0 = lambda_.col(0);
  qp_.save(m.qp);
}

template <int M>
void Barrier<M>::recall(const Barrier& flying, bool before_last) {
  if (!before_last) {
    has_previous_ = flying.has_previous_;
    x_.col(0) = flying.x_.col(0);
    lambda_.col(0) = flying.lambda_.col(0);
    qp_.recall(flying.qp_, false);
    return;
  }
  const Memory& m = flying.before_;
  has_previous_ = m.has_previous;
  x_.col(0) = m.x0;
  lambda_.col(0) = m.lambda0;
  qp_.restore(m.qp);
}

template <>
void Barrier<6>::solve(const Mat3& R0, const Vec6& b) {
  const SolveTimes::Timer timer(times_);
  save(before_);
  // (19.10) a = −s μ̄_prev, as in (19.1).
  if (has_previous_ && smoothing_ > 0.0) a_ = -smoothing_ * x_.col(0);
  solve_at(R0, b, [&](double margin) { qp_.solve(R0, b, margin); });
}

template <>
void Barrier<3>::solve(const Vec3& F, const Eigen::Ref<const Eigen::VectorXd>& ref) {
  const SolveTimes::Timer timer(times_);
  save(before_);
  // (19.16) a = −μ_ref − s μ_prev: the objective |μ − μ_ref|² + s|μ − μ_prev|².
  a_ = -ref;
  if (has_previous_ && smoothing_ > 0.0) a_ -= smoothing_ * x_.col(0);
  solve_at(Mat3::Identity(), F, [&](double margin) { qp_.solve(F, ref, margin); });
}

// (19.10) at order 0: the rows at R_0, then Newton's method (19.12) from the last
// solution or the QP's, pushed inside (19.14).
template <int M>
template <class QpStart>
void Barrier<M>::solve_at(const Mat3& R0, const VecM& b, QpStart&& qp_start) {
  for (int j = 0; j < mi_; ++j) {  // (19.2)–(19.5) R_0ᵀw; a plane's (19.21) n + R_0ᵀw
    c_[static_cast<std::size_t>(j)][0] = R0.transpose() * qp_.normal(j);
    if (qp_.plane(j)) c_[static_cast<std::size_t>(j)][0] += qp_.plane_normal(j);
  }
  // A slack the start keeps, about what the barrier leaves a binding bound (τ/(2μ_j),
  // μ_j of the size of the wrench).
  const double sigma = half_tau_ / (1.0 + b.template lpNorm<Eigen::Infinity>());
  VecM lambda = lambda_.col(0);
  bool converged = false;
  if (has_previous_) {  // the last solution, pushed inside the bounds at R_0
    xk_ = x_.col(0);
    converged = inside(xk_, R0, sigma) && newton(lambda, b);
  }
  if (!converged) {  // the QP's solution pushed inside
    qp_start(0.0);
    if (qp_.softened())
      throw ControlSingularity(
          "the barrier force allocation (docs/model.md (19.10)): no link forces within the "
          "bounds give the wrench, so none strictly inside them do (the nearest that do are "
          "held by " +
          allocation_bound_keys(qp_.active_bounds()) + ")");
    xk_ = qp_.mu_bar(0);
    lambda = qp_.lambda();
    if (!inside(xk_, R0, sigma)) {
      // A plane's row the vertical links do not meet: the QP with every bound raised by
      // σ gives a point σ inside them all (19.14).
      qp_start(sigma);
      if (qp_.softened())
        throw ControlSingularity(
            "the barrier force allocation (docs/model.md (19.14)): no link forces inside "
            "the bounds and the separation planes by " +
            number_text(sigma) + " N give the wrench (the nearest that do are held by " +
            allocation_bound_keys(qp_.active_bounds()) + ")");
      xk_ = qp_.mu_bar(0);
      lambda = qp_.lambda();
    }
    if (!newton(lambda, b))
      throw ControlSingularity(
          "the barrier force allocation (docs/model.md (19.12)): Newton's method did not "
          "converge in " + std::to_string(max_iterations) + " steps");
  }
  x_.col(0) = xk_;
  lambda_.col(0) = lambda;
  has_previous_ = true;
}

// (19.13) Coefficient k: the residual (19.11) is linear in the unknown x_k, λ_k, through
// the Newton matrix at the solution. Its coefficient k with x_k = λ_k = 0 is
//   R_k = −(τ/2) Σ_j (c_j/r_j)_k|_{x_k=0},  (1/r)_k = −(1/r_0) Σ_{m=1..k} r_m (1/r)_{k−m},
// (a is held, G and b_j constant; a point load's R_k adds a_k = −μ_ref,k, its rows are
// constant), so H x_k − Pᵀλ_k = −R_k and P x_k = b_k:
//   S λ_k = b_k + P H⁻¹ R_k,   x_k = H⁻¹ (Pᵀλ_k − R_k).
template <>
void Barrier<6>::derive(int k, const Mat3& Rk, const Vec6& bk) {
  grad_.setZero();  // R_k: a is held
  derive_at(k, &Rk, bk);
}

// (19.17): R_k starts from a_k = −μ_ref,k (μ_prev held); the rows are constant.
template <>
void Barrier<3>::derive(int k, const Vec3& Fk, const Eigen::Ref<const Eigen::VectorXd>& ref_k) {
  grad_ = -ref_k;
  derive_at(k, nullptr, Fk);
}

template <int M>
void Barrier<M>::derive_at(int k, const Mat3* Rk, const VecM& bk) {
  for (int j = 0; j < mi_; ++j) {
    const auto s = static_cast<std::size_t>(j);
    const int at = 3 * qp_.link(j);
    auto& c = c_[s];
    auto& r = r_[s];
    auto& inv = inv_[s];
    c[k] = Rk ? Vec3(Rk->transpose() * qp_.normal(j)) : Vec3(Vec3::Zero());
    double rk = 0.0;
    for (int m = 1; m <= k; ++m) rk += c[m].dot(x_.col(k - m).segment<3>(at));
    r[k] = rk;
    double sum = 0.0;
    for (int m = 1; m <= k; ++m) sum += r[m] * inv[k - m];
    Vec3 cr = (-inv[0] * sum) * c[0];
    for (int m = 1; m <= k; ++m) cr += inv[k - m] * c[m];
    grad_.segment<3>(at) -= half_tau_ * cr;
  }
  VecM rhs = bk;
  for (std::size_t i = 0; i < n_; ++i)
    rhs += Pi_[i] * (Hinv_[i] * grad_.segment<3>(3 * static_cast<Eigen::Index>(i)));
  const VecM lk = S_.solve(rhs);
  lambda_.col(k) = lk;
  for (std::size_t i = 0; i < n_; ++i) {
    const auto at = 3 * static_cast<Eigen::Index>(i);
    x_.col(k).segment<3>(at) = Hinv_[i] * (Pi_[i].transpose() * lk - grad_.segment<3>(at));
  }
  // The slacks' and reciprocals' coefficient k complete, for the orders after k.
  for (int j = 0; j < mi_; ++j) {
    const auto s = static_cast<std::size_t>(j);
    auto& r = r_[s];
    auto& inv = inv_[s];
    r[k] += c_[s][0].dot(x_.col(k).segment<3>(3 * qp_.link(j)));
    double sum = 0.0;
    for (int m = 1; m <= k; ++m) sum += r[m] * inv[k - m];
    inv[k] = -inv[0] * sum;
  }
}

template class Barrier<6>;
template class Barrier<3>;

}  // namespace multilift::detail

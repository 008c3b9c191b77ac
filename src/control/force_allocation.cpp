// The force allocation QP of the rigid-body controller and its derivatives along the law's
// jets (docs/model.md §19). See force_allocation.hpp.
#include "force_allocation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "multilift/geometry/so3.hpp"
#include "multilift/model/rotors.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::detail {

namespace {
// (19.6): the weight of the wrench's slack against the link forces' own, ½W|s|² against
// ½g|μ̄|². 1e6 leaves a residual of about 1e-6 of what the inequalities cost in |μ̄|² where
// the wrench cannot be met, and keeps the KKT system's condition near 1e6, far from
// losing the digits the sensitivity (19.9) needs.
constexpr double slack_weight = 1e6;
// The faces of the pyramid inscribed in the cone (19.5).
constexpr int cone_faces = 8;

// The most vehicles `separation` takes: n(n − 1) plane rows.
constexpr std::size_t max_separated_vehicles = 32;

// Per link: (19.2), the ceiling (19.3)–(19.4), the cone's faces (19.5); and the planes'.
int inequality_count(std::size_t n, const AllocationConfig& config,
                     const std::vector<SeparationRow>& planes) {
  return static_cast<int>(n) * (2 + (config.max_angle > 0.0 ? cone_faces : 0)) +
         static_cast<int>(planes.size());
}

// (19.21) A plane's row n·μ_i ≥ β|μ_i| (β: n·d_i's least value), made linear in μ_i. For
// β > 0 through |μ_i| ≤ (−e3·μ_i)/cos θ, which the cone (19.5) keeps: n·μ_i − (β/cos θ)
// (−e3·μ_i) ≥ 0, its inertial part w = (β/cos θ) e3; otherwise through |μ_i| ≥ T_min,
// which (19.2) keeps: n·μ_i ≥ β T_min. Either way a μ_i meeting it meets n·μ_i ≥ β|μ_i|.
SeparationRow plane_row(int link, const Vec3& n, double beta, const AllocationConfig& config) {
  const double cos_theta = std::cos(config.max_angle * std::numbers::pi / 180.0);
  if (beta > 0.0) return {link, n, (beta / cos_theta) * e3, 0.0};
  return {link, n, Vec3::Zero(), beta * config.tension_min};
}

// The unit horizontal part of v, or e1 where it has none (two points one above the other).
Vec3 horizontal_unit(const Vec3& v) {
  const Vec3 h(v.x(), v.y(), 0.0);
  return h.norm() > 1e-9 ? Vec3(h.normalized()) : e1;
}
}  // namespace

std::vector<SeparationRow> separation_rows(const std::vector<Vec3>& a, const std::vector<Vec3>& p,
                                           const std::vector<double>& l,
                                           const AllocationConfig& config) {
  std::vector<SeparationRow> rows;
  const double r = config.separation;
  if (!(r > 0.0)) return rows;
  // Two rows per pair: the dense QP (docs/qp.md) is for teams of a few vehicles, and its
  // workspaces grow with the square of the rows (n = 200 took gigabytes to set up).
  if (p.size() > max_separated_vehicles)
    throw SpecError("controller.allocation.separation",
                    "keeps each pair of vehicles apart by a plane of its own, 2 rows per pair: "
                    "with " +
                        std::to_string(p.size()) + " vehicles that is " +
                        std::to_string(p.size() * (p.size() - 1)) +
                        " rows, beyond what the dense QP is for (at most " +
                        std::to_string(max_separated_vehicles) + " vehicles with separation)");
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      // Vehicle i at a_i + l_i d_i, d_i = μ̄_i/|μ̄_i|; the plane through m = (p_i + p_j)/2:
      // n·(a_i − m) + l_i n·d_i ≥ r/2, so n·d_i ≥ β_i = (r/2 − n·(a_i − m))/l_i, and the
      // other side with −n.
      const Vec3 n = horizontal_unit(p[i] - p[j]);
      const Vec3 m = 0.5 * (p[i] + p[j]);
      const double beta_i = (0.5 * r - n.dot(a[i] - m)) / l[i];
      const double beta_j = (0.5 * r + n.dot(a[j] - m)) / l[j];
      // n·d ≤ 1 for a unit d: beyond it no link direction keeps the pair r apart (and a
      // β of 1e200 overflowed the rows, which the QP then dropped without a word).
      if (!(beta_i <= 1.0 && beta_j <= 1.0))
        throw SpecError(
            "controller.allocation.separation",
            "vehicles " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + " cannot be " +
                number_text(r) +
                " m apart: on either side of the plane between them their links reach at most " +
                number_text(2.0 * std::min(l[i] + n.dot(a[i] - m), l[j] - n.dot(a[j] - m))) +
                " m (docs/model.md (19.21))");
      rows.push_back(plane_row(static_cast<int>(i), n, beta_i, config));
      rows.push_back(plane_row(static_cast<int>(j), -n, beta_j, config));
    }
  return rows;
}

std::vector<SeparationRow> separation_rows(const std::vector<Vec3>& r_d, const Vec3& s_d,
                                           const std::vector<double>& l,
                                           const AllocationConfig& config) {
  // Q of (17) at F_d = −e3 (hovering): col3 = e3, col2 = e3 × s_d/|e3 × s_d|.
  const Vec3 col3 = e3, col2 = e3.cross(s_d).normalized(), col1 = col2.cross(col3);
  std::vector<Vec3> at;  // the vehicles relative to the load, −l_i q_id
  for (std::size_t i = 0; i < r_d.size(); ++i) {
    const Vec3& d = r_d[i];
    at.push_back(-l[i] * (d.x() * col1 + d.y() * col2 + d.z() * col3));
  }
  return separation_rows(std::vector<Vec3>(at.size(), Vec3::Zero()), at, l, config);
}

Eigen::MatrixXd sum_matrix(std::size_t n) {
  Eigen::MatrixXd P(3, 3 * n);
  for (std::size_t i = 0; i < n; ++i) P.block<3, 3>(0, 3 * i) = Mat3::Identity();
  return P;
}

std::vector<double> link_ceilings(const Model& model) {
  std::vector<double> ceiling(model.n(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < model.n(); ++i)
    if (const Rotors* r = model.rotors(i))
      ceiling[i] = 4.0 * r->parameters().thrust_max - model.m(i) * std::abs(model.g());
  return ceiling;
}

Eigen::MatrixXd wrench_matrix(const std::vector<Vec3>& rho) {
  Eigen::MatrixXd P(6, 3 * rho.size());
  for (std::size_t i = 0; i < rho.size(); ++i) {
    P.block<3, 3>(0, 3 * i) = Mat3::Identity();
    P.block<3, 3>(3, 3 * i) = hat(rho[i]);
  }
  return P;
}

ForceAllocation::ForceAllocation(const std::vector<Vec3>& rho, const AllocationConfig& config,
                                 const std::vector<double>& ceiling,
                                 const std::vector<SeparationRow>& planes)
    : ForceAllocation(wrench_matrix(rho), config, ceiling, planes) {}

ForceAllocation::ForceAllocation(std::size_t n, const AllocationConfig& config,
                                 const std::vector<double>& ceiling,
                                 const std::vector<SeparationRow>& planes)
    : ForceAllocation(sum_matrix(n), config, ceiling, planes) {
  ref_ = Eigen::MatrixXd::Zero(nv_, max_order + 1);
  // (19.2)–(19.5) on the inertial link forces: the rows w, constant.
  for (int r = 0; r < first_plane_; ++r) Ci_.row(r).segment<3>(3 * link_[r]) = w_[r];
  for (int r = first_plane_; r < mi_; ++r)  // (19.22), inertial
    Ci_.row(r).segment<3>(3 * link_[r]) = plane_n_[r - first_plane_] + w_[r];
}

ForceAllocation::ForceAllocation(const Eigen::MatrixXd& P, const AllocationConfig& config,
                                 const std::vector<double>& ceiling,
                                 const std::vector<SeparationRow>& planes)
    : n_(static_cast<std::size_t>(P.cols() / 3)),
      nv_(static_cast<int>(P.cols())),
      me_(static_cast<int>(P.rows())),
      g_(1.0 + config.smoothing),
      smoothing_(config.smoothing),
      weight_(slack_weight * (1.0 + config.smoothing)),
      warm_(config.warm_start),
      qp_(nv_, me_, inequality_count(n_, config, planes)),
      soft_(nv_ + me_, me_, inequality_count(n_, config, planes)) {
  const double theta = config.max_angle * std::numbers::pi / 180.0;
  std::vector<double> bounds;
  for (std::size_t i = 0; i < n_; ++i) {
    const int l = static_cast<int>(i);
    // (19.2) tautness: the upward component −e3·μ_i ≥ T_min.
    link_.push_back(l);
    kind_.push_back(AllocationBound::tension_min);
    w_.push_back(-e3);
    bounds.push_back(config.tension_min);
    // (19.3), (19.4) the ceiling on the upward component: T_max cos θ, and the thrust the
    // vehicle's rotors leave after its weight.
    double top = std::numeric_limits<double>::infinity();
    AllocationBound from = AllocationBound::tension_max;
    if (config.tension_max > 0.0) top = config.tension_max * std::cos(theta);
    if (i < ceiling.size() && ceiling[i] < top) top = ceiling[i], from = AllocationBound::thrust;
    if (std::isfinite(top)) {
      if (!(top > config.tension_min))
        throw SpecError("controller.allocation.tension.min",
                        "vehicle " + std::to_string(i + 1) +
                            " can give its link an upward force "
                            "of at most " +
                            number_text(top) +
                            " N (its rotors' thrust after its "
                            "weight, or T_max cos(max_angle)), not the " +
                            number_text(config.tension_min) + " N of tension.min");
      link_.push_back(l);
      kind_.push_back(from);
      w_.push_back(e3);
      bounds.push_back(-top);
    }
    // (19.5) the cone: h_j·μ_i ≤ κ (−e3·μ_i), κ = tan θ cos(π/8), the faces of the
    // pyramid whose edges lie on the cone (inscribed: any μ_i meeting them is inside it).
    if (theta > 0.0) {
      const double kappa = std::tan(theta) * std::cos(std::numbers::pi / cone_faces);
      for (int j = 0; j < cone_faces; ++j) {
        const double phi = 2.0 * std::numbers::pi * j / cone_faces;
        link_.push_back(l);
        kind_.push_back(AllocationBound::max_angle);
        w_.push_back(-kappa * e3 - Vec3(std::cos(phi), std::sin(phi), 0.0));
        bounds.push_back(0.0);
      }
    }
  }
  // (19.21), (19.22) the planes between pairs of vehicles, rows n + R_0ᵀw.
  first_plane_ = static_cast<int>(w_.size());
  for (const SeparationRow& p : planes) {
    link_.push_back(p.link), w_.push_back(p.w), bounds.push_back(p.b);
    kind_.push_back(AllocationBound::separation);
    plane_n_.push_back(p.n);
  }
  mi_ = static_cast<int>(w_.size());
  b_ = Eigen::Map<const Eigen::VectorXd>(bounds.data(), mi_);
  bi_ = b_;
  P_ = P;
  Ci_ = Eigen::MatrixXd::Zero(mi_, nv_);
  G_ = g_ * Eigen::MatrixXd::Identity(nv_, nv_);
  a_ = Eigen::VectorXd::Zero(nv_);
  // (19.6) the softened problem: variables [μ̄; s], P μ̄ + s = b, ½W|s|² added.
  const int ns = nv_ + me_;
  Gs_ = Eigen::MatrixXd::Zero(ns, ns);
  Gs_.diagonal().head(nv_).setConstant(g_);
  Gs_.diagonal().tail(me_).setConstant(weight_);
  Ces_ = Eigen::MatrixXd::Zero(me_, ns);
  Ces_.leftCols(nv_) = P_;
  Ces_.rightCols(me_).setIdentity();
  Cis_ = Eigen::MatrixXd::Zero(mi_, ns);
  as_ = Eigen::VectorXd::Zero(ns);
  b0_ = Eigen::VectorXd::Zero(me_);
  lambda_ = Eigen::VectorXd::Zero(me_);
  mu_ = Eigen::VectorXd::Zero(mi_);
  active_.reserve(mi_);
  warm_set_.reserve(mi_);
  const int m = me_ + mi_;
  C0_ = Eigen::MatrixXd::Zero(m, ns);
  S_ = Eigen::MatrixXd::Zero(m, m);
  x_ = Eigen::MatrixXd::Zero(ns, max_order + 1);
  nu_ = Eigen::MatrixXd::Zero(m, max_order + 1);
  r1_ = Eigen::VectorXd::Zero(ns);
  r2_ = Eigen::VectorXd::Zero(m);
  rows_.assign(static_cast<std::size_t>(mi_) * (max_order + 1), Vec3::Zero());
  prepare(before_);
}

void ForceAllocation::prepare(Memory& m) const {
  m.mu_bar = Eigen::VectorXd::Zero(nv_);
  m.active.reserve(static_cast<std::size_t>(mi_));
}

void ForceAllocation::save(Memory& m) const {
  m.has_previous = has_previous_;
  m.mu_bar = x_.col(0).head(nv_);
  m.active.assign(active_.begin(), active_.end());
}

void ForceAllocation::restore(const Memory& m) {
  has_previous_ = m.has_previous;
  x_.col(0).head(nv_) = m.mu_bar;
  active_.assign(m.active.begin(), m.active.end());
}

void ForceAllocation::recall(const ForceAllocation& flying, bool before_last) {
  if (before_last) {
    restore(flying.before_);
    return;
  }
  has_previous_ = flying.has_previous_;
  x_.col(0).head(nv_) = flying.x_.col(0).head(nv_);
  active_.assign(flying.active_.begin(), flying.active_.end());
}

void ForceAllocation::solve(const Mat3& R0, const Vec6& b) {
  const SolveTimes::Timer timer(times_);
  save(before_);
  b0_ = b;
  // (19.2)–(19.5) in the body-frame variables: w·μ_i = (R_0ᵀw)·μ̄_i.
  for (int r = 0; r < first_plane_; ++r)
    Ci_.row(r).segment<3>(3 * link_[r]) = (R0.transpose() * w_[r]);
  for (int r = first_plane_; r < mi_; ++r)  // (19.21): n in the load's frame
    Ci_.row(r).segment<3>(3 * link_[r]) = plane_n_[r - first_plane_] + R0.transpose() * w_[r];
  // (19.1) a = −s μ̄_prev, the last solve's μ̄ held; none before the first.
  if (has_previous_ && smoothing_ > 0.0) a_ = -smoothing_ * x_.col(0).head(nv_);
  solve_qp();
}

void ForceAllocation::solve(const Mat3& R0, const Vec6& b, double margin) {
  bi_ = b_.array() + margin;
  solve(R0, b);
  bi_ = b_;
}

void ForceAllocation::solve(const Vec3& F, const Eigen::Ref<const Eigen::VectorXd>& ref,
                            double margin) {
  bi_ = b_.array() + margin;
  solve(F, ref);
  bi_ = b_;
}

void ForceAllocation::solve(const Vec3& F, const Eigen::Ref<const Eigen::VectorXd>& ref) {
  const SolveTimes::Timer timer(times_);
  save(before_);
  b0_ = F;  // the rows are constant, set with the allocation
  // (19.16) a = −μ_ref − s μ_prev: the objective |μ − μ_ref|² + s|μ − μ_prev|².
  ref_.col(0) = ref;
  a_ = -ref;
  if (has_previous_ && smoothing_ > 0.0) a_ -= smoothing_ * x_.col(0).head(nv_);
  solve_qp();
}

void ForceAllocation::solve_qp() {
  const Eigen::VectorXd& b = b0_;
  warm_set_.clear();
  if (warm_) warm_set_.insert(warm_set_.end(), active_.begin(), active_.end());
  qp::Summary s = qp_.solve(G_, a_, P_, b, Ci_, bi_, warm_set_);
  const qp::DenseQp* used = &qp_;
  softened_ = false;
  slack_ = 0.0;
  if (s.status == qp::Status::infeasible) {
    // (19.6): no link forces within the bounds give the wrench; the nearest that do.
    Cis_.leftCols(nv_) = Ci_;
    as_.head(nv_) = a_;
    s = soft_.solve(Gs_, as_, Ces_, b, Cis_, bi_, warm_set_);
    used = &soft_;
    softened_ = true;
  }
  if (s.status == qp::Status::infeasible && softened_) {
    // The softened problem gives up only the wrench: infeasible, the bounds contradict
    // each other. Those active where the method stopped, and the one it could not add.
    std::uint32_t mask = bounds_of(used->active());
    if (const int r = used->blocking(); r >= 0) mask |= bounds_of(std::span<const int>(&r, 1));
    throw ControlSingularity(
        "the force allocation (docs/model.md §19) ended infeasible: no link forces meet its "
        "bounds at all, whatever the wrench (" +
        allocation_bound_keys(mask) + " contradict each other)");
  }
  if (s.status != qp::Status::optimal)
    throw ControlSingularity(std::string("the force allocation (docs/model.md §19) ended ") +
                             qp::to_string(s.status) + ": no link forces found");
  iterations_ = s.iterations;
  nvar_ = softened_ ? nv_ + me_ : nv_;
  x_.col(0).head(nvar_) = used->x();
  lambda_ = used->lambda();
  mu_ = used->mu();
  const std::span<const int> active = used->active();
  active_.assign(active.begin(), active.end());
  if (softened_) {
    slack_ = used->x().tail(me_).norm();
    times_.soften(slack_, active_bounds());  // the run's warning (Simulator::warnings)
  }
  has_previous_ = true;
  factor_kkt();
}

std::uint32_t ForceAllocation::bounds_of(std::span<const int> rows) const {
  std::uint32_t mask = 0;
  for (const int r : rows) mask |= 1u << static_cast<unsigned>(kind_[static_cast<std::size_t>(r)]);
  return mask;
}

// (19.8) The KKT system of the active set A at order 0, K₀ [x; ν] = [−a; d] with
// K₀ = [G −C₀ᵀ; C₀ 0]: G is diagonal, so K₀ is solved through the Schur complement
// S = C₀ G⁻¹ C₀ᵀ, positive definite because the solver keeps A's normals, with the
// equalities', linearly independent.
void ForceAllocation::factor_kkt() {
  const int q = static_cast<int>(active_.size());
  const int m = me_ + q;
  ginv_s_ = 1.0 / weight_;
  const Eigen::MatrixXd& Ce = softened_ ? Ces_ : P_;
  for (int r = 0; r < me_; ++r)
    for (int c = 0; c < nvar_; ++c) C0_(r, c) = Ce(r, c);
  for (int p = 0; p < q; ++p) {
    for (int c = 0; c < nvar_; ++c) C0_(me_ + p, c) = c < nv_ ? Ci_(active_[p], c) : 0.0;
    nu_(me_ + p, 0) = mu_(active_[p]);
  }
  for (int r = 0; r < me_; ++r) nu_(r, 0) = lambda_(r);
  const double ginv = 1.0 / g_;
  for (int r = 0; r < m; ++r)
    for (int c = 0; c <= r; ++c) {
      double sum = 0.0;
      for (int v = 0; v < nvar_; ++v) sum += C0_(r, v) * C0_(c, v) * (v < nv_ ? ginv : ginv_s_);
      S_(r, c) = sum;
    }
  // Cholesky S = L Lᵀ in place (lower triangle).
  for (int j = 0; j < m; ++j) {
    double d = S_(j, j);
    for (int p = 0; p < j; ++p) d -= S_(j, p) * S_(j, p);
    if (!(d > 0.0))
      throw ControlSingularity(
          "the force allocation's active constraints are dependent (docs/model.md (19.8))");
    d = std::sqrt(d);
    S_(j, j) = d;
    for (int r = j + 1; r < m; ++r) {
      double v = S_(r, j);
      for (int p = 0; p < j; ++p) v -= S_(r, p) * S_(j, p);
      S_(r, j) = v / d;
    }
  }
}

// (19.9) Coefficient k of the KKT system along the jets: with G constant and a held,
//   G x_k − C₀ᵀ ν_k = Σ_{j=1..k} C_jᵀ ν_{k−j}         =: r₁
//   C₀ x_k          = d_k − Σ_{j=1..k} C_j x_{k−j}     =: r₂
// where C_j is coefficient j of the rows (nonzero for the inequalities only, R_0ᵀw) and
// d_k that of the right sides (the wrench's for the equalities, 0 for the constant bounds).
// Then S ν_k = r₂ − C₀ G⁻¹ r₁ and x_k = G⁻¹ (r₁ + C₀ᵀ ν_k).
void ForceAllocation::derive(int k, const Mat3& Rk, const Vec6& bk) {
  r1_.head(nvar_).setZero();
  for (int r = 0; r < 6; ++r) r2_(r) = bk(r);
  derive_kkt(k, &Rk);
}

// (19.17) The point load's rows are constant (C_j = 0 for j ≥ 1); its objective's
// reference moves: coefficient k of −a is μ_ref,k, in r₁.
void ForceAllocation::derive(int k, const Vec3& Fk, const Eigen::Ref<const Eigen::VectorXd>& ref_k) {
  ref_.col(k) = ref_k;
  r1_.head(nvar_).setZero();
  r1_.head(nv_) = ref_k;
  for (int r = 0; r < 3; ++r) r2_(r) = Fk(r);
  derive_kkt(k, nullptr);
}

void ForceAllocation::derive_kkt(int k, const Mat3* Rk) {
  const int q = static_cast<int>(active_.size());
  const int m = me_ + q;
  for (int p = 0; p < q; ++p) {
    if (!Rk) {  // constant rows: nothing of lower orders enters
      r2_(me_ + p) = 0.0;
      continue;
    }
    const int row = active_[p];
    const int at = 3 * link_[row];
    Vec3* C = &rows_[static_cast<std::size_t>(p) * (max_order + 1)];  // C_j of the row
    C[k] = Rk->transpose() * w_[row];
    double rhs = 0.0;
    for (int j = 1; j <= k; ++j) {
      const Vec3& c = C[j];
      r1_.segment<3>(at) += nu_(me_ + p, k - j) * c;
      rhs -= c.dot(x_.col(k - j).segment<3>(at));
    }
    r2_(me_ + p) = rhs;
  }
  const double ginv = 1.0 / g_;
  // t = r₂ − C₀ G⁻¹ r₁, then ν_k = L⁻ᵀ L⁻¹ t in place in nu_.col(k).
  for (int r = 0; r < m; ++r) {
    double v = r2_(r);
    for (int c = 0; c < nvar_; ++c) v -= C0_(r, c) * r1_(c) * (c < nv_ ? ginv : ginv_s_);
    nu_(r, k) = v;
  }
  for (int r = 0; r < m; ++r) {
    double v = nu_(r, k);
    for (int p = 0; p < r; ++p) v -= S_(r, p) * nu_(p, k);
    nu_(r, k) = v / S_(r, r);
  }
  for (int r = m - 1; r >= 0; --r) {
    double v = nu_(r, k);
    for (int p = r + 1; p < m; ++p) v -= S_(p, r) * nu_(p, k);
    nu_(r, k) = v / S_(r, r);
  }
  for (int c = 0; c < nvar_; ++c) {
    double v = r1_(c);
    for (int r = 0; r < m; ++r) v += C0_(r, c) * nu_(r, k);
    x_(c, k) = v * (c < nv_ ? ginv : ginv_s_);
  }
}

}  // namespace multilift::detail

// The full-pose law of a rigid-body load (docs/model.md §16, after T. Lee, "Geometric
// control of quadrotor UAVs transporting a cable-suspended rigid body", CDC 2014): the
// load's position and attitude errors (16.1), the desired force and moment (16.2),
// (16.3), their minimum-norm distribution over the links (16.4), q_id (16.5), the link law
// (23)–(24) and u_i (16.6), then the vehicles' attitude law (27)–(30) of attitude_law.cpp.
// The desired attitude R_0d(t) = Rz(ψ(t)) R of the reference (reference.attitude, or the
// waypoints' yaw; (16.8)) turns about e3, so that R_0d Ω_0d = ψ̇ e3, R_0d Ω̇_0d = ψ̈ e3.
//
// As formation_law.cpp does for the point load, the law is evaluated on jets along its
// own closed loop with thrust u_i applied directly (the simplified model, §4), so that
// q_id, ω_id, ω̇_id and u_i come with their exact time derivatives. Along that loop the
// load moves under the forces μ_i of (16.6) alone (16.7): the attachment points'
// accelerations a_i enter u_i and cancel in the links' tensions. One vehicle per jet,
// not in lanes: n is small and the law is evaluated once per stage; the u_i are put in
// the attitude law's lanes at the end.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "attitude_law.hpp"
#include "barrier_allocation.hpp"
#include "force_allocation.hpp"
#include "formation_law.hpp"
#include "jet.hpp"
#include "law_kernel.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/reference/trajectories.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {
namespace {

// The orders (formation_law.cpp has the same): q_id to order 4 gives ω_id to 3 and ω̇_id to
// 2, hence ω̇_i and u_i to 2, what the attitude law takes; μ_i to order 3 gives ẍ_0 to 3
// (x_0 to 5) and Ω̇_0 to 3 (R_0 and Ω_0 to 4), what F_d and M_d need at order 4.
constexpr int top_order = 4;
constexpr int mu_order = 3;
constexpr int u_order = 2;
static_assert(top_order + 1 == Jet::N && mu_order + 2 == Jet::N);

// One link's terms, along the closed loop from the current state.
struct RigidLink {
  // Constants: the rows of Pᵀ(P Pᵀ)⁻¹ of vehicle i (16.4), μ̄_i = A b_F + B b_M, and ρ_i.
  Mat3 A, B;
  Vec3 rho;
  double m = 0.0, ml = 0.0;
  JVec mu_bar;                              // μ̄_i (16.4), body frame
  JVec mu_d;                                // μ_id = R_0 μ̄_i (16.4), inertial
  Jet mu_d2, mu_d_norm;                     // |μ_id|², |μ_id|
  Reciprocal mu_d_norm_r;                   // of |μ_id|
  JVec q_d, q_d_dot, omega_d, omega_d_dot;  // (16.5), ω_id = q_id × q̇_id, ω̇_id
  JVec q, omega, q_dot;                     // q_i, ω_i, q̇_i = ω_i × q_i (1)
  JVec e_q, e_omega, omega_dot;             // (23), ω̇_i of (24)
  Jet q_dot_omega_d, q_dot_omega_d_dot;     // q_i·ω_id, q_i·ω̇_id
  Jet along;                                // q_i·μ_id
  JVec mu;                                  // μ_i = (q_i·μ_id) q_i (16.6)
  JVec mu_body;                             // R_0ᵀ μ_i
  JVec rho_x_W;                             // Ω_0 × ρ_i
  Jet ww;                                   // |ω_i|²
  JVec a;                                   // a_i (16.6)
  JVec u;                                   // u_i (16.6)
  // The integral term across the link (17.3): Δ̄_i along the loop, its rate, the sum
  // e_ωi + c_q e_qi it integrates, and the part (I - q_i q_iᵀ) Δ̄_i taken from u_i.
  JVec D, D_rate, s, PD;
  Jet qD;  // q_i·Δ̄_i
  bool D_bounded = false;  // (17.4) at its bound, moving outward: D_unit
  Vec3 D_unit = Vec3::Zero();
};

struct RigidJets {
  JVec X, Xd, Xd_dot, Xd_ddot;  // x_0 along the loop; x_0d, ẋ_0d, ẍ_0d
  JVec R[3];                    // the columns R_0 e_j along the loop
  JVec W, JW, W_dot;            // Ω_0, J_0 Ω_0, Ω̇_0
  JVec Rd[3];                   // the columns R_0d e_j, functions of t alone
  Jet psi_dot, psi_ddot;        // ψ̇, ψ̈ of R_0d = Rz(ψ) R (16.8), functions of t alone
  JVec Wd, JWd;                 // R_0ᵀR_0d Ω_0d = ψ̇ R_0ᵀe3 (16.8), J_0 times it
  JVec e_W;                     // e_Ω0 (16.1)
  JVec e_R, F_d, F_b, M_d;      // (16.1), (16.2), R_0ᵀ F_d, (16.3)
  JVec sum_mu, tau;             // Σ μ_i, Σ ρ_i × R_0ᵀ μ_i
  // The integral terms of the load (17.1), (17.2): Δ̄_y, Δ̄_R0 along the loop and their
  // rates, each with its bound (17.4).
  JVec D_y, D_R, D_y_rate, D_R_rate;
  bool D_y_bounded = false, D_R_bounded = false;
  Vec3 D_y_unit = Vec3::Zero(), D_R_unit = Vec3::Zero();
  std::vector<RigidLink> links;
};

// Coefficient k of R_0 v, v a body vector jet: Σ_j v_j R_0 e_j.
Vec3 rotate_at(const JVec (&R)[3], const JVec& v, int k) {
  return scale_at(v.x, R[0], k) + scale_at(v.y, R[1], k) + scale_at(v.z, R[2], k);
}
// Coefficient k of R_0ᵀ v: the components e_j·R_0ᵀ v = (R_0 e_j)·v.
Vec3 unrotate_at(const JVec (&R)[3], const JVec& v, int k) {
  return {dot_at(R[0], v, k), dot_at(R[1], v, k), dot_at(R[2], v, k)};
}

// Coefficient k of q̇_i = ω_i × q_i (1), and from it coefficient k + 1 of q_i.
void integrate_link_at(RigidLink& L, int k) {
  const Vec3 s = cross_at(L.omega, L.q, k);
  L.q_dot.set_coefficient(k, s);
  L.q.set_coefficient(k + 1, (1.0 / (k + 1)) * s);
}

// Coefficient m of the link law (23)–(24), as link_at of formation_law.cpp for one link;
// then ω_i to order m + 1 and q_i to m + 2.
void link_at(const Gains& g, bool exact, RigidLink& L, int m) {
  const JVec& q = L.q;
  L.omega_d_dot.set_coefficient(m, double(m + 1) * L.omega_d.coefficient(m + 1));  // ω̇_id
  L.e_q.set_coefficient(m, cross_at(L.q_d, q, m));                                 // (23)
  L.q_dot_omega_d.c[m] = dot_at(q, L.omega_d, m);                                  // q_i·ω_id
  L.e_omega.set_coefficient(m, L.omega.coefficient(m) + scale_at(L.q_dot_omega_d, q, m) -
                                   L.omega_d.coefficient(m));  // (23) ω_i + q̂²ω_id
  Vec3 v = -g.k_q * L.e_q.coefficient(m) - g.k_omega * L.e_omega.coefficient(m) -
           scale_at(L.q_dot_omega_d, L.q_dot, m);  // (24)
  if (exact) {
    L.q_dot_omega_d_dot.c[m] = dot_at(q, L.omega_d_dot, m);                   // q_i·ω̇_id
    v += L.omega_d_dot.coefficient(m) - scale_at(L.q_dot_omega_d_dot, q, m);  // (24) -q̂²ω̇_id
  }
  L.omega_dot.set_coefficient(m, v);                    // (24) ω̇_i
  L.omega.set_coefficient(m + 1, (1.0 / (m + 1)) * v);  // (24)
  integrate_link_at(L, m + 1);
}

}  // namespace

void load_attitude_jets(const LoadAttitude& attitude, double t, JVec (&Rd)[3], Jet& psi_dot,
                        Jet& psi_ddot) {
  const Mat3& R = attitude.base();
  if (attitude.linear()) {  // ψ = w t: the columns' series in closed form
    const double w = attitude.yaw_rate();
    for (int j = 0; j < 3; ++j) Rd[j] = turning_about_e3(R.col(j), w, t);
    psi_dot = Jet(w);
    psi_ddot = Jet();
  } else {
    // ψ's Taylor coefficients ψ^(k)/k! to max_order = Jet::N + 1: ψ̇ to order N and ψ̈
    // to N - 1 = top_order, what stage() reads; cos ψ, sin ψ by their recurrence.
    static_assert(Reference::max_order >= Jet::N + 1 && top_order + 2 <= Reference::max_order);
    double psi[Reference::max_order + 1];
    attitude.yaw(t, Reference::max_order, psi);
    double fact = 1.0;  // k!
    for (int k = 1; k <= Reference::max_order; ++k) psi[k] /= (fact *= k);
    double sn[Jet::N + 1], cs[Jet::N + 1];
    sin_cos_series(psi, Jet::N, sn, cs);
    // Rz(ψ) c = (cos ψ c_x - sin ψ c_y, sin ψ c_x + cos ψ c_y, c_z), c = R e_j.
    for (int j = 0; j < 3; ++j) {
      const Vec3 c = R.col(j);
      for (int k = 0; k <= Jet::N; ++k)
        Rd[j].set_coefficient(k, Vec3(cs[k] * c.x() - sn[k] * c.y(), sn[k] * c.x() + cs[k] * c.y(),
                                      k == 0 ? c.z() : 0.0));
    }
    psi_ddot = Jet();
    for (int k = 0; k <= Jet::N; ++k) {
      psi_dot.c[k] = (k + 1) * psi[k + 1];
      if (k + 2 <= Reference::max_order) psi_ddot.c[k] = (k + 1) * (k + 2) * psi[k + 2];
    }
  }
}

namespace {

class RigidBodyKernel final : public LawKernel {
 public:
  RigidBodyKernel(const Model& model, const ControllerConfig& config, const Reference& reference)
      : model_(model),
        config_(config),
        reference_(reference),
        attitude_((model.n() + detail::lanes - 1) / detail::lanes),
        u_lanes_((model.n() + detail::lanes - 1) / detail::lanes) {
    const std::size_t n = model.n();
    if (!model.rigid_body())
      throw SpecError("type",
                      "the rigid-body controller needs payload.type: rigid-body (a point load "
                      "has no attitude to control); use relative or inertial");
    std::vector<Vec3> rho(n);
    for (std::size_t i = 0; i < n; ++i) rho[i] = model.rho(i);
    check_attachments(rho);
    // P = [I … I; ρ̂_1 … ρ̂_n] (16.4), constant: its minimum-norm inverse Pᵀ(P Pᵀ)⁻¹ once.
    const Eigen::MatrixXd P = wrench_matrix(rho);
    const Eigen::MatrixXd pinv = P.transpose() * (P * P.transpose()).inverse();
    J_.links.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      RigidLink& L = J_.links[i];
      L.A = pinv.block<3, 3>(3 * i, 0);
      L.B = pinv.block<3, 3>(3 * i, 3);
      L.rho = rho[i];
      L.m = model.m(i);
      L.ml = model.m(i) * model.l(i);
    }
    if (config.has_allocation && config.allocation.qp()) {
      std::vector<double> l(n);
      for (std::size_t i = 0; i < n; ++i) l[i] = model.l(i);
      if (config.allocation.barrier > 0.0)
        barrier_.emplace(rho, config.allocation, link_ceilings(model),
                         separation_rows(rho, rho, l, config.allocation));  // (19.10)
      else
        allocation_.emplace(rho, config.allocation, link_ceilings(model),
                            separation_rows(rho, rho, l, config.allocation));
    }
    set_inertia(model_, attitude_);
    set_gains(model_, config_, attitude_);
    set_b1(0.0);
    if (config.has_integral) {
      // The estimates are the controller's states in the plant's state (§17).
      const FactorBlock* load = model.space().find("integral");
      const FactorBlock* links = model.space().find("integral_links");
      if (!load || !links || load->factor->coordinates() != 6)
        throw SpecError("integral", "the state has no room for the integral terms");
      integral_x_ = load->x;
      integral_links_x_ = links->x;
      const IntegralGains& ig = config.integral;
      const double weight = model.total_mass() * std::abs(model.g());
      double reach = 0.0;
      for (std::size_t i = 0; i < n; ++i) reach = std::max(reach, rho[i].norm());
      limit_ = ig.force_bound(weight);
      limit_R0_ = ig.moment_bound(weight, reach);
    }
  }

  std::size_t lanes() const override { return 1; }
  bool bound_estimates(State& x) const override {
    bool bounded = bound_estimate(x.data() + integral_x_, limit_);     // Δ̄_y
    bounded |= bound_estimate(x.data() + integral_x_ + 3, limit_R0_);  // Δ̄_R0
    for (std::size_t i = 0; i < model_.n(); ++i)
      bounded |= bound_estimate(x.data() + integral_links_x_ + 3 * i, limit_);  // Δ̄_i
    return bounded;
  }
  double* integral_rates(double* r) const override {
    r = put_vec(r, J_.D_y_rate.value());                                   // (17.1)
    r = put_vec(r, J_.D_R_rate.value());                                   // (17.2)
    for (const RigidLink& L : J_.links) r = put_vec(r, L.D_rate.value());  // (17.3)
    return r;
  }
  const SolveTimes* allocation_times() const override {
    if (allocation_) return &allocation_->times();
    return barrier_ ? &barrier_->times() : nullptr;
  }
  void recall_allocation(const LawKernel& flying, bool before_last) override {
    if (!allocation_ && !barrier_) return;
    const RigidBodyKernel& f = same_kernel(*this, flying);
    recall_allocations(allocation_, barrier_, f.allocation_, f.barrier_, before_last);
  }

  void solve(double t, const State& x, ControlOutput& out, bool everything) override {
    const std::size_t n = model_.n();
    const auto t_bits = std::bit_cast<std::uint64_t>(t);
    if (!has_reference_ || t_bits != reference_t_) {
      has_reference_ = false;
      set_reference(t);
      reference_t_ = t_bits;
      has_reference_ = true;
    }
    closed_loop(x);
    const bool exact = config_.feedforward == Feedforward::exact;
    if (everything) {
      out.y_d = J_.Xd.value();
      out.e_y = x.y() - out.y_d;
      out.e_ydot = x.y_dot() - J_.Xd_dot.value();
      out.F_d = J_.F_d.value();
      out.e_R0 = J_.e_R.value();
      out.e_Omega0 = J_.e_W.value();
      out.M_d = J_.M_d.value();
    }
    if (allocation_)
      report_allocation(*allocation_, out);
    else if (barrier_)
      report_allocation(*barrier_, out);
    if (config_.has_integral) {
      out.Dhat_y = J_.D_y.value();
      out.Dhat_R0 = J_.D_R.value();
      out.Dhat_y_rate = J_.D_y_rate.value();
      out.Dhat_R0_rate = J_.D_R_rate.value();
    }
    for (std::size_t i = 0; i < n; ++i) {
      const RigidLink& L = J_.links[i];
      VehicleControl& v = out.vehicles[i];
      if (everything) {
        v.q_d = L.q_d.value();
        v.omega_d = L.omega_d.value();
        v.omega_d_dot = exact ? L.omega_d_dot.value() : Vec3::Zero();
        v.e_q = L.e_q.value();
        v.e_omega = L.e_omega.value();
        v.mu = L.mu.value();
      }
      v.u = L.u.value();
      if (config_.has_integral && everything) {
        v.Dhat = L.D.value();
        v.Dhat_rate = L.D_rate.value();
      }
      if (config_.model != AttitudeModel::full) without_attitude(v);
    }
    if (config_.model == AttitudeModel::full) {
      if (config_.b1_rate != 0.0) set_b1(t);
      // The attitude law takes the jets of u_i in lanes; a repeated lane repeats the last.
      for (std::size_t p = 0; p < u_lanes_.size(); ++p)
        for (std::size_t l = 0; l < detail::lanes; ++l)
          u_lanes_[p].set_lane(l, J_.links[vehicle_of(p, l, n)].u);
      attitude_laws(x, u_lanes_, config_.b1_rate == 0.0, exact, everything,
                    attitude_, out.vehicles);
    }
  }

 private:
  void set_b1(double t) {
    const std::size_t n = model_.n();
    if (config_.b1.size() < n) return;
    for (std::size_t p = 0; p < attitude_.size(); ++p)
      for (std::size_t l = 0; l < detail::lanes; ++l)
        attitude_[p].b1.set_lane(
            l, turning_about_e3(config_.b1[vehicle_of(p, l, n)], config_.b1_rate, t));
  }

  // x_0d and its derivatives as jets (as set_reference_jets of formation_law.cpp), and
  // R_0d(t) = Rz(ψ(t)) R (16.8), each column R e_j turned about e3 by ψ.
  void set_reference(double t) {
    load_attitude_jets(reference_.attitude(), t, J_.Rd, J_.psi_dot, J_.psi_ddot);
    Vec3 d[Reference::max_order + 1];
    reference_.evaluate(t, Reference::max_order, d);
    static_assert(Reference::max_order >= Jet::N + 1);
    double fact = 1.0;  // k!
    for (int k = 0; k < Jet::N; ++k) {
      if (k > 0) fact *= k;
      J_.Xd.set_coefficient(k, d[k] / fact);
      J_.Xd_dot.set_coefficient(k, d[k + 1] / fact);
      J_.Xd_ddot.set_coefficient(k, d[k + 2] / fact);
    }
  }

  // Order k of the load's terms (16.1)–(16.4), of q_id (16.5), of the link law at order
  // k - 2, and, to mu_order, of μ_i and the load's closed loop (16.7), which give the
  // next coefficients of x_0, R_0 and Ω_0.
  void stage(int k) {
    const Gains& g = config_.gains;
    const LoadPoseGains& p = config_.load_gains;
    const IntegralGains& I = config_.integral;
    const bool integral = config_.has_integral;
    const bool exact = config_.feedforward == Feedforward::exact;
    const double m0 = model_.m_y();
    RigidJets& J = J_;
    // (16.1), (16.2): F_d = m_0 (ẍ_0d - g e3 - k_x e_x - k_v e_v); x_0 known to order k + 1.
    const Vec3 e_x = J.X.coefficient(k) - J.Xd.coefficient(k);
    const Vec3 e_v = double(k + 1) * J.X.coefficient(k + 1) - J.Xd_dot.coefficient(k);
    Vec3 F = J.Xd_ddot.coefficient(k) - p.k_x * e_x - p.k_v * e_v;
    if (k == 0) F -= model_.g() * e3;
    if (integral) {
      J.F_d.set_coefficient(k, m0 * F - J.D_y.coefficient(k));  // (16.2) - Δ̄_y
      const Vec3 r = I.h_y * (e_v + I.c_y * e_x);                 // (17.1)
      const Vec3 rb = bounded_rate(k, J.D_y.value(), limit_, r, J.D_y_bounded, J.D_y_unit);
      J.D_y_rate.set_coefficient(k, rb);
      J.D_y.set_coefficient(k + 1, (1.0 / (k + 1)) * rb);
    } else {
      J.F_d.set_coefficient(k, m0 * F);
    }
    // (16.1): with A = R_0dᵀR_0, A_ij = (R_0d e_i)·(R_0 e_j), e_R0 = ½ (A - Aᵀ)^∨.
    const auto A = [&](int i, int j) { return dot_at(J.Rd[i], J.R[j], k); };
    const Vec3 e_R(0.5 * (A(2, 1) - A(1, 2)), 0.5 * (A(0, 2) - A(2, 0)), 0.5 * (A(1, 0) - A(0, 1)));
    J.e_R.set_coefficient(k, e_R);
    // R_0d Ω_0d = ψ̇ e3 (16.8), so R_0ᵀR_0d Ω_0d = ψ̇ R_0ᵀe3, whose components are
    // ψ̇ (R_0 e_j)·e3; and R_0ᵀR_0d Ω̇_0d = ψ̈ R_0ᵀe3.
    const LoadAttitude& attitude = reference_.attitude();
    const bool turning = !attitude.linear() || attitude.yaw_rate() != 0.0;
    const auto e3_body = [&](const Jet& s) {  // coefficient k of s R_0ᵀe3
      Vec3 v = Vec3::Zero();
      for (int m = 0; m <= k; ++m)
        v += s.c[m] * Vec3(J.R[0].z.c[k - m], J.R[1].z.c[k - m], J.R[2].z.c[k - m]);
      return v;
    };
    if (attitude.linear())  // ψ̇ constant: one product, as the rate alone gives it
      J.Wd.set_coefficient(
          k, attitude.yaw_rate() * Vec3(J.R[0].z.c[k], J.R[1].z.c[k], J.R[2].z.c[k]));
    else
      J.Wd.set_coefficient(k, e3_body(J.psi_dot));  // (16.8)
    J.JWd.set_coefficient(k, model_.J_0() * J.Wd.coefficient(k));
    J.e_W.set_coefficient(k, J.W.coefficient(k) - J.Wd.coefficient(k));  // (16.1)
    Vec3 M = -p.k_R0 * e_R - p.k_Omega0 * J.e_W.coefficient(k);          // (16.3)
    if (turning) M += cross_at(J.Wd, J.JWd, k);  // (16.3) (R_0ᵀR_0dΩ_0d)^ J_0 R_0ᵀR_0dΩ_0d
    if (!attitude.linear() && exact && config_.yaw_acceleration)
      M += model_.J_0() * e3_body(J.psi_ddot);  // (16.3), (16.8) J_0 R_0ᵀR_0dΩ̇_0d = ψ̈ J_0 R_0ᵀe3
    if (integral) {
      M -= J.D_R.coefficient(k);                                    // (16.3') - Δ̄_R0
      const Vec3 r = I.h_R0 * (J.e_W.coefficient(k) + I.c_R0 * e_R);  // (17.2)
      const Vec3 rb = bounded_rate(k, J.D_R.value(), limit_R0_, r, J.D_R_bounded, J.D_R_unit);
      J.D_R_rate.set_coefficient(k, rb);
      J.D_R.set_coefficient(k + 1, (1.0 / (k + 1)) * rb);
    }
    J.M_d.set_coefficient(k, M);
    J.F_b.set_coefficient(k, unrotate_at(J.R, J.F_d, k));  // R_0ᵀ F_d
    const Vec3 F_b = J.F_b.coefficient(k), M_d = J.M_d.coefficient(k);
    const std::size_t n = J.links.size();
    // The QP (19.1) at order 0 and (19.9) its derivatives on the active set at order k; or
    // the barrier's, (19.12) Newton's method and (19.13) the implicit function theorem.
    const auto allocate = [&](auto& a) {
      Mat3 Rk;
      for (int j = 0; j < 3; ++j) Rk.col(j) = J.R[j].coefficient(k);
      ForceAllocation::Vec6 b;
      b << F_b, M_d;
      if (k == 0)
        a.solve(Rk, b);
      else
        a.derive(k, Rk, b);
    };
    if (allocation_)
      allocate(*allocation_);
    else if (barrier_)
      allocate(*barrier_);
    Vec3 sum_mu = Vec3::Zero(), tau = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      RigidLink& L = J.links[i];
      if (allocation_)
        L.mu_bar.set_coefficient(k, allocation_->mu_bar(k).segment<3>(3 * i));  // (19.1)
      else if (barrier_)
        L.mu_bar.set_coefficient(k, barrier_->mu_bar(k).segment<3>(3 * i));  // (19.10)
      else
        L.mu_bar.set_coefficient(k, L.A * F_b + L.B * M_d);  // (16.4)
      L.mu_d.set_coefficient(k, rotate_at(J.R, L.mu_bar, k));  // (16.4) μ_id = R_0 μ̄_i
      L.mu_d2.c[k] = square_at(L.mu_d, k);
      sqrt_at(L.mu_d2, L.mu_d_norm, k, L.mu_d_norm_r);
      if (k == 0) {
        if (!std::isfinite(L.mu_d_norm.value()))
          throw ControlOverflow("vehicle " + std::to_string(i + 1) +
                                ": the link force mu_id of (16.4) is not finite: the state or "
                                "the reference is not finite, or too large for it");
        // As F_d = 0 in (17): a link asked for no force has no direction.
        if (!(L.mu_d_norm.value() > 1e-6))
          throw ControlSingularity("vehicle " + std::to_string(i + 1) +
                                   ": mu_id = 0 in (16.5), the desired link has no direction");
      }
      div_at(Vec3(-L.mu_d.coefficient(k)), L.mu_d_norm, L.q_d, k, L.mu_d_norm_r);  // (16.5)
      if (k >= 1) {  // ω_id = q_id × q̇_id to order k - 1
        L.q_d_dot.set_coefficient(k - 1, double(k) * L.q_d.coefficient(k));
        L.omega_d.set_coefficient(k - 1, cross_at(L.q_d, L.q_d_dot, k - 1));
      }
      if (k >= 2) link_at(g, exact, L, k - 2);  // q_i to order k
      if (k <= mu_order) {
        L.along.c[k] = dot_at(L.q, L.mu_d, k);
        L.mu.set_coefficient(k, scale_at(L.along, L.q, k));  // (16.6) μ_i = q_i q_iᵀ μ_id
        L.mu_body.set_coefficient(k, unrotate_at(J.R, L.mu, k));
        sum_mu += L.mu.coefficient(k);
        tau += L.rho.cross(L.mu_body.coefficient(k));  // (16.7) the moment about the centre
      }
    }
    if (k > mu_order) return;
    // (16.7) the load along the loop: m_0 ẍ_0 = m_0 g e3 + Σ μ_i,
    // J_0 Ω̇_0 = Σ ρ_i × R_0ᵀ μ_i - Ω_0 × J_0 Ω_0, Ṙ_0 = R_0 Ω̂_0.
    J.sum_mu.set_coefficient(k, sum_mu);
    Vec3 x_ddot = sum_mu / m0;
    if (k == 0) x_ddot += model_.g() * e3;
    // With integral terms the loop takes the disturbance to be what the law estimates now,
    // Δ̄_y(t) and Δ̄_R0(t), held (§17): the estimates' own motion is the law's, in F_d, M_d.
    if (k == 0 && integral) x_ddot += J.D_y.value() / m0;
    J.X.set_coefficient(k + 2, (1.0 / ((k + 1) * (k + 2))) * x_ddot);
    J.tau.set_coefficient(k, tau);
    J.JW.set_coefficient(k, model_.J_0() * J.W.coefficient(k));
    Vec3 moment = tau - cross_at(J.W, J.JW, k);
    if (k == 0 && integral) moment += J.D_R.value();
    const Vec3 W_dot = model_.J_0_inv() * moment;
    J.W_dot.set_coefficient(k, W_dot);
    J.W.set_coefficient(k + 1, (1.0 / (k + 1)) * W_dot);
    // R_0 Ω̂_0 e_j = R_0 (Ω_0 × e_j): the columns' rates from those of Ω_0.
    const JVec& W = J.W;
    const Vec3 d0 = scale_at(W.z, J.R[1], k) - scale_at(W.y, J.R[2], k);
    const Vec3 d1 = scale_at(W.x, J.R[2], k) - scale_at(W.z, J.R[0], k);
    const Vec3 d2 = scale_at(W.y, J.R[0], k) - scale_at(W.x, J.R[1], k);
    J.R[0].set_coefficient(k + 1, (1.0 / (k + 1)) * d0);
    J.R[1].set_coefficient(k + 1, (1.0 / (k + 1)) * d1);
    J.R[2].set_coefficient(k + 1, (1.0 / (k + 1)) * d2);
  }

  // u_i (16.6) to order 2, from the terms of the sweep: the attachment point's
  // acceleration a_i = ẍ_0 - g e3 - R_0 ρ̂_i Ω̇_0 + R_0 Ω̂_0² ρ_i along the loop, and
  // u_i = μ_i + m_i l_i |ω_i|² q_i + m_i a_i + m_i l_i q̂_i ω̇_i (the sum of u_i∥ and u_i⊥
  // on S², as (26) in formation_law.cpp).
  void control_forces() {
    RigidJets& J = J_;
    const double inv_m0 = 1.0 / model_.m_y();
    for (RigidLink& L : J.links) {
      JVec b;  // the body vector -ρ̂_i Ω̇_0 + Ω̂_0² ρ_i = Ω̇_0 × ρ_i + Ω_0 × (Ω_0 × ρ_i)
      for (int o = 0; o <= u_order; ++o) {
        L.rho_x_W.set_coefficient(o, J.W.coefficient(o).cross(L.rho));  // Ω_0 × ρ_i
        b.set_coefficient(o, J.W_dot.coefficient(o).cross(L.rho) + cross_at(J.W, L.rho_x_W, o));
      }
      for (int o = 0; o <= u_order; ++o) {
        Vec3 a = inv_m0 * J.sum_mu.coefficient(o) + rotate_at(J.R, b, o);
        if (o == 0 && config_.has_integral) a += inv_m0 * J.D_y.value();  // Δ̄_y(t), held
        L.a.set_coefficient(o, a);
        L.ww.c[o] = square_at(L.omega, o);
        L.u.set_coefficient(o, L.mu.coefficient(o) + L.ml * scale_at(L.ww, L.q, o) +
                                   L.m * L.a.coefficient(o) +
                                   L.ml * cross_at(L.q, L.omega_dot, o));  // (16.6)
      }
      if (config_.has_integral) link_integral(L);
    }
  }

  // (17.3) The link's integral term: Δ̄_i to order u_order along the loop from its rate
  // h_q q_i × (e_ωi + c_q e_qi), and u_i less the part of it across the link.
  void link_integral(RigidLink& L) {
    const IntegralGains& I = config_.integral;
    for (int o = 0; o < u_order; ++o) {
      L.s.set_coefficient(o, L.e_omega.coefficient(o) + I.c_q * L.e_q.coefficient(o));
      const Vec3 r = I.h_q * cross_at(L.q, L.s, o);  // (17.3)
      const Vec3 rb = bounded_rate(o, L.D.value(), limit_, r, L.D_bounded, L.D_unit);
      L.D_rate.set_coefficient(o, rb);
      L.D.set_coefficient(o + 1, (1.0 / (o + 1)) * rb);
    }
    for (int o = 0; o <= u_order; ++o) {
      L.qD.c[o] = dot_at(L.q, L.D, o);
      L.PD.set_coefficient(o, L.D.coefficient(o) - scale_at(L.qD, L.q, o));
      L.u.set_coefficient(o, L.u.coefficient(o) - L.PD.coefficient(o));  // (17.3) u_i - P Δ̄_i
    }
  }

  void closed_loop(const State& x) {
    RigidJets& J = J_;
    // Every coefficient is written before it is read, order by order: no clearing.
    J.X = JVec();
    J.X.set_coefficient(0, x.y());
    J.X.set_coefficient(1, x.y_dot());
    const Mat3 R0 = x.R0();
    for (int j = 0; j < 3; ++j) J.R[j].set_coefficient(0, R0.col(j));
    J.W.set_coefficient(0, x.Omega0());
    if (config_.has_integral) {
      const double* z = x.data() + integral_x_;
      J.D_y = JVec();
      J.D_R = JVec();
      J.D_y.set_coefficient(0, Vec3(z[0], z[1], z[2]));
      J.D_R.set_coefficient(0, Vec3(z[3], z[4], z[5]));
    }
    for (std::size_t i = 0; i < J.links.size(); ++i) {
      RigidLink& L = J.links[i];
      if (config_.has_integral) {
        const double* z = x.data() + integral_links_x_ + 3 * i;
        L.D = JVec();
        L.D.set_coefficient(0, Vec3(z[0], z[1], z[2]));
      }
      L.q.set_coefficient(0, x.q(i));
      L.omega.set_coefficient(0, x.omega(i));
      integrate_link_at(L, 0);
    }
    for (int k = 0; k <= top_order; ++k) stage(k);
    bool finite = J.X.coefficient(Jet::N).allFinite() && J.W.coefficient(top_order).allFinite();
    for (const RigidLink& L : J.links) finite &= L.omega.coefficient(u_order + 1).allFinite();
    if (!finite)
      throw ControlOverflow(
          "the control law overflowed (non-finite feedforward terms): the closed loop is "
          "diverging");
    control_forces();
  }

  const Model& model_;
  const ControllerConfig& config_;
  const Reference& reference_;
  RigidJets J_;
  std::vector<AttitudeJets> attitude_;
  std::vector<LJVec> u_lanes_;
  std::uint64_t reference_t_ = 0;
  bool has_reference_ = false;
  // The integral terms (§17): where their states are in x, and their bounds (17.4).
  std::size_t integral_x_ = 0, integral_links_x_ = 0;
  double limit_ = 0.0, limit_R0_ = 0.0;
  // controller.allocation: qp (§19); empty for the minimum-norm distribution (16.4).
  std::optional<ForceAllocation> allocation_;
  // controller.allocation.barrier > 0: the barrier's allocation (19.10) in its place.
  std::optional<BarrierAllocation> barrier_;
};

}  // namespace
}  // namespace MULTILIFT_LANE_NS

std::unique_ptr<LawKernel> make_rigid_body_kernel(const Model& model,
                                                  const ControllerConfig& config,
                                                  const Reference& reference) {
  return std::make_unique<RigidBodyKernel>(model, config, reference);
}

}  // namespace multilift::detail

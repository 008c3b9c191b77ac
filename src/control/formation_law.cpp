#include "formation_law.hpp"
#include "load_observer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {

JVec turning_about_e3(const Vec3& v0, double rate, double t) {
  // Without turning (the default) the jet is the constant v0.
  if (rate == 0.0 && std::isfinite(t)) return JVec(v0);
  JVec r;
  double rk = 1.0, fact = 1.0;  // rate^k, k!
  for (int k = 0; k <= Jet::N; ++k) {
    if (k > 0) rk *= rate, fact *= k;
    // d^k/dt^k cos φ = cos(φ + kπ/2), d^k/dt^k sin φ = sin(φ + kπ/2)
    const double phase = rate * t + 0.5 * std::numbers::pi * k;
    const double cos_k = std::cos(phase), sin_k = std::sin(phase);
    const double c = cos_k * rk / fact, s = sin_k * rk / fact;
    r.set_coefficient(
        k, Vec3(c * v0.x() - s * v0.y(), s * v0.x() + c * v0.y(), k == 0 ? v0.z() : 0.0));
  }
  return r;
}

FormationJets::FormationJets(std::size_t n) : r_d_jets(n), n_(n) {
  const std::size_t pairs = (n + lanes - 1) / lanes;
  links.resize(pairs);
  u.resize(pairs);
}

MULTILIFT_HOT void set_reference_jets(const ControllerConfig& c, const Reference& ref, double t,
                                      FormationJets& J) {
  Vec3 d[Reference::max_order + 1];
  ref.evaluate(t, Reference::max_order, d);
  // Coefficients 0..4 are all (16) uses (its stage runs to frame_order). Dividing by
  // k! = 1, 1, 2 is exact as a product, which saves most of the divisions.
  static_assert(Reference::max_order >= 6);
  double fact = 1.0;  // k!
  for (int k = 0; k < Jet::N; ++k) {
    if (k > 0) fact *= k;
    const auto over_fact = [&](const Vec3& v) {
      return k < 3 ? Vec3(v * (1.0 / fact)) : Vec3(v / fact);
    };
    J.Yd.set_coefficient(k, over_fact(d[k]));
    J.Yd_dot.set_coefficient(k, over_fact(d[k + 1]));
    J.Yd_ddot.set_coefficient(k, over_fact(d[k + 2]));
  }
  const std::size_t n = J.vehicles();
  if (c.formation == Formation::inertial) {
    for (std::size_t p = 0; p < J.links.size(); ++p)
      for (std::size_t l = 0; l < lanes; ++l)
        J.links[p].q_d_given.set_lane(l,
                                      turning_about_e3(c.q_d[vehicle_of(p, l, n)], c.q_d_rate, t));
    if (J.alloc_turning) {  // (19.24) the formation's turning frame
      J.alloc_c1 = turning_about_e3(e1, c.q_d_rate, t);
      J.alloc_c2 = turning_about_e3(e2, c.q_d_rate, t);
    }
  } else  // s_d(t) of (17), turning about e3 at heading_rate (constant without)
    J.frame.s_d = c.s_d_rate == 0.0 ? JVec(c.s_d) : turning_about_e3(c.s_d, c.s_d_rate, t);
  if (c.formation == Formation::relative && !c.r_d_schedule.empty()) {
    // r_id(t) and the factor of (19), 1/((r_id·e3)|Σ r_jd|), as jets: they depend on t
    // alone, so every order is known before the sweep over the orders.
    formation_at(c.r_d_schedule, t, Jet::N, J.r_d_series);
    JVec sum;
    std::vector<JVec>& r_d = J.r_d_jets;
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k <= Jet::N; ++k) r_d[i].set_coefficient(k, J.r_d_series[i][k]);
      sum += r_d[i];
    }
    const Jet sum_norm = norm(sum);
    for (std::size_t p = 0; p < J.links.size(); ++p)
      for (std::size_t l = 0; l < lanes; ++l) {
        LinkTerms& L = J.links[p];
        const std::size_t i = vehicle_of(p, l, n);
        L.r_d.set_lane(l, r_d[i]);
        const Jet inv = lanes * p + l < n ? Jet(1.0) / (r_d[i].z * sum_norm) : Jet(0.0);
        for (int k = 0; k <= Jet::N; ++k) L.mu_factor_d.c[k][l] = inv.c[k];
      }
  }
}

namespace {

// The orders to which each quantity is needed (formation_law.hpp): q_id to order 4 gives
// ω_id = q_id × q̇_id to order 3 and ω̇_id to 2; μ_i to order 3 gives ÿ (13) to 3 and y
// to 5; the link terms of (24) to order 2 give u_i to 2.
constexpr int frame_order = 4;
constexpr int mu_order = 3;
constexpr int link_order = 2;
static_assert(frame_order + 1 == Jet::N && mu_order + 2 == Jet::N);

// (17.1) Coefficient k of Δ̄_y's part of F_d (16.2') and of its rate, with its bound
// (17.4) decided at order 0; Δ̄_y to order k + 1 from it. F_d goes to frame_order only,
// so the last order needs no rate: Δ̄_y's coefficient frame_order + 1 is never read.
template <int k>
void integral_at(const ControllerConfig& c, const Vec3& e_y, const Vec3& e_ydot, FormationJets& J,
                 Vec3& F_d) {
  const IntegralGains& I = c.integral;
  F_d -= J.D_y.coefficient(k);  // (16.2') - Δ̄_y
  if constexpr (k < frame_order) {
    Vec3 r = I.h_y * (e_ydot + I.c_y * e_y);  // (17.1)
    r = bounded_rate(k, J.D_y.value(), J.limit, r, J.D_y_bounded, J.D_y_unit);  // (17.4)
    // Coefficient 1 (k = 0) is the state's rate at t: 1.0 r is r to the bit.
    J.D_y.set_coefficient(k + 1, (1.0 / (k + 1)) * r);
  }
}

// Coefficient k of F_d (16), with ÿ_d (docs/model.md, errata); needs y to order k + 1.
template <int k>
MULTILIFT_HOT void desired_force_at(const Model& model, const ControllerConfig& c,
                                    FormationJets& J) {
  const Gains& g = c.gains;
  LoadTerms& L = J.load;
  Vec3 e_y = J.Y.coefficient(k) - J.Yd.coefficient(k);  // (15)
  const Vec3 e_y_raw = e_y;
  if (c.error_bound > 0.0) {
    // σ(e_y) = e_y / sqrt(1 + |e_y|²/b²), analytic, so its jet is exact to every order:
    // w = 1 + e_y·e_y/b², r = sqrt(w), σ = e_y / r, coefficient k from those <= k.
    L.e_y.set_coefficient(k, e_y);  // (15)
    L.sigma_w.c[k] =
        square_at(L.e_y, k) / (c.error_bound * c.error_bound) + (k == 0 ? 1.0 : 0.0);  // w
    sqrt_at(L.sigma_w, L.sigma_r, k, L.sigma_r_r);                                     // r
    div_at(e_y, L.sigma_r, L.sigma, k, L.sigma_r_r);                                   // σ(e_y)
    e_y = L.sigma.coefficient(k);  // the bounded error in place of e_y in (16)
  }
  const Vec3 e_ydot =
      (k < Jet::N ? Vec3(double(k + 1) * J.Y.coefficient(k + 1)) : Vec3(Vec3::Zero())) -
      J.Yd_dot.coefficient(k);                                           // (15)
  Vec3 F = -g.k_y * e_y - g.k_ydot * e_ydot + J.Yd_ddot.coefficient(k);  // (16)
  if constexpr (k == 0) F -= model.g() * e3;  // (16) g e3, a constant jet
  Vec3 F_d = model.m_y() * F;  // (16)
  if (c.has_integral) integral_at<k>(c, e_y_raw, e_ydot, J, F_d);
  if constexpr (k == 0)
    if (c.has_observer) F_d -= J.F_hat;  // (18.4) - F̂_y, held along the loop
  L.F_d.set_coefficient(k, F_d);
}

// Coefficient k of the frame (17) and of q_id (18) in the relative mode.
template <int k>
MULTILIFT_HOT void relative_frame_at(const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = J.vehicles();
  const JVec& F_d = J.load.F_d;
  Frame& Q = J.frame;
  Q.F_dot_F.c[k] = square_at(F_d, k);           // (17) |F_d|²
  sqrt_at(Q.F_dot_F, Q.F_norm, k, Q.F_norm_r);  // (17) |F_d|
  if (k == 0) {
    if (!std::isfinite(Q.F_norm.value()))  // a NaN is no zero: say what it is
      throw ControlOverflow(
          "F_d in (16) is not finite: the state or the reference is not finite, or too large for "
          "it");
    if (!(Q.F_norm.value() > 1e-6))
      throw ControlSingularity("F_d = 0 in (17): the desired force has no direction");
  }
  div_at(F_d.coefficient(k), Q.F_norm, Q.F_over, k, Q.F_norm_r);  // (17) F_d/|F_d|
  Q.col3.set_coefficient(k, -Q.F_over.coefficient(k));            // (17) -F_d/|F_d|
  if (n > 1) {
    // A heading that does not turn is a constant jet: one term of the product.
    Q.Fxs.set_coefficient(k, c.s_d_rate == 0.0 ? Vec3(F_d.coefficient(k).cross(c.s_d))
                                               : cross_at(F_d, Q.s_d, k));  // (17) F̂_d s_d
    Q.Fxs_dot_Fxs.c[k] = square_at(Q.Fxs, k);                               // (17) |F̂_d s_d|²
    sqrt_at(Q.Fxs_dot_Fxs, Q.Fxs_norm, k, Q.Fxs_norm_r);                    // (17) |F̂_d s_d|
    // Within 1e-3 rad of parallel the frame (17) turns faster than any vehicle can follow.
    if (k == 0 && !(Q.Fxs_norm.value() > 1e-3 * Q.F_norm.value()))
      throw ControlSingularity("the heading s_d is parallel to F_d in (17)");
    div_at(Q.Fxs.coefficient(k), Q.Fxs_norm, Q.Fxs_over, k, Q.Fxs_norm_r);  // (17)
    Q.col2.set_coefficient(k, -Q.Fxs_over.coefficient(k));   // (17) -F̂_d s_d/|F̂_d s_d|
    Q.col1.set_coefficient(k, cross_at(Q.col2, Q.col3, k));  // (17), Q ∈ SO(3)
  }
  const bool changing = !c.r_d_schedule.empty();
  const LVec col1 = splat(Q.col1.coefficient(k)), col2 = splat(Q.col2.coefficient(k)),
             col3 = splat(Q.col3.coefficient(k));
  for (LinkTerms& L : J.links) {
    LVec q_d;
    if (!changing) {
      const LVec& r = L.constants.r;
      q_d = n > 1 ? r.x * col1 + r.y * col2 + r.z * col3 : r.z * col3;  // (18)
    } else {  // (18) with r_id(t): the product of the jets Q and r_id
      const LJVec& R = L.r_d;
      q_d = R.x.c[0] * col1 + R.y.c[0] * col2 + R.z.c[0] * col3;
      for (int j = 1; j <= k; ++j)
        q_d += R.x.c[j] * splat(Q.col1.coefficient(k - j)) +
               R.y.c[j] * splat(Q.col2.coefficient(k - j)) +
               R.z.c[j] * splat(Q.col3.coefficient(k - j));
    }
    if (J.any_inverted) q_d = L.constants.sign * q_d;  // Remark 2
    L.q_d.set_coefficient(k, q_d);
  }
}

// (21) Coefficient k of λ = (S Sᵀ)⁻¹F_d, S = [q_1 … q_n] of the links' jets `links` (the
// links' q_i, or the QP's q_id for (19.20)), into M: S Sᵀ, its adjugate and determinant
// (singular below 1e-4 of (tr/3)³), then the adjugate's solve.
template <int k, LJVec LinkTerms::*links>
MULTILIFT_HOT void inertial_lambda_at(FormationJets& J, InertialSolve& M) {
  const std::size_t n = J.vehicles(), pairs = J.links.size();
  // The entries of S Sᵀ = Σ_i q_i q_iᵀ (21): the products in lanes, the sums vehicle by
  // vehicle in order, so that every lane width gives the same numbers.
  std::array<double, 6> s{};  // M_xx, M_yy, M_zz, M_xy, M_xz, M_yz
  for (std::size_t p = 0; p < pairs; ++p) {
    const LJVec& q = J.links[p].*links;
    const Lanes v[6] = {mul_at(q.x, q.x, k), mul_at(q.y, q.y, k), mul_at(q.z, q.z, k),
                        mul_at(q.x, q.y, k), mul_at(q.x, q.z, k), mul_at(q.y, q.z, k)};
    for (std::size_t l = 0; l < lanes && lanes * p + l < n; ++l)  // a repeated lane: none
      for (std::size_t j = 0; j < 6; ++j) s[j] = p == 0 && l == 0 ? v[j][l] : s[j] + v[j][l];
  }
  M.M_xx.c[k] = s[0], M.M_yy.c[k] = s[1], M.M_zz.c[k] = s[2];  // (21) S Sᵀ
  M.M_xy.c[k] = s[3], M.M_xz.c[k] = s[4], M.M_yz.c[k] = s[5];
  M.adj_xx.c[k] = mul_at(M.M_yy, M.M_zz, k) - mul_at(M.M_yz, M.M_yz, k);  // (21) adj(S Sᵀ)
  M.adj_yy.c[k] = mul_at(M.M_xx, M.M_zz, k) - mul_at(M.M_xz, M.M_xz, k);
  M.adj_zz.c[k] = mul_at(M.M_xx, M.M_yy, k) - mul_at(M.M_xy, M.M_xy, k);
  M.adj_xy.c[k] = mul_at(M.M_xz, M.M_yz, k) - mul_at(M.M_xy, M.M_zz, k);
  M.adj_xz.c[k] = mul_at(M.M_xy, M.M_yz, k) - mul_at(M.M_xz, M.M_yy, k);
  M.adj_yz.c[k] = mul_at(M.M_xy, M.M_xz, k) - mul_at(M.M_xx, M.M_yz, k);
  M.det.c[k] = mul_at(M.M_xx, M.adj_xx, k) + mul_at(M.M_xy, M.adj_xy, k) +
               mul_at(M.M_xz, M.adj_xz, k);  // (21) det(S Sᵀ), by the first row
  if (k == 0) {
    const double s = (M.M_xx.value() + M.M_yy.value() + M.M_zz.value()) / 3.0;  // tr(S Sᵀ)/3
    // det/(tr/3)³ is 1 for three orthogonal links and 0 for coplanar ones; below 1e-4
    // the solution μ_i grows like 1/sqrt(det) and the formation is treated as singular.
    if (!(M.det.value() > 1e-4 * s * s * s))
      throw ControlSingularity(
          "S Sᵀ in (21) is singular: the links are (nearly) coplanar, "
          "det(S Sᵀ)/(tr/3)³ = " +
          number_text(M.det.value() / (s * s * s)));
    set_reciprocal(M.det_r, M.det.value());
  }
  // (21) λ = (S Sᵀ)⁻¹F_d = adj(S Sᵀ) F_d / det(S Sᵀ)
  const JVec& F = J.load.F_d;
  div_at(mul_at(M.adj_xx, F.x, k) + mul_at(M.adj_xy, F.y, k) + mul_at(M.adj_xz, F.z, k), M.det,
         M.lambda.x, k, M.det_r);
  div_at(mul_at(M.adj_xy, F.x, k) + mul_at(M.adj_yy, F.y, k) + mul_at(M.adj_yz, F.z, k), M.det,
         M.lambda.y, k, M.det_r);
  div_at(mul_at(M.adj_xz, F.x, k) + mul_at(M.adj_yz, F.y, k) + mul_at(M.adj_zz, F.z, k), M.det,
         M.lambda.z, k, M.det_r);
}

// (19.16)–(19.19) Coefficient k of the allocation QP's link forces, with method qp: the
// formation's q_id (18) of relative_frame_at<k> is kept in q_f and its link force μ_ref,i
// (19.18) made from it; the QP (order 0) or its KKT sensitivity (k ≥ 1) gives μ_id, and
// q_id = −μ_id/|μ_id| (19.19) takes q_d's place. Needs F_d and the formation to order k.
template <int k>
MULTILIFT_HOT void allocation_at(const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = J.vehicles();
  const Vec3 F_k = J.load.F_d.coefficient(k);
  if (c.formation == Formation::inertial) {
    if (J.alloc_turning) {
      // (19.24) μ_ref,i = Rz(ψ) A_i Rz(ψ)ᵀF_d, A_i of (19.23) at t = 0: the product of the
      // jets of the turning frame and of F_d.
      const JVec& F = J.load.F_d;
      J.alloc_G.x.c[k] = dot_at(J.alloc_c1, F, k);  // (19.24) Rz(ψ)ᵀF_d
      J.alloc_G.y.c[k] = dot_at(J.alloc_c2, F, k);
      J.alloc_G.z.c[k] = F.z.c[k];
      for (std::size_t i = 0; i < n; ++i) {
        JVec& H = J.alloc_H[i];
        H.set_coefficient(k, J.alloc_inertial[i] * J.alloc_G.coefficient(k));  // A_i Rz(ψ)ᵀF_d
        J.alloc_ref.segment<3>(3 * i) =
            scale_at(H.x, J.alloc_c1, k) + scale_at(H.y, J.alloc_c2, k) + H.z.c[k] * e3;  // (19.24)
      }
    } else {
      // (19.23) μ_ref,i = (q_id·λ_d) q_id, λ_d = (S_d S_dᵀ)⁻¹F_d: linear in F_d, the q_id
      // constant.
      for (std::size_t i = 0; i < n; ++i) J.alloc_ref.segment<3>(3 * i) = J.alloc_inertial[i] * F_k;
    }
    for (std::size_t p = 0; p < J.links.size(); ++p)
      J.link_allocations[p].mu_f.set_coefficient(
          k, gather_vec(p, n, [&](std::size_t i) { return J.alloc_ref.segment<3>(3 * i); }));
  } else {
    const bool changing = !c.r_d_schedule.empty();
    for (std::size_t p = 0; p < J.links.size(); ++p) {
      const LinkTerms& L = J.links[p];
      LinkAllocation& A = J.link_allocations[p];
      A.q_f.set_coefficient(k, L.q_d.coefficient(k));  // (18)
      A.along_f.c[k] = dot_at(J.load.F_d, A.q_f, k);    // (19.18) F_d·q_id
      if (changing) {                                    // (19.18) with r_id(t)
        A.scale_f.c[k] = mul_at(A.along_f, L.mu_factor_d, k);
        A.mu_f.set_coefficient(k, scale_at(A.scale_f, A.q_f, k));
      } else {
        A.mu_f.set_coefficient(k, L.constants.mu_factor * scale_at(A.along_f, A.q_f, k));  // (19.18)
      }
    }
    for_each_vehicle(n, [&](std::size_t i, auto l) {
      J.alloc_ref.segment<3>(3 * i) = lane(J.link_allocations[i / lanes].mu_f.coefficient(k), l);
    });
  }
  const auto allocate = [&](auto& a) {
    if constexpr (k == 0)
      a.solve(F_k, J.alloc_ref);  // (19.16), or with the barrier (19.10)
    else
      a.derive(k, F_k, J.alloc_ref);  // (19.17), or (19.13)
    return a.mu_bar(k);
  };
  const Eigen::Map<const Eigen::VectorXd> mu =
      J.allocation ? allocate(*J.allocation) : allocate(*J.barrier);
  for (std::size_t p = 0; p < J.links.size(); ++p) {
    LinkAllocation& A = J.link_allocations[p];
    const LVec mu_d = gather_vec(p, n, [&](std::size_t i) { return mu.segment<3>(3 * i); });
    A.mu_d.set_coefficient(k, mu_d);
    A.mu_d2.c[k] = square_at(A.mu_d, k);
    if constexpr (k == 0)
      if (!all_below(-A.mu_d2.c[0], 0.0))
        throw ControlSingularity(
            "the force allocation asks a link for no force, so q_id (19.19) has no "
            "direction: give controller.allocation.tension.min > 0");
    sqrt_at(A.mu_d2, A.mu_d_norm, k, A.mu_d_norm_r);                            // |μ_id|
    div_at(-mu_d, A.mu_d_norm, J.links[p].q_d, k, A.mu_d_norm_r);               // (19.19)
    if (c.formation == Formation::inertial) continue;  // (19.20) below, once every q_id is
    // (19.20) μ_id less (19) at q_i = q_id, the QP's direction: with the links there μ_i
    // is μ_id, so that Σ_i μ_i = F_d; with nothing binding q_id is the formation's and
    // this is μ_id − μ_ref,i (19.18), which the QP makes 0.
    const LinkTerms& L = J.links[p];
    A.along_d.c[k] = dot_at(J.load.F_d, L.q_d, k);  // F_d·q_id
    LVec mu_q;
    if (!c.r_d_schedule.empty()) {  // with r_id(t)
      A.scale_d.c[k] = mul_at(A.along_d, L.mu_factor_d, k);
      mu_q = scale_at(A.scale_d, L.q_d, k);
    } else {
      mu_q = L.constants.mu_factor * scale_at(A.along_d, L.q_d, k);
    }
    A.delta.set_coefficient(k, mu_d - mu_q);  // (19.20)
  }
  if (c.formation != Formation::inertial) return;
  // (19.20) μ_id less (21) at q_i = q_id, the QP's directions: λ_d = (S_d S_dᵀ)⁻¹F_d of
  // S_d = [q_1d … q_nd], then (q_id·λ_d) q_id; with nothing binding, μ_ref,i (19.23).
  inertial_lambda_at<k, &LinkTerms::q_d>(J, J.solve_d);
  for (std::size_t p = 0; p < J.links.size(); ++p) {
    const LinkTerms& L = J.links[p];
    LinkAllocation& A = J.link_allocations[p];
    A.along_d.c[k] = dot_at(L.q_d, J.solve_d.lambda, k);  // q_id·λ_d
    A.delta.set_coefficient(k, A.mu_d.coefficient(k) - scale_at(A.along_d, L.q_d, k));
  }
}

// (19.20) Coefficient k of the QP's change of the link force, along q_i, added to μ_i of
// (19) or (21); needs its delta (allocation_at) and q_i to order k.
template <int k>
MULTILIFT_HOT void allocation_along_links_at(FormationJets& J) {
  for (std::size_t p = 0; p < J.links.size(); ++p) {
    LinkTerms& L = J.links[p];
    LinkAllocation& A = J.link_allocations[p];
    A.along_delta.c[k] = dot_at(A.delta, L.q, k);
    L.mu.set_coefficient(k, L.mu.coefficient(k) + scale_at(A.along_delta, L.q, k));
  }
}

// Coefficient k of μ_i: (19) in the relative mode; in the inertial mode (21),
// μ_i = [Sᵀ(S Sᵀ)⁻¹F_d]_i q_i, solving (S Sᵀ) λ = F_d by the adjugate, μ_i = (q_i·λ) q_i.
template <int k>
MULTILIFT_HOT void mu_at(const ControllerConfig& c, FormationJets& J) {
  if (c.formation == Formation::relative) {
    for (LinkTerms& L : J.links) {
      L.along.c[k] = dot_at(J.load.F_d, L.q, k);                // (19) F_d·q_i
      if (!c.r_d_schedule.empty()) {                            // (19) with r_id(t)
        L.mu_scale.c[k] = mul_at(L.along, L.mu_factor_d, k);    // (19)
        L.mu.set_coefficient(k, scale_at(L.mu_scale, L.q, k));  // (19)
        continue;
      }
      L.mu.set_coefficient(k, L.constants.mu_factor * scale_at(L.along, L.q, k));  // (19)
    }
    if (J.allocating()) allocation_along_links_at<k>(J);  // (19.20)
    return;
  }
  InertialSolve& M = J.solve;
  inertial_lambda_at<k, &LinkTerms::q>(J, M);
  for (LinkTerms& L : J.links) {
    L.along.c[k] = dot_at(L.q, M.lambda, k);             // (21) [Sᵀλ]_i = q_i·λ
    L.mu.set_coefficient(k, scale_at(L.along, L.q, k));  // (21)
  }
  if (J.allocating()) allocation_along_links_at<k>(J);  // (19.20)
}

// Coefficient k of q̇_i = ω_i × q_i (1), and from it coefficient k + 1 of q_i:
// (k+1) q_{k+1} = Σ_j ω_j × q_{k-j}.
template <int k>
MULTILIFT_HOT void integrate_link_at(LinkTerms& L) {
  const LJVec &W = L.omega, &Q = L.q;
  // ω_k, the newest number of the sweep, enters last (jet.hpp).
  LVec s = cross(W.coefficient(0), Q.coefficient(k));
  if constexpr (k >= 2) {
    LVec older = cross(W.coefficient(1), Q.coefficient(k - 1));
    for (int j = 2; j < k; ++j) older += cross(W.coefficient(j), Q.coefficient(k - j));
    s += older;
  }
  if constexpr (k >= 1) s += cross(W.coefficient(k), Q.coefficient(0));
  L.q_dot.set_coefficient(k, s);                    // (1) q̇_i = ω_i × q_i
  L.q.set_coefficient(k + 1, (1.0 / (k + 1)) * s);  // (1)
}

// Coefficient m of the link law (23)–(24) of link i, then ω_i to order m + 1 and q_i to
// order m + 2. Needs q_id, hence ω_id, to order m + 1 (ω̇_id to m), and q̇_i to order m.
// On S², q̂² a = q (q·a) - a, and q_i·q_i = 1 as a jet (q̇_i ⊥ q_i): the double cross
// products of (23) and (24) are a dot and a scaling (docs/model.md §4).
template <int m>
MULTILIFT_HOT void link_at(const Gains& g, bool exact, LinkTerms& L) {
  const LJVec& q = L.q;
  const LJVec& w = L.omega;
  L.omega_d_dot.set_coefficient(m, double(m + 1) * L.omega_d.coefficient(m + 1));  // (24) ω̇_id
  L.e_q.set_coefficient(m, cross_at(L.q_d, q, m));                                 // (23)
  L.q_dot_omega_d.c[m] = dot_at(q, L.omega_d, m);  // (23) q_i·ω_id
  L.e_omega.set_coefficient(m, w.coefficient(m) + scale_at(L.q_dot_omega_d, q, m) -
                                   L.omega_d.coefficient(m));  // (23) ω_i + q̂²ω_id
  LVec v = -g.k_q * L.e_q.coefficient(m) - g.k_omega * L.e_omega.coefficient(m) -
           scale_at(L.q_dot_omega_d, L.q_dot, m);  // (24)
  if (exact) {
    L.q_dot_omega_d_dot.c[m] = dot_at(q, L.omega_d_dot, m);                   // (24) q_i·ω̇_id
    v += L.omega_d_dot.coefficient(m) - scale_at(L.q_dot_omega_d_dot, q, m);  // (24) -q̂²ω̇_id
  }
  L.omega_dot.set_coefficient(m, v);                    // (24) ω̇_i
  L.omega.set_coefficient(m + 1, (1.0 / (m + 1)) * v);  // (24)
  integrate_link_at<m + 1>(L);
}

// (17.3) Order o of the rate of link i's estimate, h_q q_i × (e_ωi + c_q e_qi), bounded
// by (17.4), and from it Δ̄_i to order o + 1 along the loop; needs e_qi and e_ωi to
// order o (link_at<o>). The stages call it as soon as those are known, for Δ̄_i to order
// 2 (u_i's order): its work is independent of the sweep's chain and fills its gaps.
template <int o>
MULTILIFT_HOT void link_integral_at(const ControllerConfig& c, double limit, FormationJets& J,
                                    std::size_t p) {
  const LinkTerms& L = J.links[p];
  LinkIntegral& G = J.link_integrals[p];
  const IntegralGains& I = c.integral;
  if constexpr (o == 0) {
    // (17.4) changes the rate of an estimate at its bound only, decided at order 0 on
    // |Δ̄_i(t)|. One below half of the bound is not at it, however |Δ̄_i| rounds; where
    // every lane's is (|Δ̄_i|² < limit²/4, as in any run that keeps its estimates within
    // bounds) both orders keep the rate (17.3) without taking the lanes apart.
    const LVec D0 = G.D.coefficient(0);
    G.inside = all_below(D0.x * D0.x + D0.y * D0.y + D0.z * D0.z, 0.25 * limit * limit);
  }
  G.D_sum.set_coefficient(o, L.e_omega.coefficient(o) + I.c_q * L.e_q.coefficient(o));
  LVec r = I.h_q * cross_at(L.q, G.D_sum, o);  // (17.3)
  for (std::size_t l = 0; l < lanes && !G.inside; ++l) {  // (17.4), lane by lane
    const std::size_t v = lanes * p + l;
    bool bounded = J.D_bounded[v] != 0;
    const Vec3 rb =
        bounded_rate(o, lane(G.D.coefficient(0), l), limit, lane(r, l), bounded, J.D_unit[v]);
    J.D_bounded[v] = bounded;
    r.x[l] = rb.x(), r.y[l] = rb.y(), r.z[l] = rb.z();
  }
  // Coefficient 1 (o = 0) is the state's rate at t: 1.0 r is r to the bit.
  G.D.set_coefficient(o + 1, (1.0 / (o + 1)) * r);
}

// Order k of the load terms needs y to order k + 1; order k - 2 of the link terms
// needs q_id, hence ω_id, to order k - 1; both then give the next orders of q_i and y.
// The order is a template argument so that every sum over coefficients is unrolled.
template <int k>
MULTILIFT_HOT void stage(const Model& model, const ControllerConfig& c, bool exact,
                         FormationJets& J) {
  const std::size_t n = model.n();
  desired_force_at<k>(model, c, J);
  if (c.formation == Formation::relative) relative_frame_at<k>(c, J);
  if (J.allocating()) allocation_at<k>(c, J);  // (19.16)–(19.19): q_id from the QP
  if constexpr (k >= 1)
    for (LinkTerms& L : J.links) {  // ω_id = q_id × q̇_id to order k - 1
      L.q_d_dot.set_coefficient(k - 1, double(k) * L.q_d.coefficient(k));   // q̇_id
      L.omega_d.set_coefficient(k - 1, cross_at(L.q_d, L.q_d_dot, k - 1));  // ω_id
    }
  if constexpr (k >= 2)
    for (std::size_t p = 0; p < J.links.size(); ++p) {
      link_at<k - 2>(c.gains, exact, J.links[p]);
      if constexpr (k - 2 < link_order)
        if (c.has_integral) link_integral_at<k - 2>(c, J.limit, J, p);  // (17.3): Δ̄_i to k - 1
    }
  if constexpr (k <= mu_order) {
    mu_at<k>(c, J);
    // Σ_i μ_i vehicle by vehicle, in order (a repeated lane is left out).
    Vec3 sum = Vec3::Zero();
    for_each_vehicle(n, [&](std::size_t i, auto l) {
      const Vec3 mu_i = lane(J.links[i / lanes].mu.coefficient(k), l);
      sum = i == 0 ? mu_i : Vec3(sum + mu_i);
    });
    J.load.sum_mu.set_coefficient(k, sum);                   // (13) Σ_i μ_i
    Vec3 y_ddot = J.inv_m_y * sum;                           // (13)
    if constexpr (k == 0) y_ddot = model.g() * e3 + y_ddot;  // (13)
    // With integral terms or the observer the loop takes the disturbance to be the
    // present estimate, held (§17, §18); its own motion is the law's, in F_d.
    if constexpr (k == 0)
      if (c.has_integral || c.has_observer) y_ddot += J.inv_m_y * J.held;
    J.load.y_ddot.set_coefficient(k, y_ddot);                // (13)
    J.Y.set_coefficient(k + 2, (1.0 / ((k + 1) * (k + 2))) * J.load.y_ddot.coefficient(k));  // (13)
  }
}

// Coefficient k of u_i, (12), (25), (26), from coefficients <= k of the law's terms.
// With q̂² a = q (q·a) - a on S² and μ_i ∥ q_i in both modes ((19), (21)), the load
// terms of (12) and (25) add up to (m_i/m_y) Σ_j μ_j (docs/model.md §4):
// u_i = μ_i + m_i l_i |ω_i|² q_i + (m_i/m_y) Σ_j μ_j + m_i l_i q̂_i ω̇_i.
// With integral terms or the observer the load's force Σ_j μ_j of the last term is
// joined at order 0 by the estimate Δ̄_y(t) + F̂_y (§17, §18), what the loop takes the
// load to feel (J.held, when `held`). With integral terms, -(I - q_i q_iᵀ) Δ̄_i of
// (16.6') is -Δ̄_i + (q_i·Δ̄_i) q_i, whose part along q_i joins m_i l_i |ω_i|² in
// `along`: one scaling of q_i per order instead of two.
template <int k>
MULTILIFT_HOT void control_force_at(FormationJets& J, std::size_t p, LJet& along, bool held,
                                    bool integral) {
  const LinkTerms& L = J.links[p];
  const LJVec& q = L.q;
  const LJVec& w = L.omega;
  const LJVec* D = integral ? &J.link_integrals[p].D : nullptr;
  along.c[k] = L.constants.ml * square_at(w, k);  // (26) m_i l_i |ω_i|²
  if (integral) along.c[k] += dot_at(q, *D, k);   // (16.6') + q_i·Δ̄_i
  Vec3 load = J.load.sum_mu.coefficient(k);
  if constexpr (k == 0)
    if (held) load += J.held;
  LVec u = L.mu.coefficient(k) + scale_at(along, q, k) + L.constants.m_over_my * splat(load) +
           L.constants.ml * cross_at(q, L.omega_dot, k);  // (26)
  if (integral) u -= D->coefficient(k);                   // (16.6') - Δ̄_i
  J.u[p].set_coefficient(k, u);
}

}  // namespace

MULTILIFT_HOT void control_forces(const ControllerConfig& c, FormationJets& J) {
  const bool held = c.has_integral || c.has_observer;
  for (std::size_t p = 0; p < J.links.size(); ++p) {
    // Order 2 is all the attitude law uses (Ω̇_c needs ü_i).
    LJet along;
    control_force_at<0>(J, p, along, held, c.has_integral);
    control_force_at<1>(J, p, along, held, c.has_integral);
    control_force_at<2>(J, p, along, held, c.has_integral);
  }
}

void set_constants(const Model& model, const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = model.n();
  const double m_y = model.m_y();
  J.inv_m_y = 1.0 / m_y;
  J.any_inverted = false;
  for (std::size_t i = 0; i < n; ++i) J.any_inverted |= !c.inverted.empty() && c.inverted[i];
  if (c.has_integral) {
    // The estimates are the controller's states in the plant's state (§17).
    const FactorBlock* load = model.space().find("integral");
    const FactorBlock* links = model.space().find("integral_links");
    if (!load || !links || load->factor->coordinates() != 3)
      throw SpecError("integral", "the state has no room for the integral terms");
    J.integral_x = load->x;
    J.integral_links_x = links->x;
    J.limit = c.integral.force_bound(model.total_mass() * std::abs(model.g()));
    J.link_integrals.resize(J.links.size());
    J.D_bounded.assign(lanes * J.links.size(), 0);
    J.D_unit.assign(lanes * J.links.size(), Vec3::Zero());
  }
  if (c.has_allocation && c.allocation.qp()) {
    check_point_allocation(c);
    std::vector<double> l(n);
    for (std::size_t i = 0; i < n; ++i) l[i] = model.l(i);
    std::vector<SeparationRow> planes;
    if (c.formation == Formation::inertial) {
      // (19.23) q_id q_idᵀ (S_d S_dᵀ)⁻¹ per vehicle, and the vehicles hovering at −l_i q_id.
      Mat3 M = Mat3::Zero();
      for (const Vec3& q : c.q_d) M += q * q.transpose();
      const Mat3 M_inv = M.inverse();
      std::vector<Vec3> at;
      for (std::size_t i = 0; i < n; ++i) {
        J.alloc_inertial.push_back(c.q_d[i] * c.q_d[i].transpose() * M_inv);
        at.push_back(-l[i] * c.q_d[i]);
      }
      J.alloc_turning = c.q_d_rate != 0.0;  // (19.24)
      if (J.alloc_turning) J.alloc_H.assign(n, JVec());
      planes = separation_rows(std::vector<Vec3>(n, Vec3::Zero()), at, l, c.allocation);
    } else {
      planes = separation_rows(c.r_d, c.s_d, l, c.allocation);
    }
    if (c.allocation.barrier > 0.0)
      J.barrier.emplace(n, c.allocation, link_ceilings(model), planes);  // (19.10)
    else
      J.allocation.emplace(n, c.allocation, link_ceilings(model), planes);
    J.link_allocations.resize(J.links.size());
    J.alloc_ref = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * n));
  }
  if (c.has_observer) {
    const FactorBlock* observer = model.space().find("observer");
    if (!observer || observer->factor->coordinates() != 3)
      throw SpecError("disturbance_observer", "the state has no room for the observer");
    J.observer_x = observer->x;
    for (std::size_t i = 0; i < model.n(); ++i)
      if (model.link(i).pulls())  // what the link does, not its name (a new kind too)
        throw SpecError("disturbance_observer", "the pull of a link of type " +
                                                    std::string(model.link(i).type()) +
                                                    " is not in the observer's model (5)");
  }
  for (std::size_t p = 0; p < J.links.size(); ++p) {
    LinkTerms& L = J.links[p];
    LVec r;
    Lanes sign{}, ml{}, m_over_my{};
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t i = vehicle_of(p, l, n);
      if (c.formation == Formation::relative) {
        const Vec3& r_i = c.r_d[i];
        r.x[l] = r_i.x(), r.y[l] = r_i.y(), r.z[l] = r_i.z();
      }
      sign[l] = !c.inverted.empty() && c.inverted[i] ? -1.0 : 1.0;
      ml[l] = model.m(i) * model.l(i);
      m_over_my[l] = model.m(i) / m_y;
    }
    L.constants.r = r;
    L.constants.sign = sign;
    L.constants.ml = ml;
    L.constants.m_over_my = m_over_my;
  }
  if (c.formation == Formation::relative && c.r_d_schedule.empty()) {
    // The constant factor 1/((r_id·e3)|Σ_j r_jd|) of (19); 0 in a repeated lane.
    Vec3 sum_r = Vec3::Zero();
    for (const Vec3& r : c.r_d) sum_r += r;
    const double sum_r_norm = sum_r.norm();
    for (std::size_t p = 0; p < J.links.size(); ++p)
      for (std::size_t l = 0; l < lanes; ++l)
        J.links[p].constants.mu_factor[l] =
            lanes * p + l < n ? 1.0 / (c.r_d[lanes * p + l].dot(e3) * sum_r_norm) : 0.0;
  }
}

MULTILIFT_HOT void solve_closed_loop(const Model& model, const ControllerConfig& c, const State& x,
                                     FormationJets& J) {
  const std::size_t n = model.n();
  const bool exact = c.feedforward == Feedforward::exact;
  // The links' jets are not cleared: the sweep writes every coefficient before it reads it.
  J.Y = JVec();
  J.Y.set_coefficient(0, x.y());
  J.Y.set_coefficient(1, x.y_dot());
  J.load.sum_mu = JVec();
  J.load.y_ddot = JVec();
  const double* zl = c.has_integral ? x.data() + J.integral_links_x : nullptr;
  if (c.has_integral) {
    const double* z = x.data() + J.integral_x;
    // Coefficients 1 to frame_order are written by integral_at before they are read.
    J.D_y.set_coefficient(0, Vec3(z[0], z[1], z[2]));
  }
  if (c.has_observer) J.F_hat = observed_force(model, c.observer, x, J.observer_x);  // (18.3)
  if (c.has_integral && c.has_observer)
    J.held = J.D_y.value() + J.F_hat;
  else if (c.has_integral || c.has_observer)
    J.held = c.has_integral ? Vec3(J.D_y.value()) : J.F_hat;
  for (std::size_t p = 0; p < J.links.size(); ++p) {
    LinkTerms& L = J.links[p];
    L.omega.set_coefficient(0, gather_vec(p, n, [&](std::size_t i) { return x.omega(i); }));
    L.q.set_coefficient(0, gather_vec(p, n, [&](std::size_t i) { return x.q(i); }));
    if (c.has_integral) {
      // Coefficients 1 and 2 are written by link_integral before they are read.
      LJVec& D = J.link_integrals[p].D;
      D.set_coefficient(0, gather_vec(p, n, [&](std::size_t i) { return Vec3::Map(zl + 3 * i); }));
    }
    integrate_link_at<0>(L);
    if (c.formation == Formation::inertial) {
      L.q_d = L.q_d_given;
      if (J.any_inverted)
        for (int k = 0; k <= Jet::N; ++k)
          L.q_d.set_coefficient(k, L.constants.sign * L.q_d.coefficient(k));
    }
  }

  [&]<int... k>(std::integer_sequence<int, k...>) {
    (stage<k>(model, c, exact, J), ...);
  }
  (std::make_integer_sequence<int, frame_order + 1>{});
  // Non-finite terms mean the state has run so far from the reference that the law
  // overflows.
  bool finite = J.Y.coefficient(Jet::N).allFinite();
  for (const LinkTerms& L : J.links) finite &= all_finite(L.omega.coefficient(link_order + 1));
  if (!finite)
    throw ControlOverflow(
        "the control law overflowed (non-finite feedforward terms): the closed loop is "
        "diverging");
  control_forces(c, J);
}

}  // namespace MULTILIFT_LANE_NS
}  // namespace multilift::detail

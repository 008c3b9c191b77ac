#include "formation_law.hpp"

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
  for (auto* v : {&Q, &W, &q_d_given, &q_d, &omega_d, &omega_d_dot, &e_q, &e_omega, &mu, &omega_dot,
                  &u, &dq_d, &q_dot, &r_d})
    v->resize(pairs);
  for (auto* v : {&along, &q_dot_omega_d, &q_dot_omega_d_dot, &inv_den, &mu_scale})
    v->resize(pairs);
  r.resize(pairs);
  factors.resize(pairs);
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
  if (c.formation == Formation::inertial)
    for (std::size_t p = 0; p < J.Q.size(); ++p)
      for (std::size_t l = 0; l < lanes; ++l)
        J.q_d_given[p].set_lane(l, turning_about_e3(c.q_d[vehicle_of(p, l, n)], c.q_d_rate, t));
  else  // s_d(t) of (17), turning about e3 at heading_rate (constant without)
    J.s_d = c.s_d_rate == 0.0 ? JVec(c.s_d) : turning_about_e3(c.s_d, c.s_d_rate, t);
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
    for (std::size_t p = 0; p < J.r_d.size(); ++p)
      for (std::size_t l = 0; l < lanes; ++l) {
        const std::size_t i = vehicle_of(p, l, n);
        J.r_d[p].set_lane(l, r_d[i]);
        const Jet inv = lanes * p + l < n ? Jet(1.0) / (r_d[i].z * sum_norm) : Jet(0.0);
        for (int k = 0; k <= Jet::N; ++k) J.inv_den[p].c[k][l] = inv.c[k];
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

// Coefficient k of F_d (16), with ÿ_d (docs/model.md, errata); needs y to order k + 1.
template <int k>
MULTILIFT_HOT void desired_force_at(const Model& model, const ControllerConfig& c,
                                    FormationJets& J) {
  const Gains& g = c.gains;
  Vec3 e_y = J.Y.coefficient(k) - J.Yd.coefficient(k);  // (15)
  if (c.error_bound > 0.0) {
    // σ(e_y) = e_y / sqrt(1 + |e_y|²/b²), analytic, so its jet is exact to every order:
    // w = 1 + e_y·e_y/b², r = sqrt(w), σ = e_y / r, coefficient k from those <= k.
    J.E_y.set_coefficient(k, e_y);
    J.sat_w.c[k] = square_at(J.E_y, k) / (c.error_bound * c.error_bound) + (k == 0 ? 1.0 : 0.0);
    sqrt_at(J.sat_w, J.sat_r, k, J.sat_r_r);
    div_at(e_y, J.sat_r, J.E_sat, k, J.sat_r_r);
    e_y = J.E_sat.coefficient(k);  // the bounded error in place of e_y in (16)
  }
  const Vec3 e_ydot =
      (k < Jet::N ? Vec3(double(k + 1) * J.Y.coefficient(k + 1)) : Vec3(Vec3::Zero())) -
      J.Yd_dot.coefficient(k);
  Vec3 F = -g.k_y * e_y - g.k_ydot * e_ydot + J.Yd_ddot.coefficient(k);
  if constexpr (k == 0) F -= model.g() * e3;  // g e3, a constant jet
  J.F_d.set_coefficient(k, model.m_y() * F);  // (16)
}

// Coefficient k of the frame (17) and of q_id (18) in the relative mode.
template <int k>
MULTILIFT_HOT void relative_frame_at(const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = J.vehicles();
  J.F_dot_F.c[k] = square_at(J.F_d, k);
  sqrt_at(J.F_dot_F, J.F_norm, k, J.F_norm_r);
  if (k == 0) {
    if (!std::isfinite(J.F_norm.value()))  // a NaN is no zero: say what it is
      throw ControlOverflow("F_d in (16) is not finite: the state or the reference is not");
    if (!(J.F_norm.value() > 1e-6))
      throw ControlSingularity("F_d = 0 in (17): the desired force has no direction");
  }
  div_at(J.F_d.coefficient(k), J.F_norm, J.F_over, k, J.F_norm_r);
  J.col3.set_coefficient(k, -J.F_over.coefficient(k));  // (17) -F_d/|F_d|
  if (n > 1) {
    // A heading that does not turn is a constant jet: one term of the product.
    J.Fxs.set_coefficient(
        k, c.s_d_rate == 0.0 ? Vec3(J.F_d.coefficient(k).cross(c.s_d)) : cross_at(J.F_d, J.s_d, k));
    J.Fxs_dot_Fxs.c[k] = square_at(J.Fxs, k);
    sqrt_at(J.Fxs_dot_Fxs, J.Fxs_norm, k, J.Fxs_norm_r);
    // Within 1e-3 rad of parallel the frame (17) turns faster than any vehicle can follow.
    if (k == 0 && !(J.Fxs_norm.value() > 1e-3 * J.F_norm.value()))
      throw ControlSingularity("the heading s_d is parallel to F_d in (17)");
    div_at(J.Fxs.coefficient(k), J.Fxs_norm, J.Fxs_over, k, J.Fxs_norm_r);
    J.col2.set_coefficient(k, -J.Fxs_over.coefficient(k));   // (17) -F̂_d s_d/|F̂_d s_d|
    J.col1.set_coefficient(k, cross_at(J.col2, J.col3, k));  // (17), Q ∈ SO(3)
  }
  const bool changing = !c.r_d_schedule.empty();
  const LVec col1 = splat(J.col1.coefficient(k)), col2 = splat(J.col2.coefficient(k)),
             col3 = splat(J.col3.coefficient(k));
  for (std::size_t p = 0; p < J.Q.size(); ++p) {
    LVec q_d;
    if (!changing) {
      const LVec& r = J.r[p];
      q_d = n > 1 ? r.x * col1 + r.y * col2 + r.z * col3 : r.z * col3;  // (18)
    } else {  // (18) with r_id(t): the product of the jets Q and r_id
      const LJVec& R = J.r_d[p];
      q_d = R.x.c[0] * col1 + R.y.c[0] * col2 + R.z.c[0] * col3;
      for (int j = 1; j <= k; ++j)
        q_d += R.x.c[j] * splat(J.col1.coefficient(k - j)) +
               R.y.c[j] * splat(J.col2.coefficient(k - j)) +
               R.z.c[j] * splat(J.col3.coefficient(k - j));
    }
    if (J.any_inverted) q_d = J.factors[p].sign * q_d;  // Remark 2
    J.q_d[p].set_coefficient(k, q_d);
  }
}

// Coefficient k of μ_i: (19) in the relative mode; in the inertial mode (21),
// μ_i = [Sᵀ(S Sᵀ)⁻¹F_d]_i q_i, solving (S Sᵀ) λ = F_d by the adjugate, μ_i = (q_i·λ) q_i.
template <int k>
MULTILIFT_HOT void mu_at(const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = J.vehicles(), pairs = J.Q.size();
  if (c.formation == Formation::relative) {
    for (std::size_t p = 0; p < pairs; ++p) {
      J.along[p].c[k] = dot_at(J.F_d, J.Q[p], k);
      if (!c.r_d_schedule.empty()) {  // (19) with r_id(t)
        J.mu_scale[p].c[k] = mul_at(J.along[p], J.inv_den[p], k);
        J.mu[p].set_coefficient(k, scale_at(J.mu_scale[p], J.Q[p], k));
        continue;
      }
      J.mu[p].set_coefficient(k, J.factors[p].mu_factor * scale_at(J.along[p], J.Q[p], k));  // (19)
    }
    return;
  }
  // S Sᵀ = [[a d e], [d b f], [e f c]]: the products in lanes, the sums vehicle by
  // vehicle in order, so that every lane width gives the same numbers.
  std::array<double, 6> s{};  // a, b, c, d, e, f
  for (std::size_t p = 0; p < pairs; ++p) {
    const LJVec& q = J.Q[p];
    const Lanes v[6] = {mul_at(q.x, q.x, k), mul_at(q.y, q.y, k), mul_at(q.z, q.z, k),
                        mul_at(q.x, q.y, k), mul_at(q.x, q.z, k), mul_at(q.y, q.z, k)};
    for (std::size_t l = 0; l < lanes && lanes * p + l < n; ++l)  // a repeated lane: none
      for (std::size_t j = 0; j < 6; ++j) s[j] = p == 0 && l == 0 ? v[j][l] : s[j] + v[j][l];
  }
  J.a.c[k] = s[0], J.b.c[k] = s[1], J.c.c[k] = s[2];
  J.d.c[k] = s[3], J.e.c[k] = s[4], J.f.c[k] = s[5];
  J.A.c[k] = mul_at(J.b, J.c, k) - mul_at(J.f, J.f, k);
  J.B.c[k] = mul_at(J.a, J.c, k) - mul_at(J.e, J.e, k);
  J.C.c[k] = mul_at(J.a, J.b, k) - mul_at(J.d, J.d, k);
  J.D.c[k] = mul_at(J.e, J.f, k) - mul_at(J.d, J.c, k);
  J.E.c[k] = mul_at(J.d, J.f, k) - mul_at(J.e, J.b, k);
  J.F.c[k] = mul_at(J.d, J.e, k) - mul_at(J.a, J.f, k);
  J.det.c[k] = mul_at(J.a, J.A, k) + mul_at(J.d, J.D, k) + mul_at(J.e, J.E, k);
  if (k == 0) {
    const double s = (J.a.value() + J.b.value() + J.c.value()) / 3.0;  // tr(S Sᵀ)/3
    // det/(tr/3)³ is 1 for three orthogonal links and 0 for coplanar ones; below 1e-4
    // the solution μ_i grows like 1/sqrt(det) and the formation is treated as singular.
    if (!(J.det.value() > 1e-4 * s * s * s))
      throw ControlSingularity(
          "S Sᵀ in (21) is singular: the links are (nearly) coplanar, "
          "det(S Sᵀ)/(tr/3)³ = " +
          number_text(J.det.value() / (s * s * s)));
    set_reciprocal(J.det_r, J.det.value());
  }
  const JVec& F = J.F_d;
  div_at(mul_at(J.A, F.x, k) + mul_at(J.D, F.y, k) + mul_at(J.E, F.z, k), J.det, J.lambda.x, k,
         J.det_r);
  div_at(mul_at(J.D, F.x, k) + mul_at(J.B, F.y, k) + mul_at(J.F, F.z, k), J.det, J.lambda.y, k,
         J.det_r);
  div_at(mul_at(J.E, F.x, k) + mul_at(J.F, F.y, k) + mul_at(J.C, F.z, k), J.det, J.lambda.z, k,
         J.det_r);
  for (std::size_t p = 0; p < pairs; ++p) {
    J.along[p].c[k] = dot_at(J.Q[p], J.lambda, k);
    J.mu[p].set_coefficient(k, scale_at(J.along[p], J.Q[p], k));  // (21)
  }
}

// Coefficient k of q̇_i = ω_i × q_i (1), and from it coefficient k + 1 of q_i:
// (k+1) q_{k+1} = Σ_j ω_j × q_{k-j}.
template <int k>
MULTILIFT_HOT void integrate_link_at(FormationJets& J, std::size_t p) {
  const LJVec &W = J.W[p], &Q = J.Q[p];
  // ω_k, the newest number of the sweep, enters last (jet.hpp).
  LVec s = cross(W.coefficient(0), Q.coefficient(k));
  if constexpr (k >= 2) {
    LVec older = cross(W.coefficient(1), Q.coefficient(k - 1));
    for (int j = 2; j < k; ++j) older += cross(W.coefficient(j), Q.coefficient(k - j));
    s += older;
  }
  if constexpr (k >= 1) s += cross(W.coefficient(k), Q.coefficient(0));
  J.q_dot[p].set_coefficient(k, s);
  J.Q[p].set_coefficient(k + 1, (1.0 / (k + 1)) * s);
}

// Coefficient m of the link law (23)–(24) of link i, then ω_i to order m + 1 and q_i to
// order m + 2. Needs q_id, hence ω_id, to order m + 1 (ω̇_id to m), and q̇_i to order m.
// On S², q̂² a = q (q·a) - a, and q_i·q_i = 1 as a jet (q̇_i ⊥ q_i): the double cross
// products of (23) and (24) are a dot and a scaling (docs/model.md §4).
template <int m>
MULTILIFT_HOT void link_at(const Gains& g, bool exact, FormationJets& J, std::size_t p) {
  const LJVec& q = J.Q[p];
  const LJVec& w = J.W[p];
  J.omega_d_dot[p].set_coefficient(m, double(m + 1) * J.omega_d[p].coefficient(m + 1));
  J.e_q[p].set_coefficient(m, cross_at(J.q_d[p], q, m));  // (23)
  J.q_dot_omega_d[p].c[m] = dot_at(q, J.omega_d[p], m);
  J.e_omega[p].set_coefficient(m, w.coefficient(m) + scale_at(J.q_dot_omega_d[p], q, m) -
                                      J.omega_d[p].coefficient(m));  // (23) ω_i + q̂²ω_id
  LVec v = -g.k_q * J.e_q[p].coefficient(m) - g.k_omega * J.e_omega[p].coefficient(m) -
           scale_at(J.q_dot_omega_d[p], J.q_dot[p], m);  // (24)
  if (exact) {
    J.q_dot_omega_d_dot[p].c[m] = dot_at(q, J.omega_d_dot[p], m);
    v += J.omega_d_dot[p].coefficient(m) - scale_at(J.q_dot_omega_d_dot[p], q, m);  // (24) -q̂²ω̇_id
  }
  J.omega_dot[p].set_coefficient(m, v);
  J.W[p].set_coefficient(m + 1, (1.0 / (m + 1)) * v);
  integrate_link_at<m + 1>(J, p);
}

// Order k of the load terms needs y to order k + 1; order k - 2 of the link terms
// needs q_id, hence ω_id, to order k - 1; both then give the next orders of q_i and y.
// The order is a template argument so that every sum over coefficients is unrolled.
template <int k>
MULTILIFT_HOT void stage(const Model& model, const ControllerConfig& c, bool exact,
                         FormationJets& J) {
  const std::size_t n = model.n(), pairs = J.Q.size();
  desired_force_at<k>(model, c, J);
  if (c.formation == Formation::relative) relative_frame_at<k>(c, J);
  if constexpr (k >= 1)
    for (std::size_t p = 0; p < pairs; ++p) {  // ω_id = q_id × q̇_id to order k - 1
      J.dq_d[p].set_coefficient(k - 1, double(k) * J.q_d[p].coefficient(k));
      J.omega_d[p].set_coefficient(k - 1, cross_at(J.q_d[p], J.dq_d[p], k - 1));
    }
  if constexpr (k >= 2)
    for (std::size_t p = 0; p < pairs; ++p) link_at<k - 2>(c.gains, exact, J, p);
  if constexpr (k <= mu_order) {
    mu_at<k>(c, J);
    // Σ_i μ_i vehicle by vehicle, in order (a repeated lane is left out).
    Vec3 sum = Vec3::Zero();
    for_each_vehicle(n, [&](std::size_t i, auto l) {
      const Vec3 mu_i = lane(J.mu[i / lanes].coefficient(k), l);
      sum = i == 0 ? mu_i : Vec3(sum + mu_i);
    });
    J.sum_mu.set_coefficient(k, sum);
    Vec3 y_ddot = J.inv_m_y * sum;
    if constexpr (k == 0) y_ddot = model.g() * e3 + y_ddot;
    J.y_ddot.set_coefficient(k, y_ddot);  // (13)
    J.Y.set_coefficient(k + 2, (1.0 / ((k + 1) * (k + 2))) * J.y_ddot.coefficient(k));
  }
}

// Coefficient k of u_i, (12), (25), (26), from coefficients <= k of the law's terms.
// With q̂² a = q (q·a) - a on S² and μ_i ∥ q_i in both modes ((19), (21)), the load
// terms of (12) and (25) add up to (m_i/m_y) Σ_j μ_j (docs/model.md §4):
// u_i = μ_i + m_i l_i |ω_i|² q_i + (m_i/m_y) Σ_j μ_j + m_i l_i q̂_i ω̇_i.
template <int k>
MULTILIFT_HOT void control_force_at(FormationJets& J, std::size_t p, LJet& ww) {
  const LJVec& q = J.Q[p];
  const LJVec& w = J.W[p];
  ww.c[k] = J.factors[p].ml * square_at(w, k);
  J.u[p].set_coefficient(k, J.mu[p].coefficient(k) + scale_at(ww, q, k) +
                                J.factors[p].m_over_my * splat(J.sum_mu.coefficient(k)) +
                                J.factors[p].ml * cross_at(q, J.omega_dot[p], k));  // (26)
}

}  // namespace

MULTILIFT_HOT void control_forces(FormationJets& J) {
  for (std::size_t p = 0; p < J.Q.size(); ++p) {
    // Order 2 is all the attitude law uses (Ω̇_c needs ü_i).
    LJet ww;
    control_force_at<0>(J, p, ww);
    control_force_at<1>(J, p, ww);
    control_force_at<2>(J, p, ww);
  }
}

void set_constants(const Model& model, const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = model.n();
  const double m_y = model.m_y();
  J.inv_m_y = 1.0 / m_y;
  J.any_inverted = false;
  for (std::size_t i = 0; i < n; ++i) J.any_inverted |= !c.inverted.empty() && c.inverted[i];
  for (std::size_t p = 0; p < J.Q.size(); ++p) {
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
    J.r[p] = r;
    J.factors[p].sign = sign;
    J.factors[p].ml = ml;
    J.factors[p].m_over_my = m_over_my;
  }
  if (c.formation == Formation::relative && c.r_d_schedule.empty()) {
    // The constant factor 1/((r_id·e3)|Σ_j r_jd|) of (19); 0 in a repeated lane.
    Vec3 sum_r = Vec3::Zero();
    for (const Vec3& r : c.r_d) sum_r += r;
    const double sum_r_norm = sum_r.norm();
    for (std::size_t p = 0; p < J.Q.size(); ++p)
      for (std::size_t l = 0; l < lanes; ++l)
        J.factors[p].mu_factor[l] =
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
  J.sum_mu = JVec();
  J.y_ddot = JVec();
  for (std::size_t p = 0; p < J.Q.size(); ++p) {
    const auto of = [&](auto v) {
      return LVec{gather(p, n, [&](std::size_t i) { return v(i).x(); }),
                  gather(p, n, [&](std::size_t i) { return v(i).y(); }),
                  gather(p, n, [&](std::size_t i) { return v(i).z(); })};
    };
    J.W[p].set_coefficient(0, of([&](std::size_t i) { return x.omega(i); }));
    J.Q[p].set_coefficient(0, of([&](std::size_t i) { return x.q(i); }));
    integrate_link_at<0>(J, p);
    if (c.formation == Formation::inertial) {
      J.q_d[p] = J.q_d_given[p];
      if (J.any_inverted)
        for (int k = 0; k <= Jet::N; ++k)
          J.q_d[p].set_coefficient(k, J.factors[p].sign * J.q_d[p].coefficient(k));
    }
  }

  [&]<int... k>(std::integer_sequence<int, k...>) {
    (stage<k>(model, c, exact, J), ...);
  }
  (std::make_integer_sequence<int, frame_order + 1>{});
  // Non-finite terms mean the state has run so far from the reference that the law
  // overflows.
  bool finite = J.Y.coefficient(Jet::N).allFinite();
  for (const LJVec& w : J.W) finite &= all_finite(w.coefficient(link_order + 1));
  if (!finite)
    throw ControlOverflow(
        "the control law overflowed (non-finite feedforward terms): the closed loop is "
        "diverging");
  control_forces(J);
}

}  // namespace MULTILIFT_LANE_NS
}  // namespace multilift::detail

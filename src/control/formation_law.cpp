#include "formation_law.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::detail {
namespace {

// μ_i enters ÿ (13), whose coefficients to order 3 give y to order 5, the highest the
// feedforward needs; higher ones of μ_i are never used.
constexpr int mu_order = 3;

// (21) μ_i = [Sᵀ(S Sᵀ)⁻¹F_d]_i q_i: solves (S Sᵀ) λ = F_d by the adjugate, μ_i = (q_i·λ) q_i.
void inertial_mu(const std::vector<JVec>& Q, const JVec& F_d, std::vector<JVec>& mu) {
  Jet a, b, c, d, e, f;  // S Sᵀ = [[a d e], [d b f], [e f c]]
  for (const JVec& q : Q) {
    a += q.x * q.x, b += q.y * q.y, c += q.z * q.z;
    d += q.x * q.y, e += q.x * q.z, f += q.y * q.z;
  }
  const Jet A = b * c - f * f, B = a * c - e * e, C = a * b - d * d;
  const Jet D = e * f - d * c, E = d * f - e * b, F = d * e - a * f;
  const Jet det = a * A + d * D + e * E;
  const double s = (a.value() + b.value() + c.value()) / 3.0;  // tr(S Sᵀ)/3
  // det/(tr/3)³ is 1 for three orthogonal links and 0 for coplanar ones; below 1e-4 the
  // solution μ_i grows like 1/sqrt(det) and the formation is treated as singular.
  if (!(det.value() > 1e-4 * s * s * s))
    throw ControlSingularity(
        "S Sᵀ in (21) is singular: the links are (nearly) coplanar, "
        "det(S Sᵀ)/(tr/3)³ = " +
        number_text(det.value() / (s * s * s)));
  const JVec lambda{(A * F_d.x + D * F_d.y + E * F_d.z) / det,
                    (D * F_d.x + B * F_d.y + F * F_d.z) / det,
                    (E * F_d.x + F * F_d.y + C * F_d.z) / det};
  for (std::size_t i = 0; i < Q.size(); ++i)
    mu[i] = scale<mu_order>(dot<mu_order>(Q[i], lambda), Q[i]);
}

}  // namespace

JVec turning_about_e3(const Vec3& v0, double rate, double t) {
  JVec r;
  double rk = 1.0, fact = 1.0;  // rate^k, k!
  for (int k = 0; k <= Jet::N; ++k) {
    if (k > 0) rk *= rate, fact *= k;
    // d^k/dt^k cos φ = cos(φ + kπ/2), d^k/dt^k sin φ = sin(φ + kπ/2)
    const double phase = rate * t + 0.5 * std::numbers::pi * k;
    const double c = std::cos(phase) * rk / fact, s = std::sin(phase) * rk / fact;
    r.set_coefficient(
        k, Vec3(c * v0.x() - s * v0.y(), s * v0.x() + c * v0.y(), k == 0 ? v0.z() : 0.0));
  }
  return r;
}

FormationJets::FormationJets(std::size_t n)
    : Q(n),
      W(n),
      q_d_given(n),
      q_d(n),
      omega_d(n),
      omega_d_dot(n),
      e_q(n),
      e_omega(n),
      mu(n),
      omega_dot(n),
      u(n) {}

void set_reference_jets(const ControllerConfig& c, const Reference& ref, double t,
                        FormationJets& J) {
  Vec3 d[Reference::max_order + 1];
  ref.evaluate(t, Reference::max_order, d);
  double fact = 1.0;  // k!
  for (int k = 0; k <= Jet::N; ++k) {
    if (k > 0) fact *= k;
    J.Yd.set_coefficient(k, d[k] / fact);
    J.Yd_dot.set_coefficient(k,
                             k + 1 <= Reference::max_order ? Vec3(d[k + 1] / fact) : Vec3::Zero());
    J.Yd_ddot.set_coefficient(k,
                              k + 2 <= Reference::max_order ? Vec3(d[k + 2] / fact) : Vec3::Zero());
  }
  if (c.formation == Formation::inertial)
    for (std::size_t i = 0; i < J.Q.size(); ++i)
      J.q_d_given[i] = turning_about_e3(c.q_d[i], c.q_d_rate, t);
}

void formation_pass(const Model& model, const ControllerConfig& c, FormationJets& J) {
  const std::size_t n = model.n();
  const Gains& k = c.gains;
  const double m_y = model.m_y();
  const JVec ge3 = model.g() * JVec(e3);
  const JVec e_y = J.Y - J.Yd;  // (15)
  const JVec e_ydot = d_dt(J.Y) - J.Yd_dot;
  J.F_d = m_y * (-k.k_y * e_y - k.k_ydot * e_ydot + J.Yd_ddot -
                 ge3);  // (16), with ÿ_d (docs/model.md, errata)

  if (c.formation == Formation::relative) {
    const Jet F_norm = norm(J.F_d);
    if (!std::isfinite(F_norm.value()))  // a NaN is no zero: say what it is
      throw ControlOverflow("F_d in (16) is not finite: the state or the reference is not");
    if (!(F_norm.value() > 1e-6))
      throw ControlSingularity("F_d = 0 in (17): the desired force has no direction");
    const JVec col3 = -(J.F_d / F_norm);  // (17) -F_d/|F_d|
    JVec col1, col2;
    if (n > 1) {
      const JVec Fxs = cross(J.F_d, JVec(c.s_d));
      const Jet Fxs_norm = norm(Fxs);
      // Within 1e-3 rad of parallel the frame (17) turns faster than any vehicle can follow.
      if (!(Fxs_norm.value() > 1e-3 * F_norm.value()))
        throw ControlSingularity("the heading s_d is parallel to F_d in (17)");
      col2 = -(Fxs / Fxs_norm);  // (17) -F̂_d s_d/|F̂_d s_d|
      col1 = cross(col2, col3);  // (17), Q ∈ SO(3)
    }
    Vec3 sum_r = Vec3::Zero();
    for (const Vec3& r : c.r_d) sum_r += r;
    const double sum_r_norm = sum_r.norm();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& r = c.r_d[i];
      JVec q_d = n > 1 ? r.x() * col1 + r.y() * col2 + r.z() * col3 : r.z() * col3;  // (18)
      if (!c.inverted.empty() && c.inverted[i]) q_d = -q_d;                          // Remark 2
      J.q_d[i] = q_d;
      J.mu[i] = (1.0 / (r.dot(e3) * sum_r_norm)) *
                scale<mu_order>(dot<mu_order>(J.F_d, J.Q[i]), J.Q[i]);  // (19)
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      J.q_d[i] = J.q_d_given[i];
      if (!c.inverted.empty() && c.inverted[i]) J.q_d[i] = -J.q_d[i];
    }
    inertial_mu(J.Q, J.F_d, J.mu);  // (21)
  }

  J.sum_mu = JVec();
  for (std::size_t i = 0; i < n; ++i) J.sum_mu += J.mu[i];
  J.y_ddot = ge3 + (1.0 / m_y) * J.sum_mu;  // (13)

  // The link terms are needed to order 2 only (ω̇_i to order 2 gives ω_i to order 3 and
  // u_i to order 2), ω_id to order 3 for its rate; the load terms above need all orders.
  constexpr int link_order = 2;
  const bool exact = c.feedforward == Feedforward::exact;
  for (std::size_t i = 0; i < n; ++i) {
    const JVec& q = J.Q[i];
    const JVec& w = J.W[i];
    const JVec q_dot = cross<link_order>(w, q);                      // (1)
    J.omega_d[i] = cross<link_order + 1>(J.q_d[i], d_dt(J.q_d[i]));  // ω_id = q_id × q̇_id
    J.omega_d_dot[i] = d_dt(J.omega_d[i]);
    J.e_q[i] = cross<link_order>(J.q_d[i], q);                                    // (23)
    J.e_omega[i] = w + cross<link_order>(q, cross<link_order>(q, J.omega_d[i]));  // (23)
    JVec v = -k.k_q * J.e_q[i] - k.k_omega * J.e_omega[i] -
             scale<link_order>(dot<link_order>(q, J.omega_d[i]), q_dot);           // (24)
    if (exact) v -= cross<link_order>(q, cross<link_order>(q, J.omega_d_dot[i]));  // (24) -q̂²ω̇_id
    J.omega_dot[i] = v;
  }
}

void control_forces(const Model& model, FormationJets& J) {
  const double m_y = model.m_y();
  for (std::size_t i = 0; i < model.n(); ++i) {
    const JVec& q = J.Q[i];
    const JVec& w = J.W[i];
    const double m_i = model.m(i), l_i = model.l(i);
    // Order 2 is all the attitude law uses (Ω̇_c needs ü_i).
    constexpr int d = 2;
    const JVec u_par = scale<d>((m_i * l_i) * dot<d>(w, w), q) + J.mu[i] +
                       scale<d>((m_i / m_y) * dot<d>(q, J.sum_mu), q);  // (12)
    const JVec others = J.sum_mu - J.mu[i];
    const JVec u_perp = (m_i * l_i) * cross<d>(q, J.omega_dot[i]) -
                        (m_i / m_y) * cross<d>(q, cross<d>(q, others));  // (25), ω̇_i from (24)
    J.u[i] = u_par + u_perp;                                             // (26)
  }
}

void solve_closed_loop(const Model& model, const ControllerConfig& c, const State& x,
                       FormationJets& J) {
  const std::size_t n = model.n();
  J.Y = JVec();
  J.Y.set_coefficient(0, x.y());
  J.Y.set_coefficient(1, x.y_dot());
  for (std::size_t i = 0; i < n; ++i) {
    J.W[i] = JVec();
    J.W[i].set_coefficient(0, x.omega(i));
    J.Q[i] = JVec();
    J.Q[i].set_coefficient(0, x.q(i));
  }
  const auto integrate_links = [&](std::size_t i) {
    // q̇ = ω × q, coefficient by coefficient: (k+1) q_{k+1} = Σ_j ω_j × q_{k-j}
    for (int k = 0; k < Jet::N; ++k) {
      Vec3 s = Vec3::Zero();
      for (int j = 0; j <= k; ++j) s += J.W[i].coefficient(j).cross(J.Q[i].coefficient(k - j));
      J.Q[i].set_coefficient(k + 1, s / (k + 1));
    }
  };
  for (std::size_t i = 0; i < n; ++i) integrate_links(i);

  // Each pass fixes at least one more coefficient of every state jet (the dependence
  // between coefficients is triangular), so 2N + 4 passes bound the iteration. The
  // iteration stops when the coefficients the outputs use have settled: all of y (F_d
  // to order 4 needs y to order 5) and ω_i to order 3 (ω̇_i, hence u_i, to order 2).
  // The higher coefficients of ω_i and q_i are never used by those.
  constexpr int omega_order_used = 3;
  for (int pass = 0; pass < 2 * Jet::N + 4; ++pass) {
    formation_pass(model, c, J);
    bool changed = false;
    for (int k = 0; k + 2 <= Jet::N; ++k) {  // ÿ = (13)
      const Vec3 next = J.y_ddot.coefficient(k) / ((k + 1.0) * (k + 2.0));
      changed |= next != J.Y.coefficient(k + 2);
      J.Y.set_coefficient(k + 2, next);
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k + 1 <= Jet::N; ++k) {  // ω̇ = (24)
        const Vec3 next = J.omega_dot[i].coefficient(k) / (k + 1.0);
        changed |= k + 1 <= omega_order_used && next != J.W[i].coefficient(k + 1);
        J.W[i].set_coefficient(k + 1, next);
      }
      integrate_links(i);
    }
    if (!changed) {
      control_forces(model, J);
      return;
    }
    // A NaN never equals itself, so non-finite terms would keep the loop going: they
    // mean the state has run so far from the reference that the law overflows.
    bool finite = J.Y.coefficient(Jet::N).allFinite();
    for (std::size_t i = 0; i < n; ++i) finite &= J.W[i].coefficient(omega_order_used).allFinite();
    if (!finite)
      throw ControlOverflow(
          "the control law overflowed (non-finite feedforward terms): the closed loop is "
          "diverging");
  }
  throw std::logic_error("the feedforward jets did not settle; please report this scenario");
}

}  // namespace multilift::detail

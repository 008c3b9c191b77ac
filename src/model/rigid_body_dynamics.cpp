// The equations of motion of a rigid-body load carried at attachment points
// (docs/model.md §15, derived there from Newton–Euler with the links' tensions as
// multipliers). With z = (a, Ω̇_0), a = ẍ_0 - g e3, and for each held link
// P_i = m_i q_i q_iᵀ, B_i = R_0 ρ̂_i (the attachment point's acceleration is
// a + g e3 - B_i Ω̇_0 + c_i, c_i = R_0 Ω̂_0² ρ_i):
//   [m_0 I + Σ P_i      -Σ P_i B_i        ] [a   ]   [F_0 - Σ k_i q_i - Σ' T_j q_j            ]
//   [-Σ B_iᵀ P_i     J_0 + Σ B_iᵀ P_i B_i ] [Ω̇_0] = [M_0 - Ω̂_0 J_0 Ω_0 + Σ k_i B_iᵀ q_i + Σ' T_j B_jᵀ q_j]
// (15.4), k_i = m_i q_i·c_i + m_i l_i |ω_i|² - q_i·u_i, Σ' over the free links pulling
// with T_j along q_j = r_j/|r_j|; the tension of a held link (15.3)
//   T_i = m_i q_i·(a - B_i Ω̇_0 + c_i) + m_i l_i |ω_i|² - q_i·u_i,
// its direction (15.5) ω̇_i = q_i × ((a - B_i Ω̇_0 + c_i)/l_i - u_i/(m_i l_i)), and a free
// vehicle's r̈_j = a - B_j Ω̇_0 + c_j - u_j/m_j. With every ρ_i = 0, B_i = c_i = 0: the
// point load's (5), (6) and Euler's equation of a free body.
#include <Eigen/Cholesky>

#include "dynamics_out.hpp"
#include "multilift/geometry/so3.hpp"

namespace multilift::detail {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

template <class Out>
void rigid_body(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                Out& out) {
  const std::size_t n = model.n();
  const double g = model.g();
  const Mat3 R0 = x.R0();
  const Vec3 W0 = x.Omega0();
  const Mat3& J0 = model.J_0();
  Mat6 K = Mat6::Zero();
  K.topLeftCorner<3, 3>() = model.m_y() * Mat3::Identity();  // (15.4)
  K.bottomRightCorner<3, 3>() = J0;
  Vec3 r_x = F.load;
  Vec3 r_R = F.load_moment - W0.cross(J0 * W0);  // Euler's equation of the load
  const bool free_links = model.any_free_flight();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = x.q(i), w = x.omega(i), rho = model.rho(i);
    const Mat3 B = R0 * hat(rho);
    Vec3 u_i = thrust_vector(x, i, u.vehicles[i]) + F.vehicles[i];
    if (free_links && link_free(model, x, i)) {
      // A free link's pull acts at p_i: -T q on the load, with its moment, +T q on the
      // vehicle (docs/model.md §14, §15).
      Vec3 q_r;
      bool acts;
      const double T = free_link_pull(model, x, i, q_r, acts);
      if (acts) {
        const Vec3 Tq = T * q_r;
        r_x -= Tq;
        r_R.noalias() += B.transpose() * Tq;
        u_i += Tq;
      }
      out.omega_dot(i) = u_i;
      if constexpr (Out::with_tension) out.tension(i) = T;
      continue;
    }
    out.omega_dot(i) = u_i;  // kept for the second pass, as in dynamics.cpp
    const double m_i = model.m(i);
    const Vec3 c = R0 * W0.cross(W0.cross(rho));
    const Mat3 P = m_i * q * q.transpose();
    const Mat3 PB = P * B;
    // K is symmetric and its Cholesky factorization reads the lower triangle only, so
    // the upper block -Σ P_i B_i is not formed.
    K.topLeftCorner<3, 3>() += P;
    K.bottomLeftCorner<3, 3>() -= PB.transpose();
    K.bottomRightCorner<3, 3>().noalias() += B.transpose() * PB;
    const double k = m_i * q.dot(c) + m_i * model.l(i) * w.squaredNorm() - q.dot(u_i);
    r_x -= k * q;
    r_R.noalias() += k * (B.transpose() * q);
  }
  Vec6 rhs;
  rhs << r_x, r_R;
  const Vec6 z = K.llt().solve(rhs);  // K is the load's generalized mass: SPD
  const Vec3 a = z.head<3>(), W0_dot = z.tail<3>();
  out.y_ddot() = a + g * e3;
  out.y_dot(x);
  out.load_rotation(W0);
  out.Omega0_dot() = W0_dot;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = x.q(i), w = x.omega(i), Omega = x.Omega(i), rho = model.rho(i);
    out.Omega(i, Omega);
    const Vec3 u_i = out.omega_dot(i);
    const double m_i = model.m(i), l_i = model.l(i);
    const Vec3 JOmega = model.J(i) * Omega;
    out.Omega_dot(i).noalias() = model.J_inv(i) * (u.vehicles[i].M - Omega.cross(JOmega));  // (7)
    // The attachment point's acceleration, less g e3.
    // -B_i Ω̇_0 + c_i = R_0 (Ω̇_0 × ρ_i + Ω_0 × (Ω_0 × ρ_i)), one product with R_0.
    const Vec3 a_i = a + R0 * (W0_dot.cross(rho) + W0.cross(W0.cross(rho)));
    if (free_links && link_free(model, x, i)) {
      out.omega_dot(i).setZero();
      out.free(i, free_r(model, x, i), free_r_dot(model, x, i), Vec3(a_i - u_i / m_i));
      continue;
    }
    out.omega_dot(i) = q.cross(model.inv_l(i) * a_i - model.inv_ml(i) * u_i);  // (15.5)
    if (free_links && model.free_flight(i)) out.free(i, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
    if constexpr (Out::with_tension)
      out.tension(i) = m_i * q.dot(a_i) + m_i * l_i * w.squaredNorm() - q.dot(u_i);  // (15.3)
  }
}

}  // namespace

void rigid_body_dynamics(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F, AccelerationsOut& out) {
  rigid_body(model, x, u, F, out);
}
void rigid_body_dynamics(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F, FieldOutOf<false>& out) {
  rigid_body(model, x, u, F, out);
}
void rigid_body_dynamics(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F, FieldOutOf<true>& out) {
  rigid_body(model, x, u, F, out);
}

}  // namespace multilift::detail

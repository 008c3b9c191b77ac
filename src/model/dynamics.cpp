#include "multilift/model/dynamics.hpp"

#include <Eigen/LU>

namespace multilift {

void forward_dynamics(const Model& model, const State& x, const Inputs& u, Accelerations& a) {
  const std::size_t n = model.n();
  const double g = model.g();
  // The per-vehicle force u_i (thrust plus external) is needed twice; it is kept in
  // the omega_dot slots between the two passes to avoid a scratch buffer.
  Mat3 M_q = model.m_y() * Mat3::Identity();  // (5) M_q = m_y I + Σ m_i q_i q_iᵀ
  Vec3 rhs = u.F_ext_load;
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleState& xi = x.vehicles[i];
    const Vec3 u_i = thrust_vector(xi, u.vehicles[i]) + u.vehicles[i].F_ext;
    a.omega_dot[i] = u_i;
    const double m_i = model.m(i);
    M_q.noalias() += m_i * xi.q * xi.q.transpose();
    rhs += (-m_i * model.l(i) * xi.omega.squaredNorm() + xi.q.dot(u_i)) * xi.q;  // (5), (8)
  }
  const Vec3 a_rel = M_q.inverse() * rhs;  // ÿ - g e3 from (5)
  a.y_ddot = a_rel + g * e3;
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleState& xi = x.vehicles[i];
    const Vec3 u_i = a.omega_dot[i];
    const double m_i = model.m(i), l_i = model.l(i);
    // (6); q̂ u⊥ = q × u since q × u∥ = 0
    a.omega_dot[i] = xi.q.cross(model.inv_l(i) * a_rel - model.inv_ml(i) * u_i);
    const Vec3 JOmega = model.J(i) * xi.Omega;
    a.Omega_dot[i].noalias() = model.J_inv(i) * (u.vehicles[i].M - xi.Omega.cross(JOmega));  // (7)
    // Link tension from vehicle i's Newton equation projected on q_i (SPEC §2).
    a.tension[i] = m_i * xi.q.dot(a_rel) + m_i * l_i * xi.omega.squaredNorm() - xi.q.dot(u_i);
  }
}

Vec3 vehicle_position(const Model& model, const State& x, std::size_t i) {
  return x.y - model.l(i) * x.vehicles[i].q;
}

Vec3 vehicle_velocity(const Model& model, const State& x, std::size_t i) {
  const VehicleState& xi = x.vehicles[i];
  return x.y_dot - model.l(i) * xi.omega.cross(xi.q);  // ẋ_i = ẏ - l_i q̇_i, (1)
}

}  // namespace multilift

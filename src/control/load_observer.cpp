#include "load_observer.hpp"

#include "multilift/model/dynamics.hpp"

namespace multilift::detail {

Vec3 load_momentum(const Model& model, const State& x) {
  const Vec3 y_dot = x.y_dot();
  Vec3 p = model.m_y() * y_dot;                              // (18.1) m_y ẏ
  for (std::size_t i = 0; i < model.n(); ++i) {
    if (link_free(model, x, i)) continue;  // a slack cable's vehicle is not the load's
    const Vec3 q = x.q(i);
    p += model.m(i) * q.dot(y_dot) * q;                      // (18.1) + m_i q_i q_iᵀ ẏ
  }
  return p;
}

Vec3 observed_force(const Model& model, const ObserverGains& o, const State& x,
                    std::size_t p_hat_x) {
  const double* p_hat = x.data() + p_hat_x;
  return o.bandwidth * (load_momentum(model, x) - Vec3(p_hat[0], p_hat[1], p_hat[2]));  // (18.3)
}

Vec3 momentum_rate(const Model& model, const State& x, const ControlOutput& out, bool simplified) {
  // ṗ = M_q ÿ + Ṁ_q ẏ, and (5) gives M_q ÿ = M_q g e3 + Σ_i (-m_i l_i |ω_i|² q_i + u_i∥).
  const Vec3 y_dot = x.y_dot();
  Vec3 rate = model.m_y() * model.g() * e3 + out.Fhat_y;        // (18.2) m_y g e3 + F̂_y
  for (std::size_t i = 0; i < model.n(); ++i) {
    if (link_free(model, x, i)) continue;  // (18.1): left out while its cable is slack
    const Vec3 q = x.q(i), w = x.omega(i);
    const Vec3 q_dot = w.cross(q);                              // (1)
    const VehicleControl& v = out.vehicles[i];
    // (29): f_i along -R_i e3, as the mixer gives it to the rotors within their limits
    // (§8): a thrust they cannot make is not read as a disturbance.
    const Rotors* rotors = model.rotors(i);
    const double f = rotors ? rotors->mix(v.f, v.M).f : v.f;
    const Vec3 u = simplified ? v.u : Vec3(-f * x.R(i).col(2));
    const double m = model.m(i);
    rate += m * model.g() * q.dot(e3) * q                      // m_i q_i q_iᵀ g e3 of M_q g e3
            - m * model.l(i) * w.squaredNorm() * q             // (5) -m_i l_i |ω_i|² q_i
            + q.dot(u) * q                                     // (5), (9) u_i∥
            + m * (q_dot * q.dot(y_dot) + q * q_dot.dot(y_dot));  // Ṁ_q ẏ, Ṁ_q = Σ m_i (q̇ qᵀ + q q̇ᵀ)
  }
  return rate;
}

}  // namespace multilift::detail

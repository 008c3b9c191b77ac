#include "attitude_law.hpp"

#include <cmath>
#include <string>
#include <type_traits>

#include "multilift/geometry/so3.hpp"

namespace multilift::detail {

void attitude_law(const Gains& k, const Mat3& J_i, const Mat3& R, const Vec3& Omega, const JVec& u,
                  const JVec& b1, bool b1_constant, bool exact_feedforward, std::size_t vehicle,
                  VehicleControl& out) {
  // Messages are built only when thrown: this runs at every integrator stage.
  const auto who = [vehicle] { return "vehicle " + std::to_string(vehicle + 1); };
  // Ω̇_c needs R_c to order 2, so every jet here is computed to order 2 only (u_i is
  // exact to that order, formation_law.hpp), order by order (jet.hpp: the same sums as
  // whole-jet products).
  Jet u2, u_norm, b3xb1_2, b3xb1_norm;
  JVec u_over, b3, b3xb1, c2, c1;
  const auto order = [&](auto order_) {
    constexpr int o = decltype(order_)::value;
    u2.c[o] = dot_at(u, u, o);
    sqrt_at(u2, u_norm, o);
    if constexpr (o == 0) {
      if (!std::isfinite(u_norm.value()))
        throw ControlOverflow(who() + ": the desired force u_i is not finite, nor then is (27)");
      if (!(u_norm.value() > 1e-6))
        throw ControlSingularity(who() + ": the desired force u_i is zero, (27) has no direction");
    }
    div_at(u.coefficient(o), u_norm, u_over, o);
    b3.set_coefficient(o, -u_over.coefficient(o));  // (27)
    // A b_1i that does not turn is a constant jet: one term of the product.
    b3xb1.set_coefficient(
        o, b1_constant ? Vec3(b3.coefficient(o).cross(b1.value())) : cross_at(b3, b1, o));
    b3xb1_2.c[o] = dot_at(b3xb1, b3xb1, o);
    sqrt_at(b3xb1_2, b3xb1_norm, o);
    if constexpr (o == 0)
      if (!(b3xb1_norm.value() > 1e-3))  // as for (17): within 1e-3 rad of parallel
        throw ControlSingularity(who() + ": b1 is parallel to the desired thrust axis b3, (28)");
    div_at(b3xb1.coefficient(o), b3xb1_norm, c2, o);  // (28) b̂3 b1/|b̂3 b1|
    c1.set_coefficient(o, cross_at(c2, b3, o));       // (28) -b̂3² b1/|b̂3² b1|
  };
  order(std::integral_constant<int, 0>{});
  order(std::integral_constant<int, 1>{});
  order(std::integral_constant<int, 2>{});
  out.R_c.col(0) = c1.value();
  out.R_c.col(1) = c2.value();
  out.R_c.col(2) = b3.value();
  if (exact_feedforward) {
    // Ω̂_c = R_cᵀ Ṙ_c: its entries (3,2), (1,3), (2,1) are c3·ċ2, c1·ċ3, c2·ċ1.
    const JVec Omega_c{dot<1>(b3, d_dt(c2)), dot<1>(c1, d_dt(b3)), dot<1>(c2, d_dt(c1))};
    out.Omega_c = Omega_c.value();
    out.Omega_c_dot = Omega_c.derivative(1);
  } else {
    out.Omega_c.setZero();
    out.Omega_c_dot.setZero();
  }
  const Mat3 RtRc = R.transpose() * out.R_c;
  out.e_R = 0.5 * vee(RtRc.transpose() - RtRc);  // ½ (R_cᵀR - RᵀR_c)^∨
  const Vec3 Omega_c_body = RtRc * out.Omega_c;  // R_iᵀ R_ci Ω_ci
  out.e_Omega = Omega - Omega_c_body;
  out.f = -u.value().dot(R.col(2));  // (29)
  const double eps = k.epsilon;
  out.M = -(k.k_R / (eps * eps)) * out.e_R - (k.k_Omega / eps) * out.e_Omega +
          Omega.cross(J_i * Omega) -
          J_i * (Omega.cross(Omega_c_body) - RtRc * out.Omega_c_dot);  // (30)
}

}  // namespace multilift::detail

#include "attitude_law.hpp"

#include <cmath>
#include <string>

#include "multilift/geometry/so3.hpp"

namespace multilift::detail {

void attitude_law(const Gains& k, const Mat3& J_i, const Mat3& R, const Vec3& Omega, const JVec& u,
                  const JVec& b1, bool exact_feedforward, std::size_t vehicle,
                  VehicleControl& out) {
  // Messages are built only when thrown: this runs at every integrator stage.
  const auto who = [vehicle] { return "vehicle " + std::to_string(vehicle + 1); };
  // Ω̇_c needs R_c to order 2, so every jet here is computed to order 2 only (u_i is
  // exact to that order, formation_law.hpp).
  constexpr int d = 2;
  const Jet u_norm = norm_to<d>(u);
  if (!std::isfinite(u_norm.value()))
    throw ControlOverflow(who() + ": the desired force u_i is not finite, nor then is (27)");
  if (!(u_norm.value() > 1e-6))
    throw ControlSingularity(who() + ": the desired force u_i is zero, (27) has no direction");
  const JVec b3 = -div_to<d>(u, u_norm);  // (27)
  const JVec b3xb1 = cross<d>(b3, b1);
  const Jet b3xb1_norm = norm_to<d>(b3xb1);
  if (!(b3xb1_norm.value() > 1e-3))  // as for (17): within 1e-3 rad of parallel
    throw ControlSingularity(who() + ": b1 is parallel to the desired thrust axis b3, (28)");
  const JVec c2 = div_to<d>(b3xb1, b3xb1_norm);  // (28) b̂3 b1/|b̂3 b1|
  const JVec c1 = cross<d>(c2, b3);              // (28) -b̂3² b1/|b̂3² b1|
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
  out.e_Omega = Omega - RtRc * out.Omega_c;
  out.f = -u.value().dot(R.col(2));  // (29)
  const double eps = k.epsilon;
  out.M = -(k.k_R / (eps * eps)) * out.e_R - (k.k_Omega / eps) * out.e_Omega +
          Omega.cross(J_i * Omega) -
          J_i * (Omega.cross(RtRc * out.Omega_c) - RtRc * out.Omega_c_dot);  // (30)
}

}  // namespace multilift::detail

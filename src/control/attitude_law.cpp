#include "attitude_law.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "multilift/geometry/so3.hpp"

namespace multilift::detail {
namespace {

// Messages are built only when thrown: this runs at every integrator stage.
std::string who(std::size_t vehicle) {
  return "vehicle " + std::to_string(vehicle + 1);
}

// Coefficient o of (27) and (28) for one vehicle. Ω̇_c needs R_c to order 2, so every jet
// here is computed to order 2 only (u_i is exact to that order, formation_law.hpp).
template <int o>
void frame_at(const JVec& u, bool b1_constant, std::size_t vehicle, AttitudeJets& a) {
  a.u2.c[o] = square_at(u, o);
  sqrt_at(a.u2, a.u_norm, o);
  if constexpr (o == 0) {
    if (!std::isfinite(a.u_norm.value()))
      throw ControlOverflow(who(vehicle) +
                            ": the desired force u_i is not finite, nor then is (27)");
    if (!(a.u_norm.value() > 1e-6))
      throw ControlSingularity(who(vehicle) +
                               ": the desired force u_i is zero, (27) has no direction");
  }
  div_at(u.coefficient(o), a.u_norm, a.u_over, o);
  a.b3.set_coefficient(o, -a.u_over.coefficient(o));  // (27)
  // A b_1i that does not turn is a constant jet: one term of the product.
  a.b3xb1.set_coefficient(
      o, b1_constant ? Vec3(a.b3.coefficient(o).cross(a.b1.value())) : cross_at(a.b3, a.b1, o));
  a.b3xb1_2.c[o] = square_at(a.b3xb1, o);
  sqrt_at(a.b3xb1_2, a.b3xb1_norm, o);
  if constexpr (o == 0)
    if (!(a.b3xb1_norm.value() > 1e-3))  // as for (17): within 1e-3 rad of parallel
      throw ControlSingularity(who(vehicle) +
                               ": b1 is parallel to the desired thrust axis b3, (28)");
  div_at(a.b3xb1.coefficient(o), a.b3xb1_norm, a.c2, o);  // (28) b̂3 b1/|b̂3 b1|
  a.c1.set_coefficient(o, cross_at(a.c2, a.b3, o));       // (28) -b̂3² b1/|b̂3² b1|
}

// (29)–(30) for one vehicle, from its R_c and the jets of its columns.
void moments(const Gains& k, const Mat3& J_i, const Mat3& R, const Vec3& Omega, const Vec3& u,
             const AttitudeJets& a, bool exact_feedforward, VehicleControl& out) {
  out.R_c.col(0) = a.c1.value();
  out.R_c.col(1) = a.c2.value();
  out.R_c.col(2) = a.b3.value();
  if (exact_feedforward) {
    // Ω̂_c = R_cᵀ Ṙ_c: its entries (3,2), (1,3), (2,1) are c3·ċ2, c1·ċ3, c2·ċ1.
    const JVec Omega_c{dot<1>(a.b3, d_dt(a.c2)), dot<1>(a.c1, d_dt(a.b3)),
                       dot<1>(a.c2, d_dt(a.c1))};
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
  out.f = -u.dot(R.col(2));  // (29)
  const double eps = k.epsilon;
  out.M = -(k.k_R / (eps * eps)) * out.e_R - (k.k_Omega / eps) * out.e_Omega +
          Omega.cross(J_i * Omega) -
          J_i * (Omega.cross(Omega_c_body) - RtRc * out.Omega_c_dot);  // (30)
}

}  // namespace

void attitude_laws(const Gains& k, const Model& model, const State& x, const std::vector<JVec>& u,
                   bool b1_constant, bool exact_feedforward, std::vector<AttitudeJets>& A,
                   std::vector<VehicleControl>& out) {
  const std::size_t n = model.n();
  [&]<int... o>(std::integer_sequence<int, o...>) {
    (([&] {
       for (std::size_t i = 0; i < n; ++i) frame_at<o>(u[i], b1_constant, i, A[i]);
     }()),
     ...);
  }
  (std::make_integer_sequence<int, 3>{});
  for (std::size_t i = 0; i < n; ++i)
    moments(k, model.J(i), x.R(i), x.Omega(i), u[i].value(), A[i], exact_feedforward, out[i]);
}

}  // namespace multilift::detail

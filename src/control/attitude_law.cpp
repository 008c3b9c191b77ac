#include "attitude_law.hpp"

#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "multilift/geometry/so3.hpp"

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {
namespace {

// Messages are built only when thrown: this runs at every integrator stage.
std::string who(std::size_t vehicle) {
  return "vehicle " + std::to_string(vehicle + 1);
}

// Coefficient o of (27) and (28) for a pair of vehicles. Ω̇_c needs R_c to order 2, so
// every jet here is computed to order 2 only (u_i is exact to that order,
// formation_law.hpp).
template <int o>
void frame_at(const LJVec& u, bool b1_constant, AttitudeJets& a) {
  a.u2.c[o] = square_at(u, o);
  sqrt_at(a.u2, a.u_norm, o);
  div_at(u.coefficient(o), a.u_norm, a.u_over, o);
  a.b3.set_coefficient(o, -a.u_over.coefficient(o));  // (27)
  // A b_1i that does not turn is a constant jet: one term of the product.
  a.b3xb1.set_coefficient(
      o, b1_constant ? cross(a.b3.coefficient(o), a.b1.coefficient(0)) : cross_at(a.b3, a.b1, o));
  a.b3xb1_2.c[o] = square_at(a.b3xb1, o);
  sqrt_at(a.b3xb1_2, a.b3xb1_norm, o);
  div_at(a.b3xb1.coefficient(o), a.b3xb1_norm, a.c2, o);  // (28) b̂3 b1/|b̂3 b1|
  a.c1.set_coefficient(o, cross_at(a.c2, a.b3, o));       // (28) -b̂3² b1/|b̂3² b1|
}

// Where (27) or (28) is undefined for vehicle i, lane l of pair a.
void check(const AttitudeJets& a, std::size_t l, std::size_t vehicle) {
  const double u_norm = a.u_norm.c[0][l];
  if (!std::isfinite(u_norm))
    throw ControlOverflow(who(vehicle) + ": the desired force u_i is not finite, nor then is (27)");
  if (!(u_norm > 1e-6))
    throw ControlSingularity(who(vehicle) +
                             ": the desired force u_i is zero, (27) has no direction");
  if (!(a.b3xb1_norm.c[0][l] > 1e-3))  // as for (17): within 1e-3 rad of parallel
    throw ControlSingularity(who(vehicle) + ": b1 is parallel to the desired thrust axis b3, (28)");
}

// Coefficients 0 and 1 of a·ḃ, as dot<1>(a, d_dt(b)) computes them for one vehicle.
struct LanePair {
  Lanes first, second;
};
LanePair dot_rate(const LJVec& a, const LJVec& b) {
  const auto m = [](const LJet& p, const LJet& q) {
    const Lanes q0 = 1.0 * q.c[1], q1 = 2.0 * q.c[2];
    return LanePair{p.c[0] * q0, p.c[0] * q1 + p.c[1] * q0};
  };
  const auto x = m(a.x, b.x), y = m(a.y, b.y), z = m(a.z, b.z);
  return {(x.first + y.first) + z.first, (x.second + y.second) + z.second};
}

// (29)–(30) for vehicle i, lane l of pair a. The lane is a constant so that the numbers
// come out of their registers, not through memory.
template <std::size_t l>
void moments(const Gains& k, const Mat3& J_i, const Mat3& R, const Vec3& Omega, const LJVec& u_p,
             const AttitudeJets& a, bool exact_feedforward, VehicleControl& out) {
  const Vec3 u = lane(u_p.coefficient(0), l);
  out.R_c.col(0) = lane(a.c1.coefficient(0), l);
  out.R_c.col(1) = lane(a.c2.coefficient(0), l);
  out.R_c.col(2) = lane(a.b3.coefficient(0), l);
  if (exact_feedforward) {
    out.Omega_c = lane(a.Omega_c, l);
    out.Omega_c_dot = lane(a.Omega_c_dot, l);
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

void attitude_laws(const Gains& k, const Model& model, const State& x, const std::vector<LJVec>& u,
                   bool b1_constant, bool exact_feedforward, std::vector<AttitudeJets>& A,
                   std::vector<VehicleControl>& out) {
  const std::size_t n = model.n(), pairs = A.size();
  [&]<int... o>(std::integer_sequence<int, o...>) {
    (([&] {
       for (std::size_t p = 0; p < pairs; ++p) {
         frame_at<o>(u[p], b1_constant, A[p]);
         if constexpr (o == 0)  // vehicle by vehicle, in order
           for (std::size_t l = 0; l < lanes && lanes * p + l < n; ++l)
             check(A[p], l, lanes * p + l);
       }
     }()),
     ...);
  }
  (std::make_integer_sequence<int, 3>{});
  if (exact_feedforward)
    for (AttitudeJets& a : A) {
      // Ω̂_c = R_cᵀ Ṙ_c: its entries (3,2), (1,3), (2,1) are c3·ċ2, c1·ċ3, c2·ċ1.
      const auto x = dot_rate(a.b3, a.c2), y = dot_rate(a.c1, a.b3), z = dot_rate(a.c2, a.c1);
      a.Omega_c = {x.first, y.first, z.first};
      a.Omega_c_dot = {x.second, y.second, z.second};
    }
  for_each_vehicle(n, [&](std::size_t i, auto l) {
    moments<decltype(l)::value>(k, model.J(i), x.R(i), x.Omega(i), u[i / lanes], A[i / lanes],
                                exact_feedforward, out[i]);
  });
}

}  // namespace MULTILIFT_LANE_NS
}  // namespace multilift::detail

#include "attitude_law.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "multilift/model/rotors.hpp"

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
MULTILIFT_HOT void frame_at(const LJVec& u, bool b1_constant, AttitudeJets& a) {
  a.u2.c[o] = square_at(u, o);
  sqrt_at(a.u2, a.u_norm, o, a.u_norm_r);
  div_at(u.coefficient(o), a.u_norm, a.u_over, o, a.u_norm_r);
  a.b3.set_coefficient(o, -a.u_over.coefficient(o));  // (27)
  // A b_1i that does not turn is a constant jet: one term of the product.
  a.b3xb1.set_coefficient(
      o, b1_constant ? cross(a.b3.coefficient(o), a.b1.coefficient(0)) : cross_at(a.b3, a.b1, o));
  a.b3xb1_2.c[o] = square_at(a.b3xb1, o);
  sqrt_at(a.b3xb1_2, a.b3xb1_norm, o, a.b3xb1_norm_r);
  div_at(a.b3xb1.coefficient(o), a.b3xb1_norm, a.c2, o, a.b3xb1_norm_r);  // (28) b̂3 b1/|b̂3 b1|
  a.c1.set_coefficient(o, cross_at(a.c2, a.b3, o));  // (28) -b̂3² b1/|b̂3² b1|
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
MULTILIFT_HOT LanePair dot_rate(const LJVec& a, const LJVec& b) {
  const auto m = [](const LJet& p, const LJet& q) {
    const Lanes q0 = 1.0 * q.c[1], q1 = 2.0 * q.c[2];
    return LanePair{p.c[0] * q0, p.c[0] * q1 + p.c[1] * q0};
  };
  const auto x = m(a.x, b.x), y = m(a.y, b.y), z = m(a.z, b.z);
  return {(x.first + y.first) + z.first, (x.second + y.second) + z.second};
}

// A v. Rows 1 and 2 add from the left; row 3 adds its last two terms first, as Eigen's
// 3 × 3 products do (rows 1–2 in one SSE2 packet, row 3 by a reduction), so that (30) in
// lanes gives the numbers of its plain Eigen form to the bit.
MULTILIFT_HOT LVec times(const LMat3& A, const LVec& v) {
  return {(A.e[0][0] * v.x + A.e[0][1] * v.y) + A.e[0][2] * v.z,
          (A.e[1][0] * v.x + A.e[1][1] * v.y) + A.e[1][2] * v.z,
          A.e[2][0] * v.x + (A.e[2][1] * v.y + A.e[2][2] * v.z)};
}

// (29)–(30) for the vehicles of group a, from their R_i and Ω_i.
MULTILIFT_HOT void moments(const LMat3& R, const LVec& Omega, const LVec& u,
                           bool exact_feedforward, AttitudeJets& a) {
  const LVec R_c[3] = {a.c1.coefficient(0), a.c2.coefficient(0), a.b3.coefficient(0)};  // (28)
  const auto row = [](const LVec& v, int r) -> const Lanes& {
    return r == 0 ? v.x : r == 1 ? v.y : v.z;
  };
  LMat3 RtRc;  // R_iᵀ R_ci
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      RtRc.e[i][j] =
          (R.e[0][i] * row(R_c[j], 0) + R.e[1][i] * row(R_c[j], 1)) + R.e[2][i] * row(R_c[j], 2);
  if (!exact_feedforward) a.Omega_c = a.Omega_c_dot = LVec{};
  const Lanes half = splat(0.5);
  a.e_R = {half * (RtRc.e[1][2] - RtRc.e[2][1]), half * (RtRc.e[2][0] - RtRc.e[0][2]),
           half * (RtRc.e[0][1] - RtRc.e[1][0])};    // ½ (R_cᵀR - RᵀR_c)^∨
  const LVec Omega_c_body = times(RtRc, a.Omega_c);  // R_iᵀ R_ci Ω_ci
  a.e_Omega = Omega - Omega_c_body;
  a.f = -((u.x * R.e[0][2] + u.y * R.e[1][2]) + u.z * R.e[2][2]);  // (29)
  a.M = ((a.k_e_R * a.e_R - a.k_e_Omega * a.e_Omega) + cross(Omega, times(a.J, Omega))) -
        times(a.J, cross(Omega, Omega_c_body) - times(RtRc, a.Omega_c_dot));  // (30)
}

}  // namespace

void set_inertia(const Model& model, std::vector<AttitudeJets>& A) {
  for (std::size_t p = 0; p < A.size(); ++p)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        A[p].J.e[r][c] = gather(p, model.n(), [&](std::size_t i) { return model.J(i)(r, c); });
}

void set_gains(const Model& model, const ControllerConfig& c, std::vector<AttitudeJets>& A) {
  if (c.model != AttitudeModel::full) return;  // no attitude to control
  std::vector<Mat3> J(model.n());
  std::vector<VehicleAuthority> can(model.n());
  for (std::size_t i = 0; i < model.n(); ++i) {
    J[i] = model.J(i);
    const Rotors* r = model.rotors(i);
    can[i] = authority(r ? &r->parameters() : nullptr, model.m(i), model.m_y(), model.n(),
                       model.g());
  }
  const std::vector<AttitudeGains> g = attitude_gains(c, J, can);
  const double eps = c.gains.epsilon;
  for (std::size_t p = 0; p < A.size(); ++p) {
    A[p].k_e_R = gather(p, model.n(), [&](std::size_t i) { return -(g[i].k_R / (eps * eps)); });
    A[p].k_e_Omega = gather(p, model.n(), [&](std::size_t i) { return g[i].k_Omega / eps; });
  }
}

MULTILIFT_HOT void attitude_laws(const State& x, const std::vector<LJVec>& u,
                                 bool b1_constant, bool exact_feedforward, bool everything,
                                 std::vector<AttitudeJets>& A, std::vector<VehicleControl>& out) {
  const std::size_t n = x.n(), pairs = A.size();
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
  for (std::size_t p = 0; p < pairs; ++p) {
    AttitudeJets& a = A[p];
    if (exact_feedforward) {
      // Ω̂_c = R_cᵀ Ṙ_c: its entries (3,2), (1,3), (2,1) are c3·ċ2, c1·ċ3, c2·ċ1.
      const auto x = dot_rate(a.b3, a.c2), y = dot_rate(a.c1, a.b3), z = dot_rate(a.c2, a.c1);
      a.Omega_c = {x.first, y.first, z.first};
      a.Omega_c_dot = {x.second, y.second, z.second};
    }
    LMat3 R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        R.e[r][c] = gather(p, n, [&](std::size_t i) { return x.R(i)(r, c); });
    const LVec Omega = gather_vec(p, n, [&](std::size_t i) { return x.Omega(i); });
    moments(R, Omega, u[p].coefficient(0), exact_feedforward, a);
  }
  for_each_vehicle(n, [&](std::size_t i, auto l) {
    const AttitudeJets& a = A[i / lanes];
    VehicleControl& v = out[i];
    v.f = a.f[decltype(l)::value];
    v.M = lane(a.M, l);
    if (!everything) return;
    v.R_c.col(0) = lane(a.c1.coefficient(0), l);
    v.R_c.col(1) = lane(a.c2.coefficient(0), l);
    v.R_c.col(2) = lane(a.b3.coefficient(0), l);
    v.Omega_c = lane(a.Omega_c, l);
    v.Omega_c_dot = lane(a.Omega_c_dot, l);
    v.e_R = lane(a.e_R, l);
    v.e_Omega = lane(a.e_Omega, l);
  });
}

}  // namespace MULTILIFT_LANE_NS
}  // namespace multilift::detail

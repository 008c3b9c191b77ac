#pragma once
// TS², the link of a vehicle: (q, ω) with |q| = 1, q·ω = 0 (docs/model.md §6). SE(3) ∋
// (A, a) acts by (q, ω) ↦ (A q, A ω + a × A q), which keeps both constraints exactly. The
// model writes ω̇ in the second half of the slot; the algebra element is (ω, q × ω̇),
// since (q × ω̇) × q = ω̇ for ω̇ ⊥ q, (6), and q̇ = ω × q, (1).
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "lanes.hpp"
#include "multilift/geometry/so3.hpp"

namespace multilift::detail {

struct SphereTangent {
  using CVec = Eigen::Map<const Vec3>;
  using Vec = Eigen::Map<Vec3>;
  static constexpr std::size_t nx = 6, na = 6;  // (q, ω); se(3): rotation w, translation r
  static constexpr bool completes = true, abelian = false;
  static std::string name() { return "TS^2"; }

  static void initial(double* x) {
    Vec{x} = e3;
    Vec(x + 3).setZero();
  }
  static void complete(const double* x, double* xi) {
    const Vec3 omega_dot = CVec(xi + 3);
    Vec{xi} = CVec(x + 3);                   // (1) q̇ = ω × q
    Vec(xi + 3) = CVec(x).cross(omega_dot);  // (6) through the TS² action
  }
  static void act(const double* xi, const double* x0, double* x) {
    const Vec3 w = CVec(xi), r = CVec(xi + 3), q0 = CVec(x0), omega0 = CVec(x0 + 3);
    const auto k = rodrigues_coefficients_squared(w.squaredNorm());
    const Vec3 wq = w.cross(q0), ww = w.cross(omega0);
    const Vec3 q = q0 + k.a * wq + k.b * w.cross(wq);       // A q
    const Vec3 Aw = omega0 + k.a * ww + k.b * w.cross(ww);  // A ω
    const Vec3 wr = w.cross(r);
    const Vec3 a_tr = r + k.b * wr + k.c * w.cross(wr);  // a = J_l(w) r, the SE(3) exponential
    Vec{x} = q;
    Vec(x + 3) = Aw + a_tr.cross(q);
  }
  // act() of L elements, element l at xi + l·sa, x0 + l·sx and x + l·sx, in lanes: the
  // same operations in the same order. An element past the series' bound takes the
  // closed forms, which need sin and cos; then all L go through act() one by one.
  template <std::size_t L>
  static void act_lanes(const double* xi, std::size_t sa, const double* x0, double* x,
                        std::size_t sx) {
    using A = Lanes<L>;
    using V3 = typename A::V3;
    const V3 w = A::load3(xi, sa);
    const typename A::V t2 = A::squared_norm(w);
    if (!A::all(t2 < rodrigues_series_bound)) {
      for (std::size_t l = 0; l < L; ++l) act(xi + l * sa, x0 + l * sx, x + l * sx);
      return;
    }
    const auto k = rodrigues_series_of(t2);
    const V3 r = A::load3(xi + 3, sa), q0 = A::load3(x0, sx), omega0 = A::load3(x0 + 3, sx);
    const V3 wq = A::cross(w, q0), ww = A::cross(w, omega0), wwq = A::cross(w, wq),
             www = A::cross(w, ww);
    const V3 q = {q0.x + k.a * wq.x + k.b * wwq.x, q0.y + k.a * wq.y + k.b * wwq.y,
                  q0.z + k.a * wq.z + k.b * wwq.z};
    const V3 Aw = {omega0.x + k.a * ww.x + k.b * www.x, omega0.y + k.a * ww.y + k.b * www.y,
                   omega0.z + k.a * ww.z + k.b * www.z};
    const V3 wr = A::cross(w, r), wwr = A::cross(w, wr);
    const V3 a_tr = {r.x + k.b * wr.x + k.c * wwr.x, r.y + k.b * wr.y + k.c * wwr.y,
                     r.z + k.b * wr.z + k.c * wwr.z};
    const V3 aq = A::cross(a_tr, q);
    A::store3(q, x, sx);
    A::store3({Aw.x + aq.x, Aw.y + aq.y, Aw.z + aq.z}, x + 3, sx);
  }
  static void bracket(double s, const double* a, const double* b, double* u) {
    // se(3): [(w1, r1), (w2, r2)] = (w1 × w2, w1 × r2 - w2 × r1)
    const Vec3 w1 = CVec(a), r1 = CVec(a + 3), w2 = CVec(b), r2 = CVec(b + 3);
    Vec{u} += s * w1.cross(w2);
    Vec(u + 3) += s * (w1.cross(r2) - w2.cross(r1));
  }
  static void derivative(const double* x, const double* f, double* dx) {
    Vec{dx} = CVec(x + 3).cross(CVec(x));  // (1)
    Vec(dx + 3) = CVec(f + 3);             // (6)
  }
  // How far an element is from TS²: | |q| - 1 | (ω along q is left to project()).
  static double off_manifold(const double* x) { return std::abs(CVec(x).norm() - 1.0); }
  static void project(double* x) {
    Vec q(x), omega(x + 3);
    q = Vec3(q).normalized();
    const Vec3 w = omega;
    omega = w - q.dot(w) * q;
  }
};

}  // namespace multilift::detail

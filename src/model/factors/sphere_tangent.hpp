#pragma once
// TS², the link of a vehicle: (q, ω) with |q| = 1, q·ω = 0 (docs/model.md §6). SE(3) ∋
// (A, a) acts by (q, ω) ↦ (A q, A ω + a × A q), which keeps both constraints exactly. The
// model writes ω̇ in the second half of the slot; the algebra element is (ω, q × ω̇),
// since (q × ω̇) × q = ω̇ for ω̇ ⊥ q, (6), and q̇ = ω × q, (1).
#include <Eigen/Geometry>
#include <string>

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
  static void project(double* x) {
    Vec q(x), omega(x + 3);
    q = Vec3(q).normalized();
    const Vec3 w = omega;
    omega = w - q.dot(w) * q;
  }
};

}  // namespace multilift::detail

// TS², the link of a vehicle: (q, ω) with |q| = 1, q·ω = 0 (docs/model.md). SE(3) ∋ (A, a)
// acts by (q, ω) ↦ (A q, A ω + a × A q), which keeps both constraints exactly; the
// model's field is ω̇, and its algebra element is (ω, q × ω̇), since (q × ω̇) × q = ω̇ for
// ω̇ ⊥ q, (6), and q̇ = ω × q, (1).
#include <Eigen/Geometry>

#include "multilift/geometry/so3.hpp"
#include "multilift/model/state_space.hpp"

namespace multilift {
namespace {

using CVec = Eigen::Map<const Vec3>;
using Vec = Eigen::Map<Vec3>;

class SphereTangent final : public Factor {
 public:
  std::string name() const override { return "TS^2"; }
  std::size_t coordinates() const override { return 6; }  // q, ω
  std::size_t algebra() const override { return 6; }      // se(3): rotation w, translation r
  std::size_t field() const override { return 3; }        // ω̇, in the translation half
  std::size_t field_offset() const override { return 3; }
  bool completes_algebra() const override { return true; }
  bool abelian() const override { return false; }

  void initial(std::size_t count, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, x += 6) {
      Vec{x} = e3;
      Vec(x + 3).setZero();
    }
  }

  void complete_algebra(std::size_t count, const double* x, double* xi) const override {
    for (std::size_t i = 0; i < count; ++i, x += 6, xi += 6) {
      const Vec3 omega_dot = CVec(xi + 3);
      Vec{xi} = CVec(x + 3);                   // (1) q̇ = ω × q
      Vec(xi + 3) = CVec(x).cross(omega_dot);  // (6) through the TS² action
    }
  }

  void act(std::size_t count, const double* xi, const double* x0, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, xi += 6, x0 += 6, x += 6) {
      const Vec3 w = CVec(xi), r = CVec(xi + 3), q0 = CVec(x0), omega0 = CVec(x0 + 3);
      const auto k = rodrigues_coefficients(w.norm());
      const Vec3 wq = w.cross(q0), ww = w.cross(omega0);
      const Vec3 q = q0 + k.a * wq + k.b * w.cross(wq);       // A q
      const Vec3 Aw = omega0 + k.a * ww + k.b * w.cross(ww);  // A ω
      const Vec3 wr = w.cross(r);
      const Vec3 a_tr = r + k.b * wr + k.c * w.cross(wr);  // a = J_l(w) r, the SE(3) exponential
      Vec{x} = q;
      Vec(x + 3) = Aw + a_tr.cross(q);
    }
  }

  void add_bracket(std::size_t count, double s, const double* a, const double* b,
                   double* u) const override {
    for (std::size_t i = 0; i < count; ++i, a += 6, b += 6, u += 6) {
      // se(3): [(w1, r1), (w2, r2)] = (w1 × w2, w1 × r2 - w2 × r1)
      const Vec3 w1 = CVec(a), r1 = CVec(a + 3), w2 = CVec(b), r2 = CVec(b + 3);
      Vec{u} += s * w1.cross(w2);
      Vec(u + 3) += s * (w1.cross(r2) - w2.cross(r1));
    }
  }

  void to_derivative(std::size_t count, const double* x, const double* f,
                     double* dx) const override {
    for (std::size_t i = 0; i < count; ++i, x += 6, f += 6, dx += 6) {
      Vec{dx} = CVec(x + 3).cross(CVec(x));  // (1)
      Vec(dx + 3) = CVec(f + 3);             // (6)
    }
  }

  void project(std::size_t count, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, x += 6) {
      Vec q(x), omega(x + 3);
      q = Vec3(q).normalized();
      const Vec3 w = omega;
      omega = w - q.dot(w) * q;
    }
  }
};

}  // namespace

std::shared_ptr<const Factor> sphere_tangent_factor() {
  static const auto f = std::make_shared<SphereTangent>();
  return f;
}

}  // namespace multilift

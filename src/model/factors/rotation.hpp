#pragma once
// SO(3), the attitude of a vehicle (docs/model.md §6): R ↦ R exp(θ̂) with body-frame
// increments θ, so RᵀR = I holds by construction; the model's field is the body rate Ω,
// which is θ̇, (2) Ṙ = R Ω̂. Acting from the right flips the sign of the bracket.
#include <string>

#include "multilift/geometry/so3.hpp"

namespace multilift::detail {

struct Rotation {
  using CVec = Eigen::Map<const Vec3>;
  using Vec = Eigen::Map<Vec3>;
  using CMat = Eigen::Map<const Mat3>;
  using Mat = Eigen::Map<Mat3>;
  static constexpr std::size_t nx = 9, na = 3;  // R column by column; θ, body frame
  static constexpr bool completes = false, abelian = false;
  static std::string name() { return "SO(3)"; }

  static void initial(double* x) { Mat(x).setIdentity(); }
  static void complete(const double*, double*) {}
  static void act(const double* xi, const double* x0, double* x) {
    Mat{x}.noalias() = CMat(x0) * exp_so3(CVec(xi));
  }
  static void bracket(double s, const double* a, const double* b, double* u) {
    // so(3) acting from the right: the bracket of body-frame increments is -θ1 × θ2.
    Vec{u} -= s * CVec(a).cross(CVec(b));
  }
  static void derivative(const double* x, const double* f, double* dx) {
    Mat{dx}.noalias() = CMat(x) * hat(CVec(f));  // (2)
  }
  static void project(double* x) { Mat{x} = reorthonormalize(CMat(x)); }
};

}  // namespace multilift::detail

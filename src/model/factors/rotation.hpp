#pragma once
// SO(3), the attitude of a vehicle (docs/model.md §6): R ↦ R exp(θ̂) with body-frame
// increments θ, so RᵀR = I holds by construction; the model's field is the body rate Ω,
// which is θ̇, (2) Ṙ = R Ω̂. Acting from the right flips the sign of the bracket.
#include <string>

#include "lanes.hpp"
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
  // act() of L elements in lanes (sphere_tangent.hpp): exp_so3's operations, then the
  // product R0 exp(θ̂) summed as Eigen's product sums it.
  template <std::size_t L>
  static void act_lanes(const double* xi, std::size_t sa, const double* x0, double* x,
                        std::size_t sx) {
    using A = Lanes<L>;
    using V = typename A::V;
    const typename A::V3 theta = A::load3(xi, sa);
    const V t2 = A::squared_norm(theta);
    if (!A::all(t2 < rodrigues_series_bound)) {
      for (std::size_t l = 0; l < L; ++l) act(xi + l * sa, x0 + l * sx, x + l * sx);
      return;
    }
    const auto k = rodrigues_series_of(t2);
    const V th[3] = {theta.x, theta.y, theta.z};
    const V bth[3] = {k.b * theta.x, k.b * theta.y, k.b * theta.z};
    V E[3][3];  // E[row][col], exp_so3: b θθᵀ + (1 - b|θ|²) I + a θ̂
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) E[i][j] = th[j] * bth[i];
    const V d = 1.0 - k.b * t2;
    for (int i = 0; i < 3; ++i) E[i][i] += d;
    const V s[3] = {k.a * theta.x, k.a * theta.y, k.a * theta.z};
    E[0][1] -= s[2];
    E[1][0] += s[2];
    E[0][2] += s[1];
    E[2][0] -= s[1];
    E[1][2] -= s[0];
    E[2][1] += s[0];
    V R0[3][3];
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) R0[i][c] = A::load(x0 + i + 3 * c, sx);
    // Eigen takes rows 0 and 1 of a column in one packet, (p0 + p1) + p2, and row 2 as a
    // sum unrolled in halves, p0 + (p1 + p2).
    for (int j = 0; j < 3; ++j)
      A::store3({R0[0][0] * E[0][j] + R0[0][1] * E[1][j] + R0[0][2] * E[2][j],
                 R0[1][0] * E[0][j] + R0[1][1] * E[1][j] + R0[1][2] * E[2][j],
                 R0[2][0] * E[0][j] + (R0[2][1] * E[1][j] + R0[2][2] * E[2][j])},
                x + 3 * j, sx);
  }
  static void bracket(double s, const double* a, const double* b, double* u) {
    // so(3) acting from the right: the bracket of body-frame increments is -θ1 × θ2.
    Vec{u} -= s * CVec(a).cross(CVec(b));
  }
  static void derivative(const double* x, const double* f, double* dx) {
    Mat{dx}.noalias() = CMat(x) * hat(CVec(f));  // (2)
  }
  // How far an element is from SO(3): the largest entry of RᵀR - I, and 2 for a
  // reflection (det R < 0), which no rounding makes.
  static double off_manifold(const double* x) {
    const Mat3 R = CMat(x);
    if (R.determinant() < 0.0) return 2.0;
    return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  }
  static void project(double* x) { Mat{x} = reorthonormalize(CMat(x)); }
};

}  // namespace multilift::detail

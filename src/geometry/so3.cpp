#include "multilift/geometry/so3.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace multilift {

Vec3 rotate_exp(const Vec3& theta, const Vec3& v) {
  const auto k = rodrigues_coefficients_squared(theta.squaredNorm());
  const Vec3 tv = theta.cross(v);
  return v + k.a * tv + k.b * theta.cross(tv);
}

Vec3 log_so3(const Mat3& R) {
  const double cos_angle = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const Vec3 w = 0.5 * Vec3(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // sinθ·axis
  const double sin_angle = w.norm();
  const double angle = std::atan2(sin_angle, cos_angle);
  if (angle < 1e-4) {
    // θ/sinθ = 1 + θ²/6 + O(θ⁴)
    return (1.0 + angle * angle / 6.0) * w;
  }
  if (angle < 0.75 * std::numbers::pi) return (angle / sin_angle) * w;
  // Towards π the skew part vanishes; the axis comes from the symmetric part,
  // R + Rᵀ = 2 cosθ I + 2 (1 - cosθ) a aᵀ, taking the best-conditioned column.
  const Mat3 B = 0.5 * (R + R.transpose()) - cos_angle * Mat3::Identity();
  Eigen::Index j;
  B.diagonal().maxCoeff(&j);
  Vec3 axis = B.col(j) / std::sqrt(B(j, j));
  if (axis.dot(w) < 0.0) axis = -axis;  // sign fixed by the (small) skew part
  return angle * axis.normalized();
}

Mat3 left_jacobian_so3(const Vec3& theta) {
  const auto k = rodrigues_coefficients_squared(theta.squaredNorm());
  const Mat3 X = hat(theta);
  return Mat3::Identity() + k.b * X + k.c * X * X;
}

Mat3 left_jacobian_inverse_so3(const Vec3& theta) {
  const double t = theta.norm();
  const Mat3 X = hat(theta);
  double d;  // (1/θ²)(1 - (θ/2) cot(θ/2))
  if (t < 1e-4) {
    d = 1.0 / 12.0 + t * t / 720.0;
  } else {
    d = (1.0 - 0.5 * t * std::cos(0.5 * t) / std::sin(0.5 * t)) / (t * t);
  }
  return Mat3::Identity() - 0.5 * X + d * X * X;
}

double rotation_angle_between(const Mat3& R_a, const Mat3& R_b) {
  return log_so3(R_a.transpose() * R_b).norm();
}

double orthogonality_error(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).norm();
}

// X ← X (I - E/2), E = XᵀX - I, written out in the operations of Eigen's
//   E = X.transpose() * X - Mat3::Identity();  if (E.norm() < 1e-15) break;
//   X = X * (Mat3::Identity() - 0.5 * E);
// in their order, so the numbers are that form's to the last bit (test_so3): its 3×3
// temporaries went through memory as single numbers and came back as 16-byte packets,
// and such a load waits for the stores instead of being forwarded from them. The rk4
// step takes this for every vehicle.
Mat3 reorthonormalize(const Mat3& R) {
  Mat3 X = R;
  double* x = X.data();  // column by column
  for (int k = 0; k < 8; ++k) {
    double e[9];  // E, column by column
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const double* ci = x + 3 * i;
        const double* cj = x + 3 * j;
        const double d = ci[0] * cj[0] + ci[1] * cj[1] + ci[2] * cj[2];  // (XᵀX)_ij
        e[i + 3 * j] = d - (i == j ? 1.0 : 0.0);
      }
    // Eigen's sum of the nine squares: entries 0–7 as four packets of two summed in
    // halves, their two lanes, then entry 8.
    double sq[9];
    for (int m = 0; m < 9; ++m) sq[m] = e[m] * e[m];
    const double norm2 =
        ((sq[0] + sq[2]) + (sq[4] + sq[6])) + ((sq[1] + sq[3]) + (sq[5] + sq[7])) + sq[8];
    if (std::sqrt(norm2) < 1e-15) break;
    double a[9];  // I - E/2
    for (int m = 0; m < 9; ++m) a[m] = (m % 4 == 0 ? 1.0 : 0.0) - 0.5 * e[m];
    double y[9];  // X A: rows 0 and 1 summed in order, row 2 in halves, as Eigen's product
    for (int j = 0; j < 3; ++j) {
      const double* aj = a + 3 * j;
      for (int i = 0; i < 2; ++i) y[i + 3 * j] = x[i] * aj[0] + x[i + 3] * aj[1] + x[i + 6] * aj[2];
      y[2 + 3 * j] = x[2] * aj[0] + (x[5] * aj[1] + x[8] * aj[2]);
    }
    std::copy(y, y + 9, x);
  }
  return X;
}

}  // namespace multilift

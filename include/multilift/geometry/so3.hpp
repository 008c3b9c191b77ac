#pragma once
// Lie-group helpers on SO(3), S² and SE(3): hat/vee, exponentials, logarithm and the
// trivialised Jacobians that Lie-group integrators need. No physics here.
#include <cmath>

#include "multilift/geometry/types.hpp"

namespace multilift {

// hat(x) y = x × y.
inline Mat3 hat(const Vec3& x) {
  Mat3 X;
  X << 0.0, -x.z(), x.y(), x.z(), 0.0, -x.x(), -x.y(), x.x(), 0.0;
  return X;
}

// Inverse of hat. Reads only the entries below the diagonal, so pass a skew matrix.
inline Vec3 vee(const Mat3& X) {
  return Vec3(X(2, 1), X(0, 2), X(1, 0));
}

// Coefficients of Rodrigues' formula exp(θ̂) = I + a θ̂ + b θ̂², with a = sin|θ|/|θ| and
// b = (1 - cos|θ|)/|θ|², and c = (|θ| - sin|θ|)/|θ|³ for the left Jacobian, each to
// full precision for every angle (series where the closed forms cancel).
struct RodriguesCoefficients {
  double a, b, c;
};

// Taylor series through θ⁸ in t2 = |θ|², for |θ| < 1e-2: the first omitted terms are below
// 1e-27. The closed forms lose digits to cancellation here, (θ - sin θ)/θ³ worst of all.
// Products by the constants' reciprocals, not divisions: the integrators call this for
// every vehicle and stage. T is double, or a vector of doubles whose lanes each take the
// same operations (the factors' lanes, src/model/factors/lanes.hpp).
template <class T>
struct RodriguesCoefficientsOf {
  T a, b, c;
};
template <class T>
inline RodriguesCoefficientsOf<T> rodrigues_series_of(T t2) {
  constexpr double i6 = 1.0 / 6.0, i20 = 1.0 / 20.0, i42 = 1.0 / 42.0, i72 = 1.0 / 72.0,
                   i24 = 1.0 / 24.0, i30 = 1.0 / 30.0, i56 = 1.0 / 56.0, i90 = 1.0 / 90.0,
                   i120 = 1.0 / 120.0, i110 = 1.0 / 110.0;
  return {1.0 - t2 * i6 * (1.0 - t2 * i20 * (1.0 - t2 * i42 * (1.0 - t2 * i72))),
          0.5 - t2 * i24 * (1.0 - t2 * i30 * (1.0 - t2 * i56 * (1.0 - t2 * i90))),
          i6 - t2 * i120 * (1.0 - t2 * i42 * (1.0 - t2 * i72 * (1.0 - t2 * i110)))};
}
inline RodriguesCoefficients rodrigues_series(double t2) {
  const auto k = rodrigues_series_of(t2);
  return {k.a, k.b, k.c};
}
// Below this |θ|² the series is taken.
constexpr double rodrigues_series_bound = 1e-4;

// Inline, like exp_so3 below: the integrators call them for every vehicle and stage.
inline RodriguesCoefficients rodrigues_coefficients(double theta) {
  const double t2 = theta * theta;
  if (theta < 1e-2) return rodrigues_series(t2);
  const double s_half = std::sin(0.5 * theta), c_half = std::cos(0.5 * theta);
  const double s = 2.0 * s_half * c_half;
  // 1 - cos θ = 2 sin²(θ/2) has no cancellation.
  return {s / theta, 2.0 * s_half * s_half / t2, (theta - s) / (t2 * theta)};
}

// The same from t2 = |θ|²: below the series' bound no square root is taken.
inline RodriguesCoefficients rodrigues_coefficients_squared(double t2) {
  if (t2 < rodrigues_series_bound) return rodrigues_series(t2);
  return rodrigues_coefficients(std::sqrt(t2));
}

// exp: so(3) → SO(3).
inline Mat3 exp_so3(const Vec3& theta) {
  const double t2 = theta.squaredNorm();
  const auto k = rodrigues_coefficients_squared(t2);
  // θ̂² = θθᵀ - |θ|² I saves the 3×3 product of the textbook form.
  Mat3 E = k.b * theta * theta.transpose();
  E.diagonal().array() += 1.0 - k.b * t2;
  const Vec3 s = k.a * theta;
  E(0, 1) -= s.z();
  E(1, 0) += s.z();
  E(0, 2) += s.y();
  E(2, 0) -= s.y();
  E(1, 2) -= s.x();
  E(2, 1) += s.x();
  return E;
}

// Rotates v by exp(θ̂) without forming the matrix.
Vec3 rotate_exp(const Vec3& theta, const Vec3& v);

// log: SO(3) → so(3), principal branch, |θ| ≤ π. Accurate near 0 and near π.
Vec3 log_so3(const Mat3& R);

// Left Jacobian J_l(θ) = Σ θ̂ᵏ/(k+1)!: d/dt exp(θ̂(t)) = (J_l(θ) θ̇)^ exp(θ̂).
Mat3 left_jacobian_so3(const Vec3& theta);
// Its inverse, closed form.
Mat3 left_jacobian_inverse_so3(const Vec3& theta);

// Attitude error angle in radians between two rotations: |log(R_aᵀ R_b)|.
double rotation_angle_between(const Mat3& R_a, const Mat3& R_b);

// Distance of a 3×3 matrix from SO(3) as ‖RᵀR - I‖ (Frobenius).
double orthogonality_error(const Mat3& R);

// Nearest rotation in the Frobenius sense for a matrix already close to SO(3)
// (Björck–Bowie iteration toward the orthogonal polar factor).
Mat3 reorthonormalize(const Mat3& R);

}  // namespace multilift

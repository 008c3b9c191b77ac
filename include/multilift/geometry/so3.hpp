#pragma once
// Lie-group helpers on SO(3), S² and SE(3): hat/vee, exponentials, logarithm and the
// trivialised Jacobians that Lie-group integrators need. No physics here.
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
RodriguesCoefficients rodrigues_coefficients(double theta);

// exp: so(3) → SO(3).
Mat3 exp_so3(const Vec3& theta);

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

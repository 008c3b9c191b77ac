// SO(3)/S² helpers: group axioms, edge cases (angle 0, tiny angles, angles near π) and
// the Jacobians against central differences, in the spirit of manif's test macros.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cstring>
#include <numbers>
#include <random>

#include "multilift/geometry/so3.hpp"

using namespace multilift;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double eps = 2.220446049250313e-16;  // double's machine epsilon

std::vector<Vec3> sample_rotation_vectors() {
  std::vector<Vec3> v{Vec3::Zero(),
                      Vec3(1e-12, 0, 0),
                      Vec3(3e-9, -2e-9, 1e-9),
                      Vec3(1e-5, 2e-5, -1e-5),
                      Vec3(0.009, 0.003, -0.002),
                      Vec3(0.011, 0, 0),
                      Vec3(0.3, -0.2, 0.5),
                      Vec3(0, 0, pi / 2),
                      Vec3(2.0, 1.0, 0.5).normalized() * 2.9,
                      Vec3(1, 1, 1).normalized() * (pi - 1e-6),
                      Vec3(0, 1, 0) * (pi - 1e-10),
                      Vec3(-1, 2, 0.5).normalized() * (pi - 1e-3)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const double az = U(rng), ay = U(rng), ax = U(rng);  // in GCC's order of arguments
    Vec3 a(ax, ay, az);
    v.push_back(a.normalized() * (pi * 0.5 * (U(rng) + 1.0) * 0.999));
  }
  return v;
}

}  // namespace

TEST(So3, HatIsCrossProductAndVeeInvertsIt) {
  const Vec3 x(0.3, -1.2, 2.5), y(-0.7, 0.4, 1.1);
  EXPECT_LT((hat(x) * y - x.cross(y)).norm(), 1e-15);
  EXPECT_EQ(vee(hat(x)), x);
  EXPECT_LT((hat(x) + hat(x).transpose()).norm(), 0.0 + 1e-300);  // skew
}

TEST(So3, ExpIsARotation) {
  for (const Vec3& th : sample_rotation_vectors()) {
    const Mat3 R = exp_so3(th);
    // Rodrigues' formula is orthogonal to rounding: allow 20 ulps for the 27 products.
    EXPECT_LT(orthogonality_error(R), 20 * eps) << th.transpose();
    EXPECT_NEAR(R.determinant(), 1.0, 20 * eps);
    EXPECT_LT((R * th - th).norm(), 1e-15 * (1.0 + th.norm()));  // axis is fixed
  }
}

TEST(So3, RodriguesCoefficientsMatchLongSeriesAcrossTheSwitch) {
  // Reference: the Taylor series to θ²⁰ in long double, exact to far below double
  // precision for θ ≤ 0.05. Below the switch at 1e-2 the short series must match to
  // rounding; above it the closed forms do for a and b, while c = (θ - sin θ)/θ³ loses
  // ε/θ² to cancellation (it only ever multiplies a term of size θ², so that is harmless).
  for (double t : {0.0, 1e-8, 1e-3, 5e-3, 0.0099999, 0.0100001, 0.02, 0.05}) {
    const auto k = rodrigues_coefficients(t);
    long double a = 0, b = 0, c = 0, term = 1;  // term = (-θ²)^j
    long double f = 1;                          // (2j+1)!
    for (int j = 0; j < 10; ++j) {
      a += term / f;                  // Σ (-θ²)^j/(2j+1)!
      b += term / (f * (2 * j + 2));  // Σ (-θ²)^j/(2j+2)!
      c += term / (f * (2 * j + 2) * (2 * j + 3));
      term *= -static_cast<long double>(t) * t;
      f *= (2 * j + 2) * (2 * j + 3);
    }
    EXPECT_NEAR(k.a, static_cast<double>(a), 2 * eps) << t;
    EXPECT_NEAR(k.b, static_cast<double>(b), 2 * eps) << t;
    EXPECT_NEAR(k.c, static_cast<double>(c), t < 1e-2 ? 2 * eps : 4 * eps / (t * t)) << t;
  }
}

TEST(So3, LogInvertsExpIncludingZeroTinyAndNearPi) {
  for (const Vec3& th : sample_rotation_vectors()) {
    const Vec3 back = log_so3(exp_so3(th));
    // Near π the axis is conditioned like 1/sqrt(1 - cos θ)·ε relative: 1e-10 from π
    // still leaves ~1e-8 absolute accuracy in the axis direction times θ.
    const double tol = (pi - th.norm() < 1e-8) ? 1e-6 : 1e-13 * (1.0 + th.norm());
    EXPECT_LT((back - th).norm(), tol) << th.transpose();
  }
}

TEST(So3, ExpOfLogIsIdentityOnRotations) {
  for (const Vec3& th : sample_rotation_vectors()) {
    const Mat3 R = exp_so3(th);
    EXPECT_LT((exp_so3(log_so3(R)) - R).norm(), 1e-13);
  }
  // Exactly π about e1: either sign of the axis is correct.
  const Mat3 R = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Vec3 th = log_so3(R);
  EXPECT_NEAR(th.norm(), pi, 1e-15);
  EXPECT_LT((exp_so3(th) - R).norm(), 1e-15);
}

TEST(So3, RotateExpMatchesMatrixExp) {
  const Vec3 v(0.2, -0.5, 0.9);
  for (const Vec3& th : sample_rotation_vectors())
    EXPECT_LT((rotate_exp(th, v) - exp_so3(th) * v).norm(), 1e-15);
}

TEST(So3, CompositionWithInverseAndAngleBetween) {
  const Mat3 A = exp_so3(Vec3(0.3, 0.1, -0.4)), B = exp_so3(Vec3(-1.0, 0.5, 0.2));
  EXPECT_LT((A.transpose() * A - Mat3::Identity()).norm(), 1e-15);
  const Vec3 d = log_so3(A.transpose() * B);
  EXPECT_LT((A * exp_so3(d) - B).norm(), 1e-14);
  EXPECT_NEAR(rotation_angle_between(A, B), d.norm(), 1e-15);
  EXPECT_NEAR(rotation_angle_between(A, A), 0.0, 1e-15);
}

TEST(So3, LeftJacobianAgainstCentralDifferences) {
  // d/ds exp(θ + s δ) |_{s=0} = (J_l(θ) δ)^ exp(θ). Fourth-order central differences
  // with step 1e-3 leave an error of order 1e-12·|third derivative|.
  const double s = 1e-3;
  for (const Vec3& th : sample_rotation_vectors()) {
    if (th.norm() > 3.0) continue;  // J_l is singular at 2π, fine up to π; keep margin for log
    const Mat3 J = left_jacobian_so3(th);
    for (int j = 0; j < 3; ++j) {
      const Vec3 d = Vec3::Unit(j);
      const Mat3 D = (-exp_so3(th + 2 * s * d) + 8.0 * exp_so3(th + s * d) -
                      8.0 * exp_so3(th - s * d) + exp_so3(th - 2 * s * d)) /
                     (12.0 * s);
      const Vec3 numeric = vee(D * exp_so3(th).transpose());
      EXPECT_LT((numeric - J * d).norm(), 1e-10) << th.transpose();
    }
  }
}

TEST(So3, LeftJacobianInverse) {
  for (const Vec3& th : sample_rotation_vectors()) {
    if (th.norm() > 3.0) continue;
    EXPECT_LT((left_jacobian_inverse_so3(th) * left_jacobian_so3(th) - Mat3::Identity()).norm(),
              1e-13);
  }
}

TEST(So3, ReorthonormalizeFindsThePolarFactor) {
  const Mat3 R = exp_so3(Vec3(0.4, -0.3, 1.2));
  Mat3 P = R;
  P(0, 1) += 1e-6;
  P(2, 2) -= 2e-6;
  const Mat3 Q = reorthonormalize(P);
  EXPECT_LT(orthogonality_error(Q), 1e-15);
  // The polar factor of R(I + S) with S small is R to first order in the skew part of S.
  EXPECT_LT((Q - R).norm(), 3e-6);
  EXPECT_LT((reorthonormalize(R) - R).norm(), 1e-15);
}

TEST(So3, ReorthonormalizeRoundsAsItsEigenForm) {
  // reorthonormalize() writes the Björck–Bowie iteration out in scalars; its numbers must
  // be those of the Eigen expressions it stands for, to the last bit, so that rk4's
  // trajectories stay what they were.
  const auto eigen_form = [](const Mat3& R) {
    Mat3 X = R;
    for (int k = 0; k < 8; ++k) {
      const Mat3 E = X.transpose() * X - Mat3::Identity();
      if (E.norm() < 1e-15) break;
      X = X * (Mat3::Identity() - 0.5 * E);
    }
    return X;
  };
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const double off : {1e-3, 1e-8, 1e-13, 0.0})
    for (int draw = 0; draw < 2000; ++draw) {
      Eigen::Quaterniond q(U(rng), U(rng), U(rng), U(rng));
      q.normalize();
      Mat3 P = q.toRotationMatrix();
      for (int k = 0; k < 9; ++k) P(k) += off * U(rng);
      const Mat3 expected = eigen_form(P), got = reorthonormalize(P);
      EXPECT_EQ(std::memcmp(expected.data(), got.data(), sizeof expected), 0)
          << "off by " << off << ", draw " << draw;
    }
}

#include "multilift/model/rotors.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace multilift {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("rotors: " + what);
}

// The largest s in [0, 1] with lo <= base_k + s step_k <= hi for every k, given that
// base itself is within [lo, hi].
double largest_fraction(const Vec4& base, const Vec4& step, double lo, double hi) {
  double s = 1.0;
  for (int k = 0; k < 4; ++k) {
    if (step[k] > 0.0) s = std::min(s, (hi - base[k]) / step[k]);
    if (step[k] < 0.0) s = std::min(s, (lo - base[k]) / step[k]);
  }
  return std::clamp(s, 0.0, 1.0);
}

}  // namespace

Rotors::Rotors(const RotorParameters& p) : p_(p) {
  require(std::isfinite(p.arm_length) && p.arm_length > 0.0, "arm_length must be positive");
  require(std::isfinite(p.torque_coefficient) && p.torque_coefficient >= 0.0,
          "torque_coefficient must be >= 0");
  require(std::isfinite(p.thrust_min) && std::isfinite(p.thrust_max) && p.thrust_min >= 0.0 &&
              p.thrust_min < p.thrust_max,
          "need 0 <= thrust_min < thrust_max");
  require(std::isfinite(p.time_constant) && p.time_constant >= 0.0, "time_constant must be >= 0");
  const double first = p.layout == RotorParameters::Layout::x ? 45.0 : 0.0;
  for (int k = 0; k < 4; ++k) {
    const double alpha = (first + 90.0 * k) * std::numbers::pi / 180.0;
    const double spin = k % 2 == 0 ? 1.0 : -1.0;
    A_(0, k) = 1.0;
    A_(1, k) = -p.arm_length * std::sin(alpha);
    A_(2, k) = p.arm_length * std::cos(alpha);
    A_(3, k) = spin * p.torque_coefficient;
  }
  // With c_τ = 0 the yaw row vanishes and A is singular: then yaw cannot be commanded,
  // and the mixer ignores M_z (the pseudo-inverse of the first three rows).
  if (p.torque_coefficient > 0.0) {
    A_inv_ = A_.inverse();
  } else {
    Mat4 B = A_;
    B(3, 0) = B(3, 2) = 1.0;
    B(3, 1) = B(3, 3) = -1.0;
    A_inv_ = B.inverse();
    A_inv_.col(3).setZero();
  }
  for (int corner = 0; corner < 16; ++corner) {
    Vec4 T;
    for (int k = 0; k < 4; ++k) T[k] = (corner >> k) & 1 ? p.thrust_max : p.thrust_min;
    largest_moment_ = std::max(largest_moment_, (A_.bottomRows<3>() * T).norm());
  }
}

double Rotors::largest_moment_at(double f) const {
  const double each = f / 4.0, lo = p_.thrust_min, hi = p_.thrust_max;
  const double d = std::min(hi - each, each - lo);
  return d > 0.0 ? largest_moment_ * d / (0.5 * (hi - lo)) : 0.0;
}

Mix Rotors::mix(double f, const Vec3& M) const {
  const double lo = p_.thrust_min, hi = p_.thrust_max;
  Mix m;
  const Vec4 exact = A_inv_ * Vec4(f, M.x(), M.y(), M.z());
  if ((exact.array() >= lo).all() && (exact.array() <= hi).all()) {
    m.T = exact;
    m.saturated = (exact.array() == lo).any() || (exact.array() == hi).any();
  } else {
    m.saturated = true;
    // The collective thrust spreads evenly, f/4 on each rotor, in both layouts.
    const Vec4 roll_pitch = A_inv_.col(1) * M.x() + A_inv_.col(2) * M.y();
    const Vec4 yaw = A_inv_.col(3) * M.z();
    const double low = roll_pitch.minCoeff(), high = roll_pitch.maxCoeff();
    Vec4 kept;
    if (high - low <= hi - lo) {
      // Roll and pitch whole, the thrust per rotor moved as little as it must.
      const double each = std::clamp(f / 4.0, lo - low, hi - high);
      kept = roll_pitch + Vec4::Constant(each);
    } else {
      // Not even that: the thrust clamped to the range, and roll and pitch scaled down
      // by the largest factor that fits around it.
      const Vec4 base = Vec4::Constant(std::clamp(f / 4.0, lo, hi));
      kept = base + largest_fraction(base, roll_pitch, lo, hi) * roll_pitch;
    }
    const double y = largest_fraction(kept, yaw, lo, hi);
    m.T = (kept + y * yaw).cwiseMax(lo).cwiseMin(hi);
  }
  unmix(m.T, m.f, m.M);
  return m;
}

void Rotors::unmix(const Vec4& T, double& f, Vec3& M) const {
  const Vec4 w = A_ * T;
  f = w[0];
  M = Vec3(w[1], w[2], w[3]);
}

}  // namespace multilift

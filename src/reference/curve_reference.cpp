// Circles, figure-eights and helices reached from rest (docs/references.md).
#include <cmath>
#include <stdexcept>

#include "multilift/reference/trajectories.hpp"
#include "polynomial.hpp"

namespace multilift {

namespace {

constexpr int N = Reference::max_order;

// ∫₀^τ s: the rest-to-rest law's coefficients divided by k + 1, one degree up.
constexpr double ramp_integral[15] = {0,           0,           0,           0,
                                      0,           0,           0,           0,
                                      1716. / 8,   -9009. / 9,  20020. / 10, -24024. / 11,
                                      16380. / 12, -6006. / 13, 924. / 14};

// Taylor coefficients to derivatives: f^(k) = k! c[k].
void to_derivatives(double* c, int order) {
  double f = 1.0;
  for (int k = 1; k <= order; ++k) c[k] *= (f *= k);
}

}  // namespace

void sin_cos_series(const double* phi, int order, double* s, double* c) {
  s[0] = std::sin(phi[0]);
  c[0] = std::cos(phi[0]);
  for (int k = 1; k <= order; ++k) {
    double sk = 0.0, ck = 0.0;
    for (int j = 1; j <= k; ++j) {
      sk += j * phi[j] * c[k - j];
      ck -= j * phi[j] * s[k - j];
    }
    s[k] = sk / k;
    c[k] = ck / k;
  }
}

CurveReference::CurveReference(Shape shape, const Vec3& start, const Vec3& normal, double size,
                               double angular_rate, double ramp, double climb_rate)
    : shape_(shape),
      start_(start),
      n_(normal.normalized()),
      size_(size),
      omega_(angular_rate),
      ramp_(ramp),
      climb_(climb_rate) {
  if (!(ramp > 0.0)) throw std::invalid_argument("ramp must be positive");
  const Vec3 axis = std::abs(n_.x()) > 0.9 ? Vec3::UnitY() : Vec3::UnitX();
  u_ = (axis - axis.dot(n_) * n_).normalized();
  v_ = n_.cross(u_);
}

// φ = ω ramp P(t/ramp) for 0 <= t < ramp, P = ∫ s (P(1) = 1/2); ω (t - ramp/2) after.
void CurveReference::phase(double t, int order, double* phi) const {
  for (int k = 0; k <= order; ++k) phi[k] = 0.0;
  if (t <= 0.0) return;
  if (t >= ramp_) {
    phi[0] = omega_ * (t - 0.5 * ramp_);
    if (order >= 1) phi[1] = omega_;
    return;
  }
  // P(τ) = τ - 1/2 + P(1 - τ) beyond 1/2, where the expanded form would cancel.
  const double tau = t / ramp_;
  const bool mirrored = tau > 0.5;
  detail::polynomial_derivatives(ramp_integral, 15, mirrored ? 1.0 - tau : tau, order, phi);
  if (mirrored) {
    for (int k = 1; k <= order; k += 2) phi[k] = -phi[k];
    phi[0] += tau - 0.5;
    if (order >= 1) phi[1] += 1.0;
  }
  double scale = omega_ * ramp_;
  for (int k = 0; k <= order; ++k) {
    phi[k] *= scale;
    scale /= ramp_;
  }
}

void CurveReference::evaluate(double t, int order, Vec3* d) const {
  // Taylor coefficients of φ at t, of sin/cos of φ (and of 2φ for the figure-eight).
  double phi[N + 1] = {}, phi_c[N + 1] = {}, phi2_c[N + 1] = {};
  phase(t, order, phi);
  double f = 1.0;
  for (int k = 0; k <= order; ++k) {
    if (k > 0) f *= k;
    phi_c[k] = phi[k] / f;
    phi2_c[k] = 2.0 * phi_c[k];
  }
  double s[N + 1] = {}, c[N + 1] = {}, s2[N + 1] = {}, c2[N + 1] = {};
  sin_cos_series(phi_c, order, s, c);
  to_derivatives(s, order);
  to_derivatives(c, order);
  switch (shape_) {
    case Shape::circle:
    case Shape::helix:
      for (int k = 0; k <= order; ++k) d[k] = size_ * (c[k] * u_ + s[k] * v_);
      d[0] += start_ - size_ * u_;
      if (shape_ == Shape::helix && omega_ != 0.0)
        for (int k = 0; k <= order; ++k) d[k] -= (climb_ * phi[k] / omega_) * n_;
      break;
    case Shape::lemniscate:
      sin_cos_series(phi2_c, order, s2, c2);
      to_derivatives(s2, order);
      for (int k = 0; k <= order; ++k) d[k] = size_ * (s[k] * u_ + 0.5 * s2[k] * v_);
      d[0] += start_;
      break;
  }
}

}  // namespace multilift

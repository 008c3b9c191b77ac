// Dryden turbulence (MIL-F-8785C; docs/model.md §9): the exact discretisation of the
// forming filters and the Catmull–Rom interpolation between grid points.
//
// The second-order filter H(s) = σ √T (1 + √3 T s) / (1 + T s)² is realised as a cascade
// of two equal lags in time units of T, the Jordan form
//
//   A = (1/T) [−1 0; 1 −1],   B = [√(2/T); 0],   C = σ [√(3/2), (1 − √3)/√2],
//
// for which the input stage x₁ has unit stationary variance and C is dimensionless, so the
// state stays of order one for any L and V. Its stationary covariance (A P + P Aᵀ + B Bᵀ
// = 0) is P = [1 ½; ½ ½], with chol(P) = [1 0; ½ ½]. With a = Δ/T,
//
//   e^{AΔ} = e^{−a} [1 0; a 1],
//   Q_d = [f₀(2a)  f₁(2a)/2; f₁(2a)/2  f₂(2a)/2],   f_n(x) = 1 − e^{−x} Σ_{i≤n} xⁱ/i!,
//
// (equivalently Q_d = P − e^{AΔ} P e^{AᵀΔ}), with f_n summed as its tail series for small
// x, where the closed form would cancel.
//
// Random streams (multilift/sim/random.hpp), under DrydenParameters::seed: the step from
// grid point j to j + 1 draws normal j of stream 0 for u, and normals 2j, 2j + 1 of
// streams 1 and 2 for v and w; the stationary initial state at j = 0 (t = −Δ, one point
// before the first one returned) draws from streams 3, 4 and 5 (normal 0 for u, normals 0
// and 1 for v and w).
#include "dryden.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "multilift/sim/random.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

namespace {

constexpr double kFoot = 0.3048;    // m
constexpr double kKnot = 0.514444;  // m/s
constexpr double kMinAltitudeFt = 10.0;
constexpr double kMaxAltitudeFt = 1000.0;
// Grid points held: about 10 s at Δ = 0.01 s, so that a rejected step or a look back of
// a few seconds is served from the ring instead of regenerating from t = 0.
constexpr std::size_t kRingSize = 1024;
// Grid indices are kept exactly representable as doubles.
constexpr double kMaxIndex = 0x1.0p52;

// f_n(x) = 1 − e^{−x} Σ_{i≤n} xⁱ/i! = e^{−x} Σ_{i>n} xⁱ/i!, for x >= 0.
double exp_tail(int n, double x) {
  if (x >= 1.0) {
    double term = 1.0, partial = 1.0;
    for (int i = 1; i <= n; ++i) partial += (term *= x / i);
    return 1.0 - std::exp(-x) * partial;
  }
  // Terms fall by at least 1/i; 30 of them leave a relative remainder below 1e-30.
  double term = 1.0;
  for (int i = 1; i <= n; ++i) term *= x / i;
  double sum = 0.0;
  for (int i = n + 1; i <= n + 30; ++i) sum += (term *= x / i);
  return std::exp(-x) * sum;
}

void require_positive(double v, const char* what) {
  if (!std::isfinite(v) || !(v > 0.0))
    throw std::invalid_argument(std::string("Dryden turbulence: ") + what +
                                " must be positive and finite, got " + number_text(v));
}

}  // namespace

void dryden_low_altitude(TurbulenceIntensity intensity, double altitude, Vec3& sigma,
                         Vec3& scale_length) {
  if (!std::isfinite(altitude) || altitude < 0.0)
    throw std::invalid_argument(
        "Dryden low-altitude model: the altitude must be finite and "
        "non-negative, got " +
        number_text(altitude) + " m");
  if (altitude > kMaxAltitudeFt * kFoot)
    throw std::invalid_argument(
        "Dryden low-altitude model (MIL-F-8785C): applies below 304.8 m (1000 ft), got " +
        number_text(altitude) + " m");
  double w20_knots = 15.0;
  switch (intensity) {
    case TurbulenceIntensity::light:
      w20_knots = 15.0;
      break;
    case TurbulenceIntensity::moderate:
      w20_knots = 30.0;
      break;
    case TurbulenceIntensity::severe:
      w20_knots = 45.0;
      break;
  }
  const double h = std::max(altitude / kFoot, kMinAltitudeFt);
  const double r = 0.177 + 0.000823 * h;
  const double sigma_w = 0.1 * w20_knots * kKnot;
  const double sigma_uv = sigma_w / std::pow(r, 0.4);
  const double L_uv = h / std::pow(r, 1.2) * kFoot;
  sigma = Vec3(sigma_uv, sigma_uv, sigma_w);
  scale_length = Vec3(L_uv, L_uv, h * kFoot);
}

DrydenTurbulence::DrydenTurbulence(const DrydenParameters& p) : p_(p) {
  static const char* const sigma_names[] = {"sigma_u", "sigma_v", "sigma_w"};
  static const char* const length_names[] = {"L_u", "L_v", "L_w"};
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(p.sigma[c]) || p.sigma[c] < 0.0)
      throw std::invalid_argument(std::string("Dryden turbulence: ") + sigma_names[c] +
                                  " must be finite and non-negative, got " +
                                  number_text(p.sigma[c]));
    require_positive(p.scale_length[c], length_names[c]);
  }
  require_positive(p.airspeed, "the airspeed V");
  require_positive(p.grid_step, "the grid step");

  const double au = p.airspeed * p.grid_step / p.scale_length[0];
  u_decay_ = std::exp(-au);
  // 1 − e^{−2a} by expm1: for a small step it is ~2a and would cancel.
  u_gain_ = p.sigma[0] * std::sqrt(-std::expm1(-2.0 * au));

  const auto second_order = [&](int c) {
    const double a = p.airspeed * p.grid_step / p.scale_length[c];
    const double q11 = -std::expm1(-2.0 * a);
    const double q12 = 0.5 * exp_tail(1, 2.0 * a);
    const double q22 = 0.5 * exp_tail(2, 2.0 * a);
    SecondOrder f;
    f.decay = std::exp(-a);
    f.coupling = a * f.decay;
    f.l11 = std::sqrt(q11);
    f.l21 = q12 / f.l11;
    // Q_d is positive definite (det ≈ a⁴/3 for a small step); rounding must not make the
    // Schur complement negative.
    f.l22 = std::sqrt(std::max(q22 - f.l21 * f.l21, 0.0));
    f.c1 = p.sigma[c] * std::sqrt(1.5);
    f.c2 = p.sigma[c] * (1.0 - std::sqrt(3.0)) / std::sqrt(2.0);
    return f;
  };
  v_ = second_order(1);
  w_ = second_order(2);

  ring_.assign(kRingSize, Vec3::Zero());
  restart();
}

void DrydenTurbulence::restart() {
  const std::uint64_t s = p_.seed;
  xu_ = p_.sigma[0] * normal_draw(s, 3, 0);
  // x = chol(P) n with chol(P) = [1 0; ½ ½].
  const double v0 = normal_draw(s, 4, 0), v1 = normal_draw(s, 4, 1);
  const double w0 = normal_draw(s, 5, 0), w1 = normal_draw(s, 5, 1);
  xv_[0] = v0;
  xv_[1] = 0.5 * (v0 + v1);
  xw_[0] = w0;
  xw_[1] = 0.5 * (w0 + w1);
  newest_ = 0;
  ring_[0] = Vec3(xu_, v_.c1 * xv_[0] + v_.c2 * xv_[1], w_.c1 * xw_[0] + w_.c2 * xw_[1]);
}

void DrydenTurbulence::advance() {
  const std::uint64_t s = p_.seed, j = newest_;
  xu_ = u_decay_ * xu_ + u_gain_ * normal_draw(s, 0, j);
  const auto step = [&](const SecondOrder& f, double* x, std::uint64_t stream) {
    const double n1 = normal_draw(s, stream, 2 * j), n2 = normal_draw(s, stream, 2 * j + 1);
    const double x1 = f.decay * x[0] + f.l11 * n1;
    const double x2 = f.coupling * x[0] + f.decay * x[1] + f.l21 * n1 + f.l22 * n2;
    x[0] = x1;
    x[1] = x2;
    return f.c1 * x1 + f.c2 * x2;
  };
  const double v = step(v_, xv_, 1);
  const double w = step(w_, xw_, 2);
  ++newest_;
  ring_[newest_ & (kRingSize - 1)] = Vec3(xu_, v, w);
}

void DrydenTurbulence::ensure(std::uint64_t lo, std::uint64_t hi) {
  const std::uint64_t oldest = newest_ + 1 >= kRingSize ? newest_ + 1 - kRingSize : 0;
  // Older than the ring holds: the Markov recursion can only be replayed from the start.
  if (lo < oldest) restart();
  while (newest_ < hi) advance();
}

Vec3 DrydenTurbulence::at(double t) {
  if (!std::isfinite(t) || t < 0.0)
    throw std::invalid_argument(
        "Dryden turbulence: the time must be finite and non-negative, "
        "got " +
        number_text(t));
  const double dt = p_.grid_step;
  const double s = t / dt;
  if (!(s < kMaxIndex))
    throw std::invalid_argument("Dryden turbulence: t = " + number_text(t) +
                                " s is beyond 2^52 grid steps");
  // The interval k with kΔ <= t < (k + 1)Δ, with kΔ evaluated as a caller would, so that
  // t = kΔ lands exactly on the knot whatever the rounding of t / Δ.
  auto k = static_cast<std::uint64_t>(s);
  while (static_cast<double>(k + 1) * dt <= t) ++k;
  while (k > 0 && static_cast<double>(k) * dt > t) --k;
  const double t0 = static_cast<double>(k) * dt;
  const std::uint64_t j = k + 1;  // grid point k in the ring's numbering
  if (t == t0) {
    ensure(j, j);
    return held(j);
  }
  ensure(j - 1, j + 2);
  const double f = std::min((t - t0) / dt, 1.0);
  const Vec3& xm = held(j - 1);
  const Vec3& x0 = held(j);
  const Vec3& x1 = held(j + 1);
  const Vec3& x2 = held(j + 2);
  // Cubic Hermite on [x0, x1] with tangents (times Δ) (x1 − xm)/2 and (x2 − x0)/2.
  const double f2 = f * f, f3 = f2 * f;
  const double h00 = 2.0 * f3 - 3.0 * f2 + 1.0;
  const double h10 = f3 - 2.0 * f2 + f;
  const double h01 = -2.0 * f3 + 3.0 * f2;
  const double h11 = f3 - f2;
  return h00 * x0 + h01 * x1 + (0.5 * h10) * (x1 - xm) + (0.5 * h11) * (x2 - x0);
}

Vec3 DrydenTurbulence::grid_value(std::size_t k) {
  if (!(static_cast<double>(k) < kMaxIndex))
    throw std::invalid_argument("Dryden turbulence: grid point " + std::to_string(k) +
                                " is beyond 2^52");
  const std::uint64_t j = static_cast<std::uint64_t>(k) + 1;
  ensure(j, j);
  return held(j);
}

void DrydenTurbulence::reset() {
  restart();
}

double DrydenTurbulence::psd_u(double sigma, double L, double V, double omega) {
  const double x = L * omega / V;
  return sigma * sigma * (2.0 * L / (std::numbers::pi * V)) / (1.0 + x * x);
}

double DrydenTurbulence::psd_vw(double sigma, double L, double V, double omega) {
  const double x2 = (L * omega / V) * (L * omega / V);
  return sigma * sigma * (L / (std::numbers::pi * V)) * (1.0 + 3.0 * x2) /
         ((1.0 + x2) * (1.0 + x2));
}

}  // namespace multilift

// Waypoints joined by the spline that minimises ∫ |y_d⁽ⁿ⁾|² dt (docs/references.md,
// "waypoints"): n = 4, minimum snap (Mellinger & Kumar, ICRA 2011), or n = 7.
//
// The minimiser under interpolation constraints is a polynomial of degree 2n - 1 between
// knots (the Euler-Lagrange equation y⁽²ⁿ⁾ = 0). At a knot where only the position is
// fixed, the optimality conditions are continuity of derivatives 1..2n-2; where the
// velocity is fixed too (n = 7 only), of 2..2n-3 (the (2n-2)th may jump). At the ends, at
// rest: derivatives 1..n-1 zero. That is n + 2n (m - 1) + n = 2n m equations for the 2n m
// coefficients of m segments, one sparse linear system for the three axes at once,
// solved with Eigen's SparseLU: the unconstrained closed form of Richter, Bry & Roy
// (ISRR 2013), written as the optimality conditions rather than through their
// derivative-to-coefficient mapping. For n = 4 that is degree 7, C⁶ at the interior
// knots, derivatives 1..3 zero at the ends (4..6 are free there: flown as it is, they
// would jump from the rest before t_0 and to the rest after t_m, hence the time law
// below); for n = 7 degree 13, C¹² at the knots and
// C⁶ at the ends. Each segment's polynomial is in u = 2 (t - t_j)/T_j - 1 on [-1, 1],
// where monomials are far better conditioned than on [0, 1].
//
// Minimum snap is then flown on a time law, y_d(t) = p(σ(t)) (docs/references.md, (W3)):
// σ(t) = t but in the first and last legs, where σ' falls to 0 at t_0 and t_m. With
// p' = p'' = p''' = 0 there, that alone makes y_d's derivatives 1..6 zero at both ends
// (Faà di Bruno, (W4)), so y_d is C⁶ at t_0 and t_m as at every other instant.
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "multilift/reference/trajectories.hpp"
#include "multilift/spec/format.hpp"
#include "polynomial.hpp"

namespace multilift {

namespace {

// k!/(k-d)!, the factor of s^(k-d) in the d-th derivative of s^k.
double falling(int k, int d) {
  double f = 1.0;
  for (int j = k - d + 1; j <= k; ++j) f *= j;
  return f;
}

// g(x) = x (1 - (1-x)⁷) on [0, 1] and its derivatives 1..6, d[k] = g^(k)(x), from
// x and u = 1 - x each computed from t (so that both keep their relative accuracy near
// their zero): g(0) = 0, g'(0) = 0; g(1) = 1, g'(1) = 1, g^(k)(1) = 0 for k = 2..6, the
// identity's values, so that σ joins it C⁶; g'(x) = x (Σ_{i<7} u^i + 7 u⁶) > 0 on (0, 1],
// largest at x = 1/4, 1.178 (docs/references.md, (W3)).
void ramp(double x, double u, double* d) {
  double sum = 1.0, power = 1.0;  // Σ_{i=0}^{6} u^i, u⁶
  for (int i = 1; i <= 6; ++i) sum += (power *= u);
  d[0] = x * x * sum;  // x (1 - u⁷) = x · x Σ u^i, without the cancellation of 1 - u⁷
  d[1] = x * (sum + 7.0 * power);
  // g^(k) = (-1)^k 7!/(8-k)! u^(7-k) (k u - (8-k) x), k >= 2: Leibniz on -x u⁷.
  double f = 7.0, sign = 1.0;  // 7!/(8-k)!, (-1)^k
  for (int k = 2; k <= 6; ++k) {
    double uk = 1.0;
    for (int i = 0; i < 7 - k; ++i) uk *= u;
    d[k] = sign * f * uk * (k * u - (8 - k) * x);
    f *= 8 - k, sign = -sign;
  }
}

}  // namespace

WaypointReference::WaypointReference(Minimize minimize, std::vector<Vec3> points,
                                     std::vector<double> times, std::vector<Vec3> velocities)
    : points_(std::move(points)), times_(std::move(times)) {
  // n: the order of the derivative minimised; the spline's degree is 2n - 1.
  const int n = minimize == Minimize::snap ? 4 : 7;
  const int degree = 2 * n - 1, size = degree + 1;
  size_ = size;
  const std::size_t m1 = points_.size();
  if (m1 < 2) throw std::invalid_argument("waypoints need at least two points");
  if (times_.size() != m1) throw std::invalid_argument("waypoints need one time per point");
  for (std::size_t i = 1; i < m1; ++i)
    if (!(times_[i] > times_[i - 1])) throw std::invalid_argument("waypoint times must increase");
  const bool with_velocity = !velocities.empty();
  if (with_velocity && velocities.size() != m1)
    throw std::invalid_argument("waypoints need one velocity per point");
  if (with_velocity && (!velocities.front().isZero(0.0) || !velocities.back().isZero(0.0)))
    throw std::invalid_argument("the first and last velocities must be zero (at rest)");
  // Degree 7 with a velocity fixed leaves only derivatives 2..5 continuous there: the 6th,
  // which the feedforward needs, would jump.
  if (with_velocity && minimize == Minimize::snap)
    throw std::invalid_argument(
        "waypoints: velocities need minimize: order7 (with snap, y_d's "
        "6th derivative would jump where a velocity is fixed)");

  const std::size_t m = m1 - 1;
  if (minimize == Minimize::snap) {
    // (W3): each ramp spans a whole end leg, the longest that keeps every knot's time;
    // σ's k-th derivative scales as ramp^(1-k), so the longest is the gentlest. With one
    // leg, the two ramps meet half way.
    ramp_first_ = m == 1 ? 0.5 * (times_[1] - times_[0]) : times_[1] - times_[0];
    ramp_last_ = m == 1 ? ramp_first_ : times_[m] - times_[m - 1];
  }
  const auto M = static_cast<Eigen::Index>(size * m);
  std::vector<Eigen::Triplet<double>> a;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(M, 3);
  Eigen::Index row = 0;
  auto T = [&](std::size_t j) { return times_[j + 1] - times_[j]; };
  auto col = [&](std::size_t j, int k) { return static_cast<Eigen::Index>(size * j + k); };
  // Row: scale / (D!/(D-d)!) · the d-th t-derivative of segment j at its start
  // (u = -1, s = 0) or end (u = 1, s = 1); with scale ~ T^d, every row's entries are of
  // order one whatever the durations and d. d/dt = (2/T_j) d/du.
  auto derivative = [&](std::size_t j, int d, double s, double scale) {
    const double w = scale * std::pow(2.0 / T(j), d) / falling(degree, d);
    for (int k = d; k <= degree; ++k) {
      const double v = falling(k, d) * (s == 0.0 && (k - d) % 2 == 1 ? -1.0 : 1.0);
      a.emplace_back(row, col(j, k), w * v);
    }
  };
  auto put = [&](const Vec3& rhs) { b.row(row++) = rhs.transpose(); };
  // Start at rest.
  derivative(0, 0, 0.0, 1.0);
  put(points_[0]);
  for (int d = 1; d <= n - 1; ++d) {
    derivative(0, d, 0.0, std::pow(T(0), d));
    put(Vec3::Zero());
  }
  for (std::size_t i = 1; i < m1 - 1; ++i) {
    const std::size_t L = i - 1, R = i;
    const double h = std::min(T(L), T(R));
    derivative(L, 0, 1.0, 1.0);
    put(points_[i]);
    derivative(R, 0, 0.0, 1.0);
    put(points_[i]);
    int first = 1, last = 2 * n - 2;
    if (with_velocity) {
      derivative(L, 1, 1.0, h);
      put(h / falling(degree, 1) * velocities[i]);
      derivative(R, 1, 0.0, h);
      put(h / falling(degree, 1) * velocities[i]);
      first = 2;
      last = 2 * n - 3;
    }
    for (int d = first; d <= last; ++d) {  // left minus right
      const double scale = std::pow(h, d);
      derivative(L, d, 1.0, scale);
      const std::size_t start = a.size();
      derivative(R, d, 0.0, scale);
      for (std::size_t k = start; k < a.size(); ++k)
        a[k] = Eigen::Triplet<double>(a[k].row(), a[k].col(), -a[k].value());
      put(Vec3::Zero());
    }
  }
  derivative(m - 1, 0, 1.0, 1.0);
  put(points_[m]);
  for (int d = 1; d <= n - 1; ++d) {
    derivative(m - 1, d, 1.0, std::pow(T(m - 1), d));
    put(Vec3::Zero());
  }
  if (row != M) throw std::logic_error("waypoints: " + std::to_string(row) + " equations");
  Eigen::SparseMatrix<double> A(M, M);
  A.setFromTriplets(a.begin(), a.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success)
    throw std::invalid_argument(
        "waypoints: the spline's system is singular (points too close in time?)");
  const Eigen::MatrixXd x = lu.solve(b);
  coefficients_.resize(m);
  for (std::size_t j = 0; j < m; ++j)
    for (int k = 0; k < size; ++k) coefficients_[j][k] = x.row(col(j, k)).transpose();
  for (Eigen::Index r = 0; r < x.rows(); ++r)
    if (!x.row(r).allFinite())
      throw std::invalid_argument("waypoints: the spline could not be computed (non-finite)");
}

void WaypointReference::spline(double t, int order, Vec3* d) const {
  if (t <= times_.front() || t >= times_.back()) {
    d[0] = t <= times_.front() ? points_.front() : points_.back();
    for (int k = 1; k <= order; ++k) d[k].setZero();
    return;
  }
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t j = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double Tj = times_[j + 1] - times_[j];
  detail::polynomial_derivatives(coefficients_[j].data(), static_cast<std::size_t>(size_),
                                 2.0 * (t - times_[j]) / Tj - 1.0, order, d);
  double scale = 1.0;
  for (int k = 1; k <= order; ++k) d[k] *= (scale *= 2.0 / Tj);
}

void WaypointReference::time_law(double t, double* d) const {
  const double t0 = times_.front(), tm = times_.back();
  for (int k = 2; k <= 6; ++k) d[k] = 0.0;
  d[0] = t, d[1] = 1.0;
  if (ramp_first_ > 0.0 && t < t0 + ramp_first_) {
    // σ = t_0 + a g((t - t_0)/a): σ^(k) = a^(1-k) g^(k)
    const double a = ramp_first_;
    ramp(std::max(t - t0, 0.0) / a, (t0 + a - t) / a, d);
    d[0] = t0 + a * d[0];
    for (int k = 2; k <= 6; ++k) d[k] /= std::pow(a, k - 1);
  } else if (ramp_last_ > 0.0 && t > tm - ramp_last_) {
    // σ = t_m - b g((t_m - t)/b), mirrored: σ^(k) = (-1)^(k+1) b^(1-k) g^(k)
    const double b = ramp_last_;
    ramp(std::max(tm - t, 0.0) / b, (t - (tm - b)) / b, d);
    d[0] = tm - b * d[0];
    for (int k = 2; k <= 6; ++k) d[k] *= (k % 2 == 0 ? -1.0 : 1.0) / std::pow(b, k - 1);
  }
}

void WaypointReference::evaluate(double t, int order, Vec3* d) const {
  if (t <= times_.front() || t >= times_.back() ||
      (t >= times_.front() + ramp_first_ && t <= times_.back() - ramp_last_)) {
    spline(t, order, d);  // at rest, order7, or the identity of (W3): p itself
    return;
  }
  double s[7];
  time_law(t, s);
  Vec3 p[7];
  spline(s[0], order, p);
  // Faà di Bruno, y^(k) = Σ_j p^(j)(σ) B_{k,j}(σ', σ'', ...), with the partial Bell
  // polynomials B_{k,j} to k = 6 written out (docs/references.md, (W4)).
  const double s1 = s[1], s2 = s[2], s3 = s[3], s4 = s[4], s5 = s[5], s6 = s[6];
  const double q2 = s1 * s1, q3 = q2 * s1, q4 = q3 * s1;
  d[0] = p[0];
  if (order >= 1) d[1] = p[1] * s1;
  if (order >= 2) d[2] = p[1] * s2 + p[2] * q2;
  if (order >= 3) d[3] = p[1] * s3 + p[2] * (3 * s1 * s2) + p[3] * q3;
  if (order >= 4)
    d[4] = p[1] * s4 + p[2] * (4 * s1 * s3 + 3 * s2 * s2) + p[3] * (6 * q2 * s2) + p[4] * q4;
  if (order >= 5)
    d[5] = p[1] * s5 + p[2] * (5 * s1 * s4 + 10 * s2 * s3) +
           p[3] * (10 * q2 * s3 + 15 * s1 * s2 * s2) + p[4] * (10 * q3 * s2) + p[5] * (q4 * s1);
  if (order >= 6)
    d[6] = p[1] * s6 + p[2] * (6 * s1 * s5 + 15 * s2 * s4 + 10 * s3 * s3) +
           p[3] * (15 * q2 * s4 + 60 * s1 * s2 * s3 + 15 * s2 * s2 * s2) +
           p[4] * (20 * q3 * s3 + 45 * q2 * s2 * s2) + p[5] * (15 * q4 * s2) + p[6] * (q4 * q2);
}

WaypointReference::Peak WaypointReference::max_speed() const {
  auto speed = [&](double t) {
    Vec3 d[2];
    evaluate(t, 1, d);
    return d[1].norm();
  };
  Peak best{0.0, times_.front()};
  // A leg's |ẏ_d|² is a polynomial of degree <= 24 in t; in the end legs of minimum snap
  // one of degree 110 (p' of degree 6 in σ of degree 8, times σ'), but no less smooth:
  // p's speed times σ', which rises once from 0 to 1.178 and falls once to 1 (W3).
  constexpr int samples = 64;
  for (std::size_t j = 0; j + 1 < times_.size(); ++j) {
    const double t0 = times_[j], T = times_[j + 1] - t0;
    int top = 0;
    double top_value = -1.0;
    for (int i = 0; i <= samples; ++i) {
      const double v = speed(t0 + T * i / samples);
      if (v > top_value) top_value = v, top = i;
    }
    // Golden-section search between the samples either side of the best, where |ẏ_d| has
    // a single maximum unless two lie within 2/64 of a leg (the search then ends on one
    // of them); the best sample is kept too, so the result is never below it.
    double a = t0 + T * std::max(top - 1, 0) / samples;
    double b = t0 + T * std::min(top + 1, samples) / samples;
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    double c = b - g * (b - a), e = a + g * (b - a), fc = speed(c), fe = speed(e);
    while (b - a > 1e-12 * T) {
      if (fc > fe) {
        b = e, e = c, fe = fc, c = b - g * (b - a), fc = speed(c);
      } else {
        a = c, c = e, fc = fe, e = a + g * (b - a), fe = speed(e);
      }
    }
    for (const auto& [v, t] :
         {std::pair{top_value, t0 + T * top / samples}, std::pair{fc, c}, std::pair{fe, e}})
      if (v > best.value) best = {v, t};
  }
  return best;
}

WaypointReference::Excursion WaypointReference::box_excursion() const {
  Vec3 lo = points_.front(), hi = points_.front();
  for (const Vec3& p : points_) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  Excursion worst{0.0, times_.front(), points_.front()};
  constexpr int samples = 256;
  for (std::size_t j = 0; j + 1 < times_.size(); ++j)
    for (int i = 0; i < samples; ++i) {
      const double t = times_[j] + (times_[j + 1] - times_[j]) * i / samples;
      Vec3 y;
      evaluate(t, 0, &y);
      const double out = ((lo - y).cwiseMax(0.0) + (y - hi).cwiseMax(0.0)).norm();
      if (out > worst.distance) worst = {out, t, y};
    }
  return worst;
}

}  // namespace multilift

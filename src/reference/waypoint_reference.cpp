// Waypoints joined by the spline of degree 13 that minimises ∫ |y_d⁽⁷⁾|² dt
// (docs/references.md, "waypoints").
//
// The minimiser under interpolation constraints is a polynomial of degree 2·7 - 1 = 13
// between knots. At a knot where only the position is fixed, the optimality conditions
// are continuity of derivatives 1..12; where the velocity is fixed too, of 2..11 (the
// 12th may jump). At the ends, at rest: derivatives 1..6 zero. That is 7 + 14 (m - 1) +
// 7 = 14 m equations for the 14 m coefficients of m segments, one sparse linear system
// for the three axes at once. Each segment's polynomial is in u = 2 (t - t_j)/T_j - 1 on
// [-1, 1], where monomials are far better conditioned than on [0, 1].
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

constexpr int degree = 13, size = degree + 1;

// k!/(k-d)!, the factor of s^(k-d) in the d-th derivative of s^k.
double falling(int k, int d) {
  double f = 1.0;
  for (int j = k - d + 1; j <= k; ++j) f *= j;
  return f;
}

}  // namespace

WaypointReference::WaypointReference(std::vector<Vec3> points, std::vector<double> times,
                                     std::vector<Vec3> velocities)
    : points_(std::move(points)), times_(std::move(times)) {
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

  const std::size_t m = m1 - 1;
  const auto M = static_cast<Eigen::Index>(size * m);
  std::vector<Eigen::Triplet<double>> a;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(M, 3);
  Eigen::Index row = 0;
  auto T = [&](std::size_t j) { return times_[j + 1] - times_[j]; };
  auto col = [&](std::size_t j, int k) { return static_cast<Eigen::Index>(size * j + k); };
  // Row: scale / (13!/(13-d)!) · the d-th t-derivative of segment j at its start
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
  for (int d = 1; d <= 6; ++d) {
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
    int first = 1, last = 12;
    if (with_velocity) {
      derivative(L, 1, 1.0, h);
      put(h / falling(degree, 1) * velocities[i]);
      derivative(R, 1, 0.0, h);
      put(h / falling(degree, 1) * velocities[i]);
      first = 2;
      last = 11;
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
  for (int d = 1; d <= 6; ++d) {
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

void WaypointReference::evaluate(double t, int order, Vec3* d) const {
  if (t <= times_.front() || t >= times_.back()) {
    d[0] = t <= times_.front() ? points_.front() : points_.back();
    for (int k = 1; k <= order; ++k) d[k].setZero();
    return;
  }
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t j = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double Tj = times_[j + 1] - times_[j];
  detail::polynomial_derivatives(coefficients_[j].data(), size, 2.0 * (t - times_[j]) / Tj - 1.0,
                                 order, d);
  double scale = 1.0;
  for (int k = 1; k <= order; ++k) d[k] *= (scale *= 2.0 / Tj);
}

}  // namespace multilift

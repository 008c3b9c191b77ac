#include "multilift/model/tautening.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "multilift/model/dynamics.hpp"

namespace multilift {

Eigen::VectorXd solve_impulse_lcp(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                  const std::vector<char>& bilateral, int* pivots) {
  const Eigen::Index m = b.size();
  // The basis: indices whose w is held at 0 (z solved for); the rest have z = 0.
  std::vector<char> basis(bilateral.begin(), bilateral.end());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
  const double tol = 1e-13 * (1.0 + b.cwiseAbs().maxCoeff());
  int count = 0;
  // Murty's least-index rule needs at most 2^m pivots; a P-matrix never cycles.
  const int limit = m < 30 ? 1 << m : 1 << 30;
  for (; count <= limit; ++count) {
    std::vector<Eigen::Index> in;
    for (Eigen::Index j = 0; j < m; ++j)
      if (basis[j]) in.push_back(j);
    z.setZero();
    if (!in.empty()) {
      Eigen::MatrixXd Abb(in.size(), in.size());
      Eigen::VectorXd bb(in.size());
      for (std::size_t r = 0; r < in.size(); ++r) {
        bb(r) = b(in[r]);
        for (std::size_t c = 0; c < in.size(); ++c) Abb(r, c) = A(in[r], in[c]);
      }
      const Eigen::LLT<Eigen::MatrixXd> llt(Abb);
      if (llt.info() != Eigen::Success)
        throw std::runtime_error("the impulse problem of the links is not positive-definite");
      const Eigen::VectorXd zb = llt.solve(bb);
      for (std::size_t r = 0; r < in.size(); ++r) z(in[r]) = zb(r);
    }
    const Eigen::VectorXd w = b - A * z;
    Eigen::Index flip = -1;
    for (Eigen::Index j = 0; j < m && flip < 0; ++j) {
      if (bilateral[j]) continue;
      if (basis[j] ? z(j) < -tol : w(j) > tol) flip = j;
    }
    if (flip < 0) break;
    basis[flip] = !basis[flip];
  }
  if (pivots) *pivots = count;
  for (Eigen::Index j = 0; j < m; ++j)
    if (!bilateral[j]) z(j) = std::max(z(j), 0.0);
  return z;
}

Tautening apply_tautening(const Model& model, State& x, const std::vector<char>& snapping) {
  const std::size_t n = model.n();
  Tautening out;
  out.impulse.assign(n, 0.0);
  out.slack.assign(n, 0);
  // The links of the problem: rigid (bilateral), taut cables and those snapping taut.
  std::vector<std::size_t> links;
  std::vector<char> bilateral;
  std::vector<Vec3> xdot(n);
  for (std::size_t i = 0; i < n; ++i) {
    xdot[i] = vehicle_velocity(model, x, i);
    const bool snaps = i < snapping.size() && snapping[i];
    if (!model.cable(i) || !slack(model, x, i) || snaps) {
      links.push_back(i);
      bilateral.push_back(!model.cable(i));
    }
  }
  const Vec3 ydot = x.y_dot();
  const Eigen::Index m = static_cast<Eigen::Index>(links.size());
  Eigen::MatrixXd A(m, m);
  Eigen::VectorXd b(m);
  for (Eigen::Index r = 0; r < m; ++r) {
    const std::size_t i = links[r];
    const Vec3 q = x.q(i);
    const double rate = q.dot(ydot - xdot[i]);  // ℓ̇⁻: 0 for a taut link
    const bool snaps = i < snapping.size() && snapping[i];
    b(r) = snaps ? (1.0 + model.restitution(i)) * rate : 0.0;
    for (Eigen::Index c = 0; c < m; ++c)
      A(r, c) = q.dot(x.q(links[c])) / model.m_y() + (r == c ? 1.0 / model.m(i) : 0.0);
  }
  const Eigen::VectorXd L = solve_impulse_lcp(A, b, bilateral, &out.pivots);

  Vec3 ydot_plus = ydot;
  for (Eigen::Index r = 0; r < m; ++r) {
    const std::size_t i = links[r];
    out.impulse[i] = L(r);
    ydot_plus -= L(r) / model.m_y() * Vec3(x.q(i));  // Δ(m_y ẏ) = -Σ Λ_j q_j
    xdot[i] += L(r) / model.m(i) * Vec3(x.q(i));     // Δ(m_j ẋ_j) = Λ_j q_j
  }
  // A link leaving slower than this stays at its length; the acceleration-level problem
  // then settles its mode (else two coupled cables can trade ever smaller impulses).
  const double scale = separation_speed;
  x.y_dot() = ydot_plus;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = x.q(i), r_dot = ydot_plus - xdot[i];
    double rate = q.dot(r_dot);
    const bool involved =
        !model.cable(i) || !slack(model, x, i) || (i < snapping.size() && snapping[i]);
    double* c = model.cable(i) ? x.data() + model.cable_x(i) : nullptr;
    if (c && involved) {
      // Taut after the instant unless it separates (w < 0, or a bounce with e > 0).
      out.slack[i] = rate < -scale;
      c[0] = model.l(i);
      c[2] = out.slack[i] ? 1.0 : 0.0;
      if (!out.slack[i]) rate = 0.0;
      c[1] = out.slack[i] ? rate : 0.0;
    } else if (c) {
      out.slack[i] = 1;
      c[1] = rate;
    }
    const double ell = c ? c[0] : model.l(i);
    x.omega(i) = q.cross(r_dot) / ell;  // the velocity across the link
  }
  return out;
}

}  // namespace multilift

#include "multilift/model/link_problems.hpp"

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

void let_go(const Model& m, State& x, std::size_t i) {
  double* c = x.data() + m.link_x(i);
  const Vec3 q = x.q(i);
  Eigen::Map<Vec3>{c} = m.l(i) * q;
  Eigen::Map<Vec3>{c + 3} = m.l(i) * Vec3(x.omega(i)).cross(q);
  x.set_mode(m.link_mode(i), slack_mode);
  x.omega(i).setZero();
}

void take_up(const Model& m, State& x, std::size_t i) {
  const double* c = x.data() + m.link_x(i);
  const Vec3 r = Eigen::Map<const Vec3>(c), r_dot = Eigen::Map<const Vec3>(c + 3);
  const Vec3 q = r.normalized();
  x.q(i) = q;
  x.omega(i) = q.cross(r_dot) / m.l(i);
  x.set_mode(m.link_mode(i), held_mode);
}

Eigen::VectorXd held_tensions(const Model& m, const State& trial, const Inputs& u,
                              const ExternalForces& F, const std::vector<std::size_t>& at,
                              Accelerations& a, double& tolerance) {
  const Eigen::Index k = static_cast<Eigen::Index>(at.size());
  Eigen::VectorXd b(k);
  Eigen::MatrixXd A(k, k);
  forward_dynamics(m, trial, u, F, a);
  for (Eigen::Index r = 0; r < k; ++r) b(r) = a.distance_ddot[at[r]];
  ExternalForces pair = F;
  for (Eigen::Index c = 0; c < k; ++c) {
    const std::size_t j = at[c];
    pair = F;
    const Vec3 q = free_r(m, trial, j).normalized();
    pair.load -= q;  // a unit tension pulls the load toward the vehicle
    pair.vehicles[j] += q;
    // ... at its attachment point: ρ_j × R_0ᵀ(-q) on a rigid body (§15).
    if (m.rigid_body()) pair.load_moment -= m.rho(j).cross(trial.R0().transpose() * q);
    forward_dynamics(m, trial, u, pair, a);
    for (Eigen::Index r = 0; r < k; ++r) A(r, c) = b(r) - a.distance_ddot[at[r]];
  }
  const Eigen::MatrixXd As = 0.5 * (A + A.transpose());  // symmetric up to rounding
  tolerance = 1e-12 * (1.0 + b.cwiseAbs().maxCoeff());
  return solve_impulse_lcp(As, b, std::vector<char>(k, 0));
}

Tautening apply_tautening(const Model& model, State& x, const std::vector<char>& snapping) {
  const std::size_t n = model.n();
  Tautening out;
  out.impulse.assign(n, 0.0);
  out.slack.assign(n, 0);
  auto snaps = [&](std::size_t i) { return i < snapping.size() && snapping[i] != 0; };
  // The links of the problem: bilateral (rigid), unilateral held (taut cables) and those
  // snapping taut, these along their direction r/|r| at the instant; links without
  // contact (elastic) are not in it.
  std::vector<std::size_t> links;
  std::vector<char> bilateral, involved(n);
  std::vector<Vec3> xdot(n), q(n);
  for (std::size_t i = 0; i < n; ++i) {
    xdot[i] = vehicle_velocity(model, x, i);
    const LinkContact contact = model.link(i).contact();
    q[i] = link_free(model, x, i) ? Vec3(free_r(model, x, i).normalized()) : Vec3(x.q(i));
    involved[i] = contact == LinkContact::bilateral ||
                  (contact == LinkContact::unilateral && (!link_free(model, x, i) || snaps(i)));
    if (involved[i]) {
      links.push_back(i);
      bilateral.push_back(contact == LinkContact::bilateral);
    }
  }
  const Vec3 ydot = x.y_dot();
  const bool rigid = model.rigid_body();
  // On a rigid body (§15) a link's impulse Λ_j q_j acts at p_j: its moment about the
  // centre of mass in the body frame is -Λ_j c_j, c_j = ρ̂_j R_0ᵀ q_j, and the rate of
  // p_j along q_j has the part c_j·Ω_0.
  std::vector<Vec3> c(n, Vec3::Zero());
  if (rigid)
    for (std::size_t i = 0; i < n; ++i) c[i] = model.rho(i).cross(x.R0().transpose() * q[i]);
  const Eigen::Index m = static_cast<Eigen::Index>(links.size());
  Eigen::MatrixXd A(m, m);
  Eigen::VectorXd b(m);
  for (Eigen::Index r = 0; r < m; ++r) {
    const std::size_t i = links[r];
    const double rate = q[i].dot(attachment_velocity(model, x, i) - xdot[i]);  // ℓ̇⁻: 0 taut
    b(r) = snaps(i) ? (1.0 + model.link(i).restitution()) * rate : 0.0;
    // A = G M⁻¹ Gᵀ + diag(1/m_j): G's rows are the links' directions on the load, and a
    // point load's inverse mass M⁻¹ is I/m_y; a rigid body's adds c_iᵀ J_0⁻¹ c_j.
    for (Eigen::Index col = 0; col < m; ++col) {
      const std::size_t j = links[col];
      A(r, col) = q[i].dot(q[j]) / model.m_y() + (r == col ? 1.0 / model.m(i) : 0.0);
      if (rigid) A(r, col) += c[i].dot(model.J_0_inv() * c[j]);
    }
  }
  const Eigen::VectorXd L = solve_impulse_lcp(A, b, bilateral, &out.pivots);

  Vec3 ydot_plus = ydot;
  Vec3 H0 = Vec3::Zero();  // the change of J_0 Ω_0
  for (Eigen::Index r = 0; r < m; ++r) {
    const std::size_t i = links[r];
    out.impulse[i] = L(r);
    ydot_plus -= L(r) / model.m_y() * q[i];  // Δ(m_y ẏ) = -Σ Λ_j q_j
    xdot[i] += L(r) / model.m(i) * q[i];     // Δ(m_j ẋ_j) = Λ_j q_j
    H0 -= L(r) * c[i];                       // Δ(J_0 Ω_0) = -Σ Λ_j c_j
  }
  x.y_dot() = ydot_plus;
  if (rigid) x.Omega0() += model.J_0_inv() * H0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r_dot = attachment_velocity(model, x, i) - xdot[i];
    double* c = model.free_flight(i) ? x.data() + model.link_x(i) : nullptr;
    if (c && !involved[i]) {  // free and apart: the vehicle's own velocity is kept
      out.slack[i] = 1;
      Eigen::Map<Vec3>{c + 3} = r_dot;
      continue;
    }
    // Taut after the instant unless it separates faster than separation_speed (w < 0,
    // or a bounce with e > 0); either way at its length l_i along q_i.
    const bool separates = c && q[i].dot(r_dot) < -separation_speed;
    out.slack[i] = separates;
    x.q(i) = q[i];
    if (separates) {
      Eigen::Map<Vec3>{c} = model.l(i) * q[i];
      Eigen::Map<Vec3>{c + 3} = r_dot;
      x.set_mode(model.link_mode(i), slack_mode);
      x.omega(i).setZero();
    } else {
      if (c) x.set_mode(model.link_mode(i), held_mode);
      x.omega(i) = q[i].cross(r_dot) / model.l(i);  // the velocity across the link
    }
  }
  return out;
}

}  // namespace multilift

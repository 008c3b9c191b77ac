#pragma once
// The box the force allocation's tests fly (docs/model.md §19), its controller with or
// without the QP, the allocation's inputs at a state, and checks of the QP's and the
// barrier's optimality conditions: shared by test_allocation.cpp,
// test_barrier_allocation.cpp and test_separation.cpp.
#include <algorithm>
#include <memory>
#include <vector>

#include "../src/control/barrier_allocation.hpp"
#include "../src/control/force_allocation.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift::testing {

// A box (the corners of its 0.8 × 0.5 m top face, 0.1 m above the centre, 0.8 kg) on
// four vehicles of the paper's mass and inertia, links of different lengths; as in
// test_rigid_body_control.cpp. At hover each link carries about 1.96 N upward.
inline Model box() {
  ModelParameters p;
  p.m_y = 0.8;
  p.rigid_body = true;
  p.J_0 = Vec3(0.02, 0.045, 0.058).asDiagonal();
  const double l[4] = {0.9, 1.1, 1.0, 1.2};
  for (std::size_t i = 0; i < 4; ++i) {
    VehicleParameters v;
    v.m = 0.755;
    v.J = Vec3(0.0820, 0.0845, 0.1377).asDiagonal();
    v.l = l[i];
    v.rho = Vec3(i < 2 ? 0.4 : -0.4, i % 3 == 0 ? 0.25 : -0.25, -0.1);
    p.vehicles.push_back(v);
  }
  return Model(p);
}

inline ControllerConfig rigid(bool qp, double tension_min = 0.0, double max_angle = 0.0) {
  ControllerConfig c;
  c.formation = Formation::rigid_body;
  c.b1.assign(4, e1);
  if (qp) {
    c.has_allocation = true;
    c.allocation.method = AllocationMethod::qp;
    c.allocation.tension_min = tension_min;
    c.allocation.max_angle = max_angle;
  }
  return c;
}


inline std::vector<Vec3> attachments(const Model& m) {
  std::vector<Vec3> rho;
  for (std::size_t i = 0; i < m.n(); ++i) rho.push_back(m.rho(i));
  return rho;
}

inline detail::ForceAllocation::Vec6 wrench(const State& x, const ControlOutput& out) {
  detail::ForceAllocation::Vec6 b;
  b << x.R0().transpose() * out.F_d, out.M_d;
  return b;
}

// The largest residual of the optimality conditions (1.2) of docs/qp.md at the last solve
// of `alloc` (solution mu), each relative to the size of its terms: stationarity,
// equalities (softened (19.6): the slack s = b − Cₑ μ with W s = λ), primal and dual
// feasibility, complementarity.
inline double kkt_residual(const detail::ForceAllocation& alloc, const Eigen::VectorXd& mu) {
  const Eigen::VectorXd stat = alloc.g() * mu + alloc.a() -
                               alloc.Ce().transpose() * alloc.lambda() -
                               alloc.Ci().transpose() * alloc.mu();
  const double scale = std::max(1.0, alloc.g() * mu.norm() + alloc.a().norm() +
                                         (alloc.Ce().transpose() * alloc.lambda()).norm() +
                                         (alloc.Ci().transpose() * alloc.mu()).norm());
  const Eigen::VectorXd eq =
      alloc.softened()
          ? Eigen::VectorXd((alloc.lambda() - alloc.weight() * (alloc.be() - alloc.Ce() * mu)) /
                            alloc.weight())
          : Eigen::VectorXd(alloc.Ce() * mu - alloc.be());
  const Eigen::VectorXd s = alloc.Ci() * mu - alloc.bi();
  const double load = std::max(1.0, alloc.be().norm());
  double r = stat.lpNorm<Eigen::Infinity>() / scale;
  r = std::max(r, eq.lpNorm<Eigen::Infinity>() / load);
  r = std::max(r, -s.minCoeff() / load);
  r = std::max(r, -alloc.mu().minCoeff());
  return std::max(r, alloc.mu().cwiseProduct(s).lpNorm<Eigen::Infinity>() / (load * load));
}

// m of strict complementarity at the QP's last solve: the least multiplier of an active
// inequality and the least slack of the others (the orders of the barrier's distance to
// it, (19.15), hold where m is not small).
inline double complementarity_margin(const detail::ForceAllocation& qp) {
  const Eigen::VectorXd slack = qp.Ci() * qp.mu_bar(0) - qp.bi();
  double least = 1e300;
  for (int j = 0; j < qp.inequalities(); ++j) {
    const bool active = std::find(qp.active().begin(), qp.active().end(), j) != qp.active().end();
    least = std::min(least, active ? qp.mu()(j) : slack(j));
  }
  return least;
}

// The barrier's conditions (19.11) at its last solve, for the wrench b at R_0 where the
// law gave `out` (a point load's: b = F_d, R_0 = I): the largest of the stationarity G μ̄ + a − Pᵀλ − Σ_j (τ/(2 r_j)) c_j
// relative to the size of its terms and of P μ̄ − b relative to |b|; the least slack
// r_j = c_j·μ̄_i − b_j of the rows `counted(j)` and how many of all are not above 0; and
// the largest |q_id + R_0 μ̄_i/|μ̄_i|| against the law's q_id.
struct BarrierCheck {
  double residual = 0.0, least_slack = 1e300, q_d = 0.0;
  int outside = 0;
};
template <class Barrier, class Wrench, class Counted>
BarrierCheck barrier_check(const Barrier& alloc, const Wrench& b, const Mat3& R0,
                           const ControlOutput& out, Counted&& counted) {
  BarrierCheck check;
  const Eigen::MatrixXd P = alloc.qp().Ce();
  const Eigen::VectorXd mu_bar = alloc.mu_bar(0);
  Eigen::VectorXd stat = alloc.g() * mu_bar + alloc.a() - P.transpose() * alloc.lambda();
  double scale = 1.0 + alloc.g() * mu_bar.norm() + (P.transpose() * alloc.lambda()).norm();
  for (int j = 0; j < alloc.inequalities(); ++j) {
    const Vec3 pull = alloc.multiplier(j) * alloc.row(j);
    stat.segment<3>(3 * alloc.link(j)) -= pull;
    scale = std::max(scale, 1.0 + pull.norm());
    const double r = alloc.row(j).dot(mu_bar.segment<3>(3 * alloc.link(j))) - alloc.bound(j);
    if (counted(j)) check.least_slack = std::min(check.least_slack, r);
    check.outside += !(r > 0.0);
  }
  check.residual = std::max(stat.lpNorm<Eigen::Infinity>() / scale,
                            (P * mu_bar - b).template lpNorm<Eigen::Infinity>() /
                                std::max(1.0, b.template lpNorm<Eigen::Infinity>()));
  for (std::size_t i = 0; i < out.vehicles.size(); ++i) {
    const Vec3 m = R0 * Vec3(mu_bar.segment<3>(3 * static_cast<Eigen::Index>(i)));
    check.q_d = std::max(check.q_d, (out.vehicles[i].q_d + m.normalized()).norm());
  }
  return check;
}

}  // namespace multilift::testing

#pragma once
// The box the force allocation's tests fly (docs/model.md §19), its controller with or
// without the QP, and the allocation's inputs at a state: shared by test_allocation.cpp
// and test_barrier_allocation.cpp.
#include <algorithm>
#include <memory>
#include <vector>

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

}  // namespace multilift::testing

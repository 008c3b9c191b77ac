// controller.allocation.separation (docs/model.md (19.21), (19.22)): with method qp, the
// desired positions of every two vehicles, each at its attachment point plus its link
// length along its desired link force, stay at least `separation` apart at every update,
// on the point load's formation law and on the rigid body's law (with the QP and with the
// barrier (19.10)), where without the planes they come closer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../src/control/barrier_allocation.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/reference/reference.hpp"
#include "multilift/spec/archive.hpp"
#include "allocation_box.hpp"
#include "paper_team.hpp"
#include "rigid_start.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

AllocationConfig bounded(double separation) {
  AllocationConfig a;
  a.method = AllocationMethod::qp;
  a.tension_min = 0.3;
  a.tension_max = 8.0;
  a.max_angle = 60.0;
  a.separation = separation;
  return a;
}

// The least distance between two vehicles' desired positions, attachment + l_i d_i with
// d_i = −q_id: the load's point y, or x_0 + R_0 ρ_i.
double closest(const Model& model, const State& x, const ControlOutput& out) {
  double least = 1e300;
  const auto at = [&](std::size_t i) {
    const Vec3 a = model.rigid_body() ? Vec3(x.y() + x.R0() * model.rho(i)) : Vec3(x.y());
    return Vec3(a - model.l(i) * out.vehicles[i].q_d);
  };
  for (std::size_t i = 0; i < model.n(); ++i)
    for (std::size_t j = i + 1; j < model.n(); ++j) least = std::min(least, (at(i) - at(j)).norm());
  return least;
}

// The least such distance along a run of `law` from x (rkmk4, 1 ms, every 10th step),
// with the largest number of active inequalities.
double least_along(const Model& model, GeometricController& law, State x, double duration,
                   int& most_active) {
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  const double h = 1e-3;
  ControlOutput out;
  double least = 1e300;
  most_active = 0;
  const int steps = static_cast<int>(duration / h);
  for (int k = 0; k <= steps; ++k) {
    if (k % 10 == 0) {
      law.compute(k * h, x, out);
      least = std::min(least, closest(model, x, out));
      most_active = std::max(most_active, out.alloc_active);
    }
    integ->step(k * h, h, x, closed);
  }
  return least;
}

// ω_id, ω̇_id, Ω_ci, Ω̇_ci of the box's law with separation 0.6 m (the QP, or with
// tau > 0 the barrier) against 4th-order central differences along the law's own closed
// loop (the simplified model, b_1i turning) from the hovering start of
// RigidBodyVehiclesStayApart, at t0 = 0.5, 1.0, … 3 s; Δ = 1e-4 s at h = 5e-5 s as in
// test_allocation.cpp. The largest relative difference over the instants checked: with
// the QP those where as many inequalities are active, and some, at every step of
// t0 ± 5 ms; with the barrier, smooth, every one (`binding` counts those with a bound in
// effect).
double box_feedforward(double tau, int& checked, int& binding) {
  auto reference = std::shared_ptr<const Reference>(std::make_shared<HoverReference>(Vec3::Zero()));
  ControllerConfig c;
  c.formation = Formation::rigid_body;
  c.b1.assign(4, e1);
  c.b1_rate = -0.4;
  c.has_allocation = true;
  c.allocation = bounded(0.6);
  c.allocation.barrier = tau;
  const Model model = box();
  const AllocationFeedforward r =
      allocation_feedforward(model, c, reference, State(model.space_ptr()), 0.5, 6,
                             [&](bool same, int n) { return tau > 0.0 || (same && n > 0); });
  checked = r.checked, binding = r.binding;
  return r.worst;
}

}  // namespace

// The paper's team on its trajectory from its start, with a cone of 60° (which the planes'
// rows need, (19.21)): without planes the vehicles' desired positions come within 0.46 m
// of each other (measured here; 0.53 m between links 1 and 2 in the formation hovering);
// separation 0.6 m keeps every pair at least that far apart at every update, to the
// solver's feasibility (1e-12 relative; bound 1e-9 m), the planes binding.
TEST(Separation, PointLoadVehiclesStayApart) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig without = relative_config(4);
  without.has_allocation = true;
  without.allocation = bounded(0.0);
  ControllerConfig with = without;
  with.allocation.separation = 0.6;
  GeometricController a(model, without, reference), b(model, with, reference);
  int active_a = 0, active_b = 0;
  const double least_a = least_along(model, a, paper_initial_state(4), 6.0, active_a);
  const double least_b = least_along(model, b, paper_initial_state(4), 6.0, active_b);
  std::printf("least distance between desired vehicle positions: %.4f m without planes, "
              "%.6f m with separation 0.6 m (up to %d inequalities active)\n",
              least_a, least_b, active_b);
  EXPECT_LT(least_a, 0.6 - 0.1);  // the planes have something to do
  EXPECT_GE(least_b, 0.6 - 1e-9);
}

// The box of test_allocation.cpp hovering where it starts, level and at rest, its links
// vertical: the vehicles above the short side of its top face are 0.54 m apart (0.5 m
// across, 0.2 m in height). With
// separation 0.6 m the planes of those two pairs bind from the start (each link leans out
// along the short side), and every pair stays at least 0.6 m apart at every update
// (bound 1e-9 m) while the vehicles move out and the load settles. (From the tilted start
// of test_allocation.cpp, separation 0.45 m and the paper's trajectory, the loop
// diverged within 0.4 s, the load turned by 60°: the planes are fixed in the load's frame
// and its bounds in the inertial one, and that start asks for more than both allow.)
TEST(Separation, RigidBodyVehiclesStayApart) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(std::make_shared<HoverReference>(Vec3::Zero()));
  ControllerConfig without;
  without.formation = Formation::rigid_body;
  without.b1.assign(4, e1);
  without.has_allocation = true;
  without.allocation = bounded(0.0);
  ControllerConfig with = without;
  with.allocation.separation = 0.6;
  State x0(model.space_ptr());  // at rest at the origin, level, links vertical
  GeometricController a(model, without, reference), b(model, with, reference);
  int active_a = 0, active_b = 0;
  const double least_a = least_along(model, a, x0, 6.0, active_a);
  const double least_b = least_along(model, b, x0, 6.0, active_b);
  std::printf("least distance between desired vehicle positions: %.4f m without planes, "
              "%.6f m with separation 0.6 m (up to %d inequalities active)\n",
              least_a, least_b, active_b);
  EXPECT_LT(least_a, 0.6 - 0.05);
  EXPECT_GE(active_b, 2);
  EXPECT_GE(least_b, 0.6 - 1e-9);
}

// The rigid body's plane rows move with R_0 through their inertial part (19.21), and the
// KKT sensitivity (19.9) takes their derivatives: the law's feedforward against finite
// differences (box_feedforward) at the instants where the same inequalities (the two
// planes' rows of the short side) are active throughout t0 ± 5 ms; the bound is 1e-6
// relative.
TEST(Separation, RigidBodyFeedforwardMatchesFiniteDifferences) {
  int checked = 0, binding = 0;
  const double worst = box_feedforward(0.0, checked, binding);
  std::printf("%d instants checked, largest relative difference %.2e\n", checked, worst);
  EXPECT_GE(checked, 4);
  EXPECT_LT(worst, 1e-6);
}

// The barrier (19.10) on the planes' rows as well as the bounds, from the hovering start of
// RigidBodyVehiclesStayApart with separation 0.6 m and τ = 1e-2 N²: there the vertical
// links are outside the short side's planes (those links must lean out), so the first
// solve starts from the QP with every bound raised by σ (19.14). At every 10th step of
// 6 s: the conditions (19.11) of the barrier problem with the planes' rows, stationarity
// relative to the size of its terms and P μ̄ = b relative to |b|, within 1e-9 (Newton
// stops at 1e-12, as in test_barrier_allocation.cpp); every slack, the planes' included,
// above 0 (strictly inside), so that every pair of desired positions is more than 0.6 m
// apart; the law's q_id that of this solution (1e-12); and the planes bind in effect
// (within √(τ/2) of their bound, alloc_active) at some updates.
TEST(Separation, RigidBodyBarrierKeepsThePlanesStrictly) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(std::make_shared<HoverReference>(Vec3::Zero()));
  ControllerConfig c;
  c.formation = Formation::rigid_body;
  c.b1.assign(4, e1);
  c.has_allocation = true;
  c.allocation = bounded(0.6);
  c.allocation.barrier = 1e-2;
  std::vector<double> l(4);
  for (std::size_t i = 0; i < 4; ++i) l[i] = model.l(i);
  const std::vector<Vec3> rho = attachments(model);
  const auto planes = detail::separation_rows(rho, rho, l, c.allocation);
  ASSERT_FALSE(planes.empty());
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x(model.space_ptr());
  const double h = 1e-3;
  ControlOutput out;
  int updates = 0, binding = 0;
  double worst = 0.0, least_slack = 1e300, least_distance = 1e300;
  for (int k = 0; k <= 6000; ++k) {
    if (k % 10 == 0) {
      law.compute(k * h, x, out);
      detail::BarrierAllocation alloc(rho, c.allocation, {}, planes);
      const detail::ForceAllocation::Vec6 b = wrench(x, out);
      alloc.solve(x.R0(), b);
      if (k == 0) {  // the start: vertical link forces, of any size, outside some plane's row
        int outside = 0;
        for (int j = 0; j < alloc.inequalities(); ++j)
          outside += alloc.qp().plane(j) && alloc.row(j).dot(-e3) <= 0.0 && alloc.bound(j) >= 0.0;
        EXPECT_GT(outside, 0);
      }
      const BarrierCheck check =
          barrier_check(alloc, b, x.R0(), out, [&](int j) { return alloc.qp().plane(j); });
      least_slack = std::min(least_slack, check.least_slack);
      worst = std::max(worst, check.residual);
      EXPECT_EQ(check.outside, 0) << k;
      EXPECT_LT(check.q_d, 1e-12) << k;
      least_distance = std::min(least_distance, closest(model, x, out));
      binding += out.alloc_active > 0;
      ++updates;
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("%d updates, %d with a bound in effect; largest residual %.2e, least slack of a "
              "plane's row %.3e, least distance between desired positions %.6f m\n",
              updates, binding, worst, least_slack, least_distance);
  EXPECT_GT(binding, updates / 10);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(least_distance, 0.6);
}

// The barrier's feedforward with the planes (box_feedforward) at every instant t0 = 0.5,
// 1.0, … 3 s: the barrier's solution is smooth, so none is left out for an active set
// that changes. The bound is 1e-6 relative, as with the QP.
TEST(Separation, RigidBodyBarrierFeedforwardMatchesFiniteDifferences) {
  int checked = 0, binding = 0;
  const double worst = box_feedforward(1e-2, checked, binding);
  std::printf("%d instants checked (%d with a bound in effect), largest relative difference "
              "%.2e\n", checked, binding, worst);
  EXPECT_EQ(checked, 6);
  EXPECT_GE(binding, 3);
  EXPECT_LT(worst, 1e-6);
}

// The point load's planes come from the formation hovering, so a turning heading is
// refused (the scenario's checks refuse separation without max_angle or method qp).
TEST(Separation, RefusesWhatItCannotKeep) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig turning = relative_config(4);
  turning.has_allocation = true;
  turning.allocation = bounded(0.6);
  turning.s_d_rate = 0.2;
  try {
    GeometricController law(model, turning, reference);
    ADD_FAILURE() << "accepted";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "allocation.separation") << e.what();
  }
}

// A separation no link direction can keep (n·d_i ≤ 1 for a unit d_i, (19.21)) is refused
// when the law is made, naming the key. Before, 10 m failed at the first solve, and 1e200
// overflowed the planes' rows, which the QP then dropped: the run flew as if without
// separation. So are more than 32 vehicles with separation: n(n − 1) plane rows, which
// at n = 200 took gigabytes to set up before the first step.
TEST(Separation, RefusesASeparationNoLinkReachesAndTeamsBeyondTheDenseQp) {
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const auto refusal = [&](std::size_t n, double separation) {
    ControllerConfig c = relative_config(n);
    c.has_allocation = true;
    c.allocation = bounded(separation);
    try {
      GeometricController law(paper_model(n), c, reference);
    } catch (const SpecError& e) {
      EXPECT_EQ(e.key(), "controller.allocation.separation") << e.what();
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal(4, 0.6), "");  // PointLoadVehiclesStayApart's
  for (const double r : {10.0, 1e200})
    EXPECT_NE(refusal(4, r).find(" m apart: on either side of the plane between them"),
              std::string::npos)
        << r;
  EXPECT_NE(refusal(36, 0.01).find("with 36 vehicles that is 1260 rows"), std::string::npos);
}

// The desired attitude of a rigid-body load, R_0d(t) = Rz(ψ(t)) R (docs/model.md §16,
// (16.8)): the yaw spline of waypoints and the law's jets of R_0d's columns against
// finite differences, the tracking of a yaw along waypoints with and without the ψ̈ term
// of (16.3), and a fixed tilted attitude held.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../src/control/formation_law.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "scenario_run.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

// Three points 3 s apart with yaws 0, 1.2, 0.4 rad, minimum snap or order7.
WaypointsSpec yawing(WaypointsSpec::Minimize minimize) {
  WaypointsSpec w;
  w.points = {Vec3(0, 0, 0), Vec3(1, 0.5, -0.3), Vec3(2, 0, 0)};
  w.times = {0.0, 3.0, 6.0};
  w.yaw = {0.0, 1.2, 0.4};
  w.minimize = minimize;
  w.attitude.given = true;
  w.attitude.R = exp_so3(Vec3(0.2, -0.1, 0.3));
  return w;
}

// 4th-order central difference of f at t, step Δ (evaluated into a value: an Eigen
// expression would refer to the temporaries f returned).
template <class F>
auto central(const F& f, double t, double delta) {
  const decltype(f(t)) d =
      (f(t - 2 * delta) - 8.0 * f(t - delta) + 8.0 * f(t + delta) - f(t + 2 * delta)) /
      (12.0 * delta);
  return d;
}

// Times inside every leg (the knots, where the time law and the legs join, C⁶ only,
// are kept 0.1 s away, far beyond the stencil's 2Δ).
const double samples[] = {0.4, 1.3, 2.2, 2.9, 3.1, 4.0, 5.2, 5.8};

}  // namespace

// ψ^(k+1) against a 4th-order central difference of ψ^(k), k = 0..5, Δ = 5e-4 s:
// rounding ~1e-16 |ψ^(k)|/Δ ≈ 2e-13 |ψ^(k)|; truncation Δ⁴ ψ^(k+5)/30 ≈ 2e-15 ψ^(k+5),
// which is what remains, largest for ψ^(6) in the end legs of minimum snap, where
// ψ = p(σ(t)) through the time law has high derivatives (1.4e-8 relative as run; order7's
// legs are plain polynomials, 3e-11). Bound 1e-7 relative to max(1, |ψ^(k+1)|). Also:
// ψ(t_j) = ψ_j, and at rest to order 6 before t_0 and after t_m.
TEST(LoadAttitude, YawSplineDerivativesMatchFiniteDifferences) {
  for (const auto minimize : {WaypointsSpec::Minimize::snap, WaypointsSpec::Minimize::order7}) {
    const WaypointsSpec w = yawing(minimize);
    const LoadAttitude a = w.load_attitude();
    ASSERT_FALSE(a.linear());
    const double delta = 5e-4;
    double worst = 0.0;
    for (double t : samples) {
      double psi[Reference::max_order + 1];
      a.yaw(t, Reference::max_order, psi);
      for (int k = 0; k < Reference::max_order; ++k) {
        const auto f = [&](double s) {
          double d[Reference::max_order + 1];
          a.yaw(s, Reference::max_order, d);
          return d[k];
        };
        const double fd = central(f, t, delta);
        const double err = std::abs(fd - psi[k + 1]) / std::max(1.0, std::abs(psi[k + 1]));
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-7) << "t " << t << " order " << k + 1;
      }
    }
    std::printf("%s: largest relative error of psi' .. psi^(6) %.1e\n",
                minimize == WaypointsSpec::Minimize::snap ? "snap" : "order7", worst);
    for (std::size_t j = 0; j < w.times.size(); ++j) {
      double psi[Reference::max_order + 1];
      a.yaw(w.times[j], Reference::max_order, psi);
      EXPECT_NEAR(psi[0], w.yaw[j], 1e-12) << j;
    }
    for (double t : {-1.0, 0.0, 6.0, 9.0}) {  // at rest at both ends, to order 6
      double psi[Reference::max_order + 1];
      a.yaw(t, Reference::max_order, psi);
      for (int k = 1; k <= Reference::max_order; ++k) EXPECT_EQ(psi[k], 0.0) << t << " " << k;
    }
    // The yaw moves: the comparison above means something.
    double psi[3];
    a.yaw(1.3, 2, psi);
    EXPECT_GT(std::abs(psi[1]), 0.1);
    EXPECT_GT(std::abs(psi[2]), 0.1);
  }
}

// The law's jets of R_0d e_j (load_attitude_jets, rigid_body_law.cpp): the value is
// Rz(ψ) R e_j (LoadAttitude::at, by Eigen's rotation), the first derivative the
// difference of that, each next derivative the difference of the one before (Δ = 5e-4
// s and bound 1e-7 as above; 6e-11 as run, the columns' derivatives reaching only the
// 5th); ψ̇ and ψ̈ are ψ's, and Ṙ_0d = ψ̇ ê3 R_0d (16.8). For the spline, and for heading
// (ψ = 0.7 t, the closed form of turning_about_e3).
TEST(LoadAttitude, JetsOfTheDesiredAttitudeMatchFiniteDifferences) {
  using namespace multilift::detail;
  const LoadAttitude spline = yawing(WaypointsSpec::Minimize::snap).load_attitude();
  const LoadAttitude heading(exp_so3(Vec3(0.2, -0.1, 0.3)), 0.7);
  for (const LoadAttitude* a : {&spline, &heading}) {
    const auto jets = [&](double t, JVec (&Rd)[3], Jet& w, Jet& w_dot) {
      load_attitude_jets(*a, t, Rd, w, w_dot);
    };
    const double delta = 5e-4;
    double worst = 0.0;
    for (double t : samples) {
      JVec Rd[3];
      Jet w, w_dot;
      jets(t, Rd, w, w_dot);
      const Mat3 R0d = a->at(t);
      double psi[Reference::max_order + 1];
      a->yaw(t, Reference::max_order, psi);
      for (int j = 0; j < 3; ++j) {
        EXPECT_LT((Rd[j].value() - R0d.col(j)).norm(), 1e-14);
        for (int k = 0; k < Jet::N; ++k) {
          const auto f = [&](double s) {
            if (k == 0) return Vec3(a->at(s).col(j));
            JVec r[3];
            Jet p, q;
            jets(s, r, p, q);
            return r[j].derivative(k);
          };
          const Vec3 exact = Rd[j].derivative(k + 1);
          const double err = (central(f, t, delta) - exact).norm() / std::max(1.0, exact.norm());
          worst = std::max(worst, err);
          EXPECT_LT(err, 1e-7) << "t " << t << " column " << j << " order " << k + 1;
        }
      }
      // Ṙ_0d = ψ̇ ê3 R_0d: R_0d Ω_0d = ψ̇ e3.
      Mat3 R_dot;
      for (int j = 0; j < 3; ++j) R_dot.col(j) = Rd[j].derivative(1);
      EXPECT_LT((R_dot - w.value() * hat(e3) * R0d).norm(), 1e-12);
      for (int k = 0; k < Jet::N; ++k) EXPECT_NEAR(w.derivative(k), psi[k + 1], 1e-12) << k;
      for (int k = 0; k < Jet::N - 1; ++k) EXPECT_NEAR(w_dot.derivative(k), psi[k + 2], 1e-12);
    }
    std::printf("%s: largest relative error of the columns' derivatives 1..5 %.1e\n",
                a->linear() ? "heading" : "spline", worst);
  }
}

namespace {

// The shipped triangle on rods (rigid-triangle-n3), started at rest on its reference
// (level, at the origin, the links vertical), flying three waypoints 3 s apart while
// its desired yaw goes 0 → 1.2 → 0.4 rad about a base attitude R.
std::vector<std::string> yawing_triangle() {
  return {"payload.position=[0, 0, 0]",
          "payload.attitude=[[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
          "payload.body_rate=[0, 0, 0]",
          "vehicles.1.link_direction=[0, 0, 1]",
          "vehicles.2.link_direction=[0, 0, 1]",
          "vehicles.3.link_direction=[0, 0, 1]",
          "reference={type: waypoints, points: [[0, 0, 0], [1, 0.5, -0.3], [2, 0, 0]], "
          "times: [0, 3, 6], yaw: [0, 1.2, 0.4]}",
          "duration=20"};
}

}  // namespace

// From rest on the reference, the exact feedforward keeps the load on R_0d(t) during
// the yaw (its error is the integrator's and rounding: 2e-13 rad as run) and after the
// last waypoint R_0 = Rz(0.4) to 1e-8 (1.5e-13 as run at 20 s). Dropping the ψ̈ term of
// (16.3) alone leaves the yaw's angular acceleration to the feedback, a lag of order
// J_zz ψ̈ / k_R0 ≈ 0.018 · 0.5 / 0.1 ≈ 0.1 rad at the largest ψ̈ (0.17 as run): the
// exact law must do better by a factor 1000 at least (it does by 1e12).
TEST(LoadAttitude, AYawAlongWaypointsIsTrackedWithTheYawAccelerationTerm) {
  const Scenario s = load_scenario_file(scenario_path("rigid-triangle-n3"), yawing_triangle());
  const ScenarioRun exact = run_scenario(s);
  ASSERT_TRUE(exact.outcome.ok) << exact.outcome.error;
  Scenario without = s;
  std::get<RigidBodySpec>(without.controller).config.yaw_acceleration = false;
  const ScenarioRun dropped = run_scenario(without);
  ASSERT_TRUE(dropped.outcome.ok) << dropped.outcome.error;
  double during_exact = 0.0, during_dropped = 0.0;  // largest |e_R0| while the yaw moves
  for (std::size_t k = 0; k < exact.rows.size(); ++k)
    if (exact.t(k) <= 6.0) {
      during_exact = std::max(during_exact, exact.vec(k, "eR0").norm());
      during_dropped = std::max(during_dropped, dropped.vec(k, "eR0").norm());
    }
  const std::size_t last = exact.rows.size() - 1;
  std::printf("largest |e_R0| over 0..6 s: %.2e with the psi'' term, %.2e without; at 20 s "
              "%.2e, |e_x| %.2e\n",
              during_exact, during_dropped, exact.vec(last, "eR0").norm(), exact.at(last, "e_y"));
  EXPECT_GT(during_dropped, 1e-3);  // the term matters
  EXPECT_LT(during_exact, 1e-3 * during_dropped);
  EXPECT_LT(exact.vec(last, "eR0").norm(), 1e-8);
  EXPECT_LT(exact.vec(last, "eW0").norm(), 1e-8);
  EXPECT_LT(exact.at(last, "e_y"), 1e-8);
  // R_0 itself is Rz(0.4), the last yaw (about R = I).
  const Vec3 R0_row0(exact.at(last, "R0_11"), exact.at(last, "R0_12"), exact.at(last, "R0_13"));
  EXPECT_LT((R0_row0 - Vec3(std::cos(0.4), -std::sin(0.4), 0.0)).norm(), 1e-8);
}

// A fixed tilted attitude R (0.45 rad about a tilted axis) from the shipped triangle's
// tilted, offset start: the load settles on R itself, to 1e-8 by 25 s (the decay of
// TheShippedTriangleSettles, 1e-12 as run).
TEST(LoadAttitude, AFixedAttitudeIsReachedFromATiltedStart) {
  const Mat3 R = exp_so3(Vec3(0.2, -0.1, 0.4));
  char rows[400];
  std::snprintf(rows, sizeof rows,
                "[[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]]", R(0, 0),
                R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  const ScenarioRun r = run_scenario(
      "rigid-triangle-n3",
      {"reference={type: hover, point: [0, 0, 0], attitude: {type: fixed, R: " + std::string(rows) +
           "}}",
       "duration=25"});
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const std::size_t last = r.rows.size() - 1;
  Mat3 R0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      R0(i, j) = r.at(last, "R0_" + std::to_string(i + 1) + std::to_string(j + 1));
  std::printf("|R_0 - R| at 25 s: %.2e, |e_R0| at the start %.2f\n", (R0 - R).norm(),
              r.vec(0, "eR0").norm());
  EXPECT_GT(r.vec(0, "eR0").norm(), 0.1);  // it starts far from R
  EXPECT_LT((R0 - R).norm(), 1e-8);
  EXPECT_LT(r.vec(last, "eW0").norm(), 1e-8);
}

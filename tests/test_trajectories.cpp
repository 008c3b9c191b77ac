// The references users fly (transfer, waypoints, circle, lemniscate, helix): the
// rest-to-rest law's closed form, every derivative the rate of the one below, continuity
// of derivatives 0..6 at every knot, rest at the ends, the waypoint spline's optimality
// conditions, and the curves' geometry (docs/references.md).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "multilift/control/controllers.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "multilift/reference/trajectories.hpp"
#include "scenario_run.hpp"

using namespace multilift;

namespace {

struct Case {
  const char* name;
  std::unique_ptr<Reference> r;
  std::vector<double> knots;  // where y_d is only C⁶ (its 7th derivative may jump)
  double end;                 // the last instant worth sampling
};

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back(
      {"transfer",
       std::make_unique<TransferReference>(Vec3(1, 0, 0), Vec3(5, 0, -1), 0.5, 4.0, true, 1.0),
       {0.5, 4.5, 5.5, 9.5},
       11.0});
  const std::vector<Vec3> points{Vec3(1, 0, 0), Vec3(3, 0, -1), Vec3(3, 2, -1), Vec3(0, 1, 0)};
  const std::vector<double> times{0.0, 2.0, 3.5, 6.0};
  c.push_back({"waypoints", std::make_unique<WaypointReference>(points, times), times, 7.0});
  c.push_back({"waypoints with velocities",
               std::make_unique<WaypointReference>(
                   points, times,
                   std::vector<Vec3>{Vec3::Zero(), Vec3(0.5, 0.5, 0), Vec3(0, 1, 0), Vec3::Zero()}),
               times, 7.0});
  using S = CurveReference::Shape;
  c.push_back(
      {"circle",
       std::make_unique<CurveReference>(S::circle, Vec3(1, 0, 0), Vec3::UnitZ(), 1.0, 1.5, 2.0),
       {0.0, 2.0},
       8.0});
  c.push_back({"lemniscate",
               std::make_unique<CurveReference>(S::lemniscate, Vec3(0, 0, -1), Vec3(0, 1, 1), 1.5,
                                                1.0, 2.5),
               {0.0, 2.5},
               8.0});
  c.push_back({"helix",
               std::make_unique<CurveReference>(S::helix, Vec3(0, 0, 0), Vec3::UnitZ(), 0.8, -1.2,
                                                1.5, 0.3),
               {0.0, 1.5},
               8.0});
  return c;
}

bool near_knot(double t, const std::vector<double>& knots, double gap) {
  for (double k : knots)
    if (std::abs(t - k) < gap) return true;
  return false;
}

}  // namespace

TEST(RestToRest, IsTheIntegralOfTheBeta77Density) {
  // s'(τ) = τ⁶ (1-τ)⁶ / B(7, 7) = 12012 τ⁶ (1-τ)⁶, s(0) = 0, s(1) = 1: an exact law.
  double d[7];
  for (double tau = 0.0; tau <= 1.0; tau += 1.0 / 64) {
    rest_to_rest(tau, 6, d);
    const double expected = 12012.0 * std::pow(tau, 6) * std::pow(1 - tau, 6);
    EXPECT_NEAR(d[1], expected, 1e-12 * 2.93) << tau;  // 2.93 = s'(1/2), the largest
    double mirror[7];
    rest_to_rest(1.0 - tau, 0, mirror);
    EXPECT_NEAR(d[0] + mirror[0], 1.0, 1e-15) << tau;
  }
  for (double tau : {0.0, 1.0}) {
    rest_to_rest(tau, 6, d);
    EXPECT_EQ(d[0], tau);
    for (int k = 1; k <= 6; ++k) EXPECT_EQ(d[k], 0.0) << k;
  }
  // Just off the ends the 6th derivative is that of the leading term 1716 τ⁷, 1716·7! τ,
  // to 1 % at τ = 1e-4 (the next term, 9009·8!/2 τ², is 0.2 % of it); mirrored at 1.
  rest_to_rest(1e-4, 6, d);
  EXPECT_NEAR(d[6], 1716.0 * 5040.0 * 1e-4, 0.01 * 1716.0 * 5040.0 * 1e-4);
  rest_to_rest(1.0 - 1e-4, 6, d);
  EXPECT_NEAR(d[6], -1716.0 * 5040.0 * 1e-4, 0.01 * 1716.0 * 5040.0 * 1e-4);
}

TEST(Trajectories, EachDerivativeIsTheRateOfTheOneBelow) {
  // 4th-order central differences with Δ = 1e-3 of derivative k - 1 against derivative
  // k, at 400 instants at least 3Δ from a knot (across one, the 7th derivative jumps and
  // the stencil of the 6th would see it). Truncation ~Δ⁴|y⁽ᵏ⁺⁴⁾|/30 and rounding
  // ~ε|y⁽ᵏ⁻¹⁾|/Δ are both below 1e-9 of the largest |y⁽ᵏ⁾| of the curve; the relative
  // tolerance 1e-6 is the issue's.
  const double delta = 1e-3;
  for (const Case& c : cases()) {
    double largest[7] = {};
    for (int i = 0; i <= 2000; ++i) {
      Vec3 d[7];
      c.r->evaluate(c.end * i / 2000.0, 6, d);
      for (int k = 0; k <= 6; ++k) largest[k] = std::max(largest[k], d[k].norm());
    }
    int checked = 0;
    for (int i = 0; i < 400; ++i) {
      const double t = -0.5 + (c.end + 0.5) * (i + 0.5) / 400.0;
      if (near_knot(t, c.knots, 3 * delta)) continue;
      Vec3 at[5][7];
      for (int j = 0; j < 5; ++j) c.r->evaluate(t + (j - 2) * delta, 6, at[j]);
      for (int k = 1; k <= 6; ++k) {
        const Vec3 fd = (at[0][k - 1] - 8.0 * at[1][k - 1] + 8.0 * at[3][k - 1] - at[4][k - 1]) /
                        (12.0 * delta);
        const double scale = std::max(at[2][k].norm(), 1e-3 * largest[k]);
        ASSERT_LT((fd - at[2][k]).norm(), 1e-6 * scale)
            << c.name << ", order " << k << ", t = " << t;
      }
      ++checked;
    }
    EXPECT_GT(checked, 350) << c.name;
  }
}

TEST(Trajectories, DerivativesToOrder6AreContinuousAtEveryKnot) {
  // At t_k ± 1e-12 s: a C⁶ curve's derivative k moves by 2e-12 |y⁽ᵏ⁺¹⁾| across, at
  // most 2e-12·1.2e3 = 2.4e-9 for the 6th here (|y⁽⁷⁾| <= 1.2e3), below 1e-9 of the
  // curve's scale of that derivative; a jump would be of the order of that scale.
  for (const Case& c : cases())
    for (double knot : c.knots) {
      Vec3 left[7], right[7], largest[7];
      c.r->evaluate(knot - 1e-12, 6, left);
      c.r->evaluate(knot + 1e-12, 6, right);
      double scale[7] = {};
      for (int i = 0; i <= 400; ++i) {
        c.r->evaluate(c.end * i / 400.0, 6, largest);
        for (int k = 0; k <= 6; ++k) scale[k] = std::max(scale[k], largest[k].norm());
      }
      for (int k = 0; k <= 6; ++k)
        EXPECT_LT((left[k] - right[k]).norm(), 1e-9 * std::max(scale[k], 1.0))
            << c.name << ", order " << k << ", knot " << knot;
    }
}

TEST(Trajectories, AtRestBeforeTheStartAndAfterTheEnd) {
  for (const Case& c : cases()) {
    if (std::string(c.name).find("waypoints") == std::string::npos &&
        std::string(c.name) != "transfer")
      continue;
    for (double t : {-1.0, 0.0, c.end, c.end + 5.0}) {
      Vec3 d[7];
      c.r->evaluate(t, 6, d);
      for (int k = 1; k <= 6; ++k) EXPECT_EQ(d[k], Vec3::Zero()) << c.name << " " << t;
    }
  }
  // The curves: at rest at t <= 0, at their start.
  for (const Case& c : cases()) {
    Vec3 d[7];
    c.r->evaluate(-0.3, 6, d);
    for (int k = 1; k <= 6; ++k) EXPECT_EQ(d[k], Vec3::Zero()) << c.name;
  }
}

TEST(Waypoints, PassTheirPointsAndVelocitiesAndMeetTheOptimalityConditions) {
  const std::vector<Vec3> points{Vec3(1, 0, 0), Vec3(3, 0, -1), Vec3(3, 2, -1), Vec3(0, 1, 0)};
  const std::vector<double> times{0.0, 2.0, 3.5, 6.0};
  const std::vector<Vec3> v{Vec3::Zero(), Vec3(0.5, 0.5, 0), Vec3(0, 1, 0), Vec3::Zero()};
  for (bool with_v : {false, true}) {
    const WaypointReference r(points, times, with_v ? v : std::vector<Vec3>{});
    for (std::size_t i = 0; i < points.size(); ++i) {
      Vec3 d[2];
      r.evaluate(times[i], 1, d);
      EXPECT_LT((d[0] - points[i]).norm(), 1e-12) << i;
      if (with_v) {
        // ẏ_d at the knot, from either side within 1e-12 s
        r.evaluate(times[i] + (i + 1 < points.size() ? 1e-12 : -1e-12), 1, d);
        EXPECT_LT((d[1] - v[i]).norm(), 1e-9) << i;
      }
    }
    // The minimiser of ∫|y⁽⁷⁾|² has, at a knot with only its position fixed, derivatives
    // 7..12 continuous too (the Euler–Lagrange conditions of the variational problem;
    // with the velocity fixed, to 11). On each side y⁽⁶⁾ is a polynomial of degree 7:
    // fitted exactly through 8 samples, its derivatives 1..6 at the knot are y⁽⁷⁾..y⁽¹²⁾.
    for (std::size_t i = 1; i + 1 < points.size(); ++i) {
      auto one_sided = [&](double sign, int k) {
        const double h = 0.05;  // samples at knot ± (1..8) h, inside the neighbouring segment
        Eigen::Matrix<double, 8, 8> A;
        Eigen::Matrix<double, 8, 3> b;
        for (int j = 0; j < 8; ++j) {
          const double x = sign * h * (j + 1);
          Vec3 d[7];
          r.evaluate(times[i] + x, 6, d);
          for (int p = 0; p < 8; ++p) A(j, p) = std::pow(x, p);
          b.row(j) = d[6].transpose();
        }
        const Eigen::Matrix<double, 8, 3> c = A.fullPivLu().solve(b);
        double f = 1.0;
        for (int j = 2; j <= k; ++j) f *= j;
        return Vec3(f * c.row(k).transpose());  // d^k/dt^k of y⁽⁶⁾ at the knot
      };
      const int last = with_v ? 5 : 6;  // y⁽¹²⁾ may jump where the velocity is fixed
      for (int k = 1; k <= last; ++k) {
        const Vec3 l = one_sided(-1.0, k), rgt = one_sided(1.0, k);
        EXPECT_LT((l - rgt).norm(), 1e-6 * std::max(1.0, l.norm()))
            << "knot " << i << ", derivative " << 6 + k << (with_v ? " (with velocities)" : "");
      }
    }
  }
}

TEST(Waypoints, TwoPointsAreTheTransfer) {
  // One segment at rest at both ends: the rest-to-rest law itself.
  const WaypointReference w({Vec3(1, 2, 3), Vec3(4, 0, 3)}, {0.0, 2.5});
  const TransferReference t(Vec3(1, 2, 3), Vec3(4, 0, 3), 0.0, 2.5, false, 0.0);
  for (double s : {0.1, 0.9, 1.3, 2.2}) {
    Vec3 a[7], b[7];
    w.evaluate(s, 6, a);
    t.evaluate(s, 6, b);
    for (int k = 0; k <= 6; ++k)
      EXPECT_LT((a[k] - b[k]).norm(), 1e-9 * (1.0 + b[k].norm())) << s << " " << k;
  }
}

TEST(Waypoints, BadListsAreRefused) {
  EXPECT_THROW(WaypointReference({Vec3::Zero()}, {0.0}), std::invalid_argument);
  EXPECT_THROW(WaypointReference({Vec3::Zero(), Vec3::Ones()}, {0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(
      WaypointReference({Vec3::Zero(), Vec3::Ones()}, {0.0, 1.0}, {Vec3::Ones(), Vec3::Zero()}),
      std::invalid_argument);
}

TEST(Curves, RunAtTheirRadiusAndSpeedAfterTheRamp) {
  using S = CurveReference::Shape;
  const CurveReference circle(S::circle, Vec3(1, 0, 0), Vec3::UnitZ(), 0.7, 1.5, 2.0);
  const Vec3 centre(0.3, 0, 0);
  for (double t : {2.5, 4.0, 9.0}) {
    Vec3 d[3];
    circle.evaluate(t, 2, d);
    EXPECT_NEAR((d[0] - centre).norm(), 0.7, 1e-14);
    EXPECT_NEAR(d[1].norm(), 0.7 * 1.5, 1e-13);        // r ω
    EXPECT_NEAR(d[2].norm(), 0.7 * 1.5 * 1.5, 1e-12);  // r ω²
    EXPECT_NEAR(d[0].z(), 0.0, 1e-15);                 // in the plane normal to e3
    // φ = ω (t - ramp/2) after the ramp: the angle from the start direction e1
    const double phi = 1.5 * (t - 1.0);
    EXPECT_LT((d[0] - centre - 0.7 * Vec3(std::cos(phi), std::sin(phi), 0)).norm(), 1e-13);
  }
  // During the ramp the speed is r ω s(t/ramp).
  Vec3 d[2];
  circle.evaluate(0.5, 1, d);
  double s[2];
  rest_to_rest(0.25, 0, s);
  EXPECT_NEAR(d[1].norm(), 0.7 * 1.5 * s[0], 1e-14);
  const CurveReference helix(S::helix, Vec3::Zero(), Vec3::UnitZ(), 0.5, 2.0, 1.0, 0.3);
  helix.evaluate(5.0, 1, d);
  EXPECT_NEAR(d[1].z(), -0.3, 1e-14);  // climbing (along -e3) at climb_rate
  // The figure-eight crosses its start whenever φ is a multiple of π.
  const CurveReference eight(S::lemniscate, Vec3(0, 0, -1), Vec3::UnitZ(), 1.5, 1.0, 2.0);
  eight.evaluate(1.0 + std::numbers::pi, 0, d);  // φ = t - 1 = π
  EXPECT_LT((d[0] - Vec3(0, 0, -1)).norm(), 1e-14);
}

// The shipped scenarios of these references, tracked as the issue asks: |e_y| at the end
// below 1e-8 m in the simplified model and 1e-6 m in the full one. Both start at rest
// in their formation; the measured ends are near 1e-13 m (rounding), so the bounds are
// wide enough for another compiler's last bits and far below any physical effect.
TEST(ShippedTrajectories, AreTrackedToTheirBounds) {
  for (const char* name : {"transfer-n4", "figure-eight-n3", "formation-change-n4"})
    for (const auto& [model, bound] : {std::pair{"simplified", 1e-8}, std::pair{"full", 1e-6}}) {
      const multilift::testing::ScenarioRun r =
          multilift::testing::run_scenario(name, {std::string("controller.model=") + model});
      ASSERT_TRUE(r.outcome.ok) << name << " " << model << ": " << r.outcome.error;
      EXPECT_LT(r.at(r.rows.size() - 1, "e_y"), bound) << name << " " << model;
      // and the reference moved: this is no hover
      EXPECT_GT(r.max_over("yd_x", 0.0, r.scenario.duration), 1.0) << name;
    }
}

namespace {

const ControllerConfig& geometric(const Scenario& s) {
  const ControllerConfig* c = geometric_config(s.controller);
  if (!c) throw std::logic_error("not a geometric controller");
  return *c;
}

}  // namespace

TEST(FormationInTime, HoldsTenAndElevenAtEveryLoggedInstantAndMovesSmoothly) {
  const multilift::testing::ScenarioRun r = multilift::testing::run_scenario("formation-change-n4");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const auto& schedule = geometric(r.scenario).r_d_schedule;
  ASSERT_EQ(schedule.size(), 3u);
  std::vector<std::array<Vec3, 8>> c;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    formation_at(schedule, r.t(k), 0, c);
    std::vector<Vec3> r_d;
    for (const auto& v : c) r_d.push_back(v[0]);
    ASSERT_NO_THROW(check_relative_formation(r_d)) << "t = " << r.t(k);
    for (const Vec3& v : r_d) ASSERT_NEAR(v.norm(), 1.0, 1e-14);
  }
  // From 45° to 20° from the vertical: link 1's desired direction, logged as qd1.
  formation_at(schedule, 0.5, 0, c);
  EXPECT_NEAR(std::acos(c[0][0].z()) * 180 / std::numbers::pi, 45.0, 1e-12);
  formation_at(schedule, 8.0, 0, c);
  EXPECT_NEAR(std::acos(c[0][0].z()) * 180 / std::numbers::pi, 20.0, 1e-12);
  // Derivatives 1..6 the rates of the ones below (4th-order differences, Δ = 1e-3, as in
  // Trajectories.EachDerivativeIsTheRateOfTheOneBelow), and continuous at 1 s and 5 s.
  const double delta = 1e-3;
  for (double t : {1.7, 3.0, 4.4}) {
    std::vector<std::array<Vec3, 8>> at[5];
    for (int j = 0; j < 5; ++j) formation_at(schedule, t + (j - 2) * delta, 6, at[j]);
    for (int k = 1; k <= 6; ++k) {
      double f = 1.0;  // c[k] = r^(k)/k!
      for (int j = 2; j <= k; ++j) f *= j;
      const double fk1 = f / k;
      const Vec3 fd =
          (at[0][0][k - 1] - 8.0 * at[1][0][k - 1] + 8.0 * at[3][0][k - 1] - at[4][0][k - 1]) *
          fk1 / (12.0 * delta);
      EXPECT_LT((fd - f * at[2][0][k]).norm(), 1e-6 * std::max(1.0, f * at[2][0][k].norm()))
          << "order " << k << ", t = " << t;
    }
  }
  for (double knot : {1.0, 5.0}) {
    std::vector<std::array<Vec3, 8>> left, right;
    formation_at(schedule, knot - 1e-12, 6, left);
    formation_at(schedule, knot + 1e-12, 6, right);
    for (int k = 0; k <= 6; ++k)
      EXPECT_LT((left[0][k] - right[0][k]).norm(), 1e-9) << knot << " " << k;
  }
}

TEST(FormationInTime, ChangesThatBreakTenOrElevenAreRefusedNamingTheEntry) {
  const std::string path =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/formation-change-n4.yaml";
  auto refused = [&](const std::string& set) {
    try {
      load_scenario_file(path, {set});
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // Links 2 and 3 swap places: both formations hold (10), but half way both links point
  // to 135°, and Σ r_id leans away from e3.
  const std::string swap =
      "controller.formation=[{time: 0, directions: [{theta: 0, phi: 30}, {theta: 90, phi: 30}, "
      "{theta: 180, phi: 30}, {theta: 270, phi: 30}]}, {time: 4, directions: [{theta: 0, phi: "
      "30}, {theta: 180, phi: 30}, {theta: 90, phi: 30}, {theta: 270, phi: 30}]}]";
  const std::string why = refused(swap);
  EXPECT_NE(why.find("controller.formation.2"), std::string::npos) << why;
  EXPECT_NE(why.find("part way"), std::string::npos) << why;
  EXPECT_NE(why.find("(10)"), std::string::npos) << why;
  const std::string late =
      "controller.formation=[{time: 0, directions: [{theta: 0, phi: 30}, {theta: 90, phi: 30}, "
      "{theta: 180, phi: 30}, {theta: 270, phi: 30}]}, {time: 0, directions: [{theta: 0, phi: "
      "20}, {theta: 90, phi: 20}, {theta: 180, phi: 20}, {theta: 270, phi: 20}]}]";
  EXPECT_NE(refused(late).find("controller.formation.2.time"), std::string::npos) << refused(late);
  const std::string tilted =
      "controller.formation=[{time: 0, directions: [{theta: 0, phi: 30}, {theta: 90, phi: 30}, "
      "{theta: 180, phi: 30}, {theta: 270, phi: 30}]}, {time: 3, directions: [{theta: 0, phi: "
      "30}, {theta: 90, phi: 30}, {theta: 180, phi: 30}, {theta: 270, phi: 50}]}]";
  EXPECT_NE(refused(tilted).find("controller.formation.2.directions"), std::string::npos)
      << refused(tilted);
}

// The references users fly (transfer, waypoints, circle, lemniscate, helix): the
// rest-to-rest law's closed form, every derivative the rate of the one below, continuity
// of derivatives 0..6 at every knot, rest at the ends, the waypoint splines' optimality
// conditions, minimum-snap waypoints staying on their path at their largest speed, and
// the curves' geometry (docs/references.md).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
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
  // The step of the finite differences: 1e-3 s, but 2.5e-4 s for minimum snap, whose
  // y_d - P_0 ≈ c (t - t_0)⁸ on its time law (W3) has y⁽⁸⁾ = 8! c of 6e6 and 1e8 m/s⁸
  // just after t_0 for these first legs of 2 and 1.25 s: Δ⁴ y⁽⁸⁾/30 is then 1.4e-8 at
  // most, against 1e-6 of the 1e-3 of the largest |y⁽⁴⁾| (31 and 97 m/s⁴) that bounds
  // the scale from below there, 3e-8 and 1e-7 (the errors were 6e-8 with Δ = 1e-3 and
  // 1.4e-7 with 5e-4).
  double delta = 1e-3;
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
  using W = WaypointReference::Minimize;
  c.push_back(
      {"waypoints", std::make_unique<WaypointReference>(W::order7, points, times), times, 7.0});
  // Minimum snap on its time law (W3), whose ramps join the identity at t_1 and t_2,
  // knots already; with two points the ramps meet half way, at 1.25 s.
  c.push_back({"waypoints, minimum snap",
               std::make_unique<WaypointReference>(W::snap, points, times), times, 7.0, 2.5e-4});
  c.push_back({"waypoints, minimum snap, two points",
               std::make_unique<WaypointReference>(W::snap, std::vector<Vec3>{points[0], points[2]},
                                                   std::vector<double>{0.0, 2.5}),
               {0.0, 1.25, 2.5},
               3.5,
               2.5e-4});
  c.push_back({"waypoints with velocities",
               std::make_unique<WaypointReference>(
                   W::order7, points, times,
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
  // 4th-order central differences with Δ (Case::delta) of derivative k - 1 against
  // derivative k, at 400 instants at least 3Δ from a knot (across one, the 7th derivative
  // jumps and the stencil of the 6th would see it). Truncation ~Δ⁴|y⁽ᵏ⁺⁴⁾|/30 and
  // rounding ~ε|y⁽ᵏ⁻¹⁾|/Δ are both below 1e-9 of the largest |y⁽ᵏ⁾| of the curve; the
  // relative tolerance 1e-6 leaves three orders of magnitude above both.
  for (const Case& c : cases()) {
    const double delta = c.delta;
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
    const WaypointReference r(WaypointReference::Minimize::order7, points, times,
                              with_v ? v : std::vector<Vec3>{});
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
  const WaypointReference w(WaypointReference::Minimize::order7, {Vec3(1, 2, 3), Vec3(4, 0, 3)},
                            {0.0, 2.5});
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
  for (auto w : {WaypointReference::Minimize::snap, WaypointReference::Minimize::order7}) {
    EXPECT_THROW(WaypointReference(w, {Vec3::Zero()}, {0.0}), std::invalid_argument);
    EXPECT_THROW(WaypointReference(w, {Vec3::Zero(), Vec3::Ones()}, {0.0, 0.0}),
                 std::invalid_argument);
    EXPECT_THROW(WaypointReference(w, {Vec3::Zero(), Vec3::Ones()}, {0.0, 1.0},
                                   {Vec3::Ones(), Vec3::Zero()}),
                 std::invalid_argument);
  }
  // Minimum snap with a velocity fixed would have its 6th derivative jump there.
  EXPECT_THROW(WaypointReference(WaypointReference::Minimize::snap,
                                 {Vec3::Zero(), Vec3::Ones(), Vec3(2, 0, 0)}, {0.0, 1.0, 2.0},
                                 {Vec3::Zero(), Vec3::Ones(), Vec3::Zero()}),
               std::invalid_argument);
}

namespace {

// Four points whose degree-13 spline at a mean speed of 1 m/s goes back to x = 1.88 m
// between x = 4 and 7, 0.76 m outside the points' box, 17.4 m for 12 m of legs, at up to
// 3.8 m/s; the figures below are those of docs/references.md, "waypoints".
const std::vector<Vec3> example_points{Vec3(0, 0, 0), Vec3(4, 2, -1), Vec3(7, -1, -1),
                                       Vec3(10, 0, -1)};

WaypointsSpec example_spec(WaypointReference::Minimize minimize) {
  WaypointsSpec s;
  s.points = example_points;
  s.speed = 1.0;
  s.minimize = minimize;
  return s;
}

// Figures of y_d over [t_0, t_m] from 40000 samples (steps of ~6e-4 s for the example's
// 23 s): the polyline's length (short of the curve's by ~L·(Δs)²/κ-terms, below 1e-6 m),
// the largest sampled speed (short of the true largest by ~|ÿ|Δt²/8 ≈ 1e-8 m/s at the
// flat peak), the largest distance from the points' box, and the largest retreat of x
// behind the farthest x reached before.
struct Figures {
  double length = 0, speed = 0, outside = 0, back = 0;
};

Figures figures_of(const WaypointReference& r) {
  Vec3 lo = r.points().front(), hi = lo;
  for (const Vec3& p : r.points()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  Figures f;
  const double t0 = r.times().front(), t1 = r.times().back();
  Vec3 previous = r.points().front();
  double farthest = previous.x();
  for (int i = 0; i <= 40000; ++i) {
    Vec3 d[2];
    r.evaluate(t0 + (t1 - t0) * i / 40000.0, 1, d);
    f.length += (d[0] - previous).norm();
    previous = d[0];
    f.speed = std::max(f.speed, d[1].norm());
    f.outside = std::max(f.outside, ((lo - d[0]).cwiseMax(0.0) + (d[0] - hi).cwiseMax(0.0)).norm());
    farthest = std::max(farthest, d[0].x());
    f.back = std::max(f.back, farthest - d[0].x());
  }
  return f;
}

double sum_of_legs(const std::vector<Vec3>& p) {
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) s += (p[i] - p[i - 1]).norm();
  return s;  // 11.987 m for the example
}

}  // namespace

TEST(MinimumSnap, TheExampleStaysOnItsPathAtItsLargestSpeed) {
  const WaypointsSpec spec = example_spec(WaypointReference::Minimize::snap);
  const WaypointReference r(spec.minimize, spec.points, spec.knot_times());
  const Figures f = figures_of(r);
  // speed is the largest |ẏ_d|: to 1 % by the independent sampling (the degree-13 timing
  // of today, leg length over speed, peaks at 1.93 m/s with snap, 3.8 with order 7), and
  // to 1e-9 by the refined search itself (its golden-section bracket is 1e-12 of a leg).
  EXPECT_NEAR(f.speed, 1.0, 0.01);
  EXPECT_NEAR(r.max_speed().value, 1.0, 1e-9);
  EXPECT_LE(f.speed, r.max_speed().value * (1 + 1e-12));  // no sample beats the search
  // On the path: 12.91 m for 11.99 m of legs (order 7: 17.35 m), 0.23 m at most outside
  // the box (order 7: 0.76 m), x never going back (order 7: by 2.2 m; 1 cm allows for
  // nothing but a flat stretch's rounding).
  EXPECT_LE(f.length, 1.1 * sum_of_legs(spec.points));
  EXPECT_LE(f.outside, 0.3);
  EXPECT_LE(f.back, 0.01);
  // The refined search finds the same maximum at another allocation: speed 2.5 m/s.
  WaypointsSpec fast = spec;
  fast.speed = 2.5;
  EXPECT_NEAR(WaypointReference(fast.minimize, fast.points, fast.knot_times()).max_speed().value,
              2.5, 2.5e-9);
}

TEST(MinimumSnap, PassesItsPointsAtItsKnotsAndIsC6There) {
  const WaypointsSpec spec = example_spec(WaypointReference::Minimize::snap);
  const std::vector<double> t = spec.knot_times();
  const WaypointReference r(spec.minimize, spec.points, t);
  double scale[7] = {};  // the largest |y⁽ᵏ⁾| over the run, 2000 samples
  for (int i = 0; i <= 2000; ++i) {
    Vec3 d[7];
    r.evaluate(t.back() * i / 2000.0, 6, d);
    for (int k = 0; k <= 6; ++k) scale[k] = std::max(scale[k], d[k].norm());
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    // At the knot, and one ulp of t to each side, from the segment there: a linear
    // system's rounding (~1e-15 m for coordinates of ~10 m), far below 1e-12 m; an ulp
    // of t (4e-15 s) moves y_d by ~2e-15 m at these speeds.
    Vec3 at[7];
    r.evaluate(t[i], 0, at);
    EXPECT_LT((at[0] - spec.points[i]).norm(), 1e-12) << i;
    for (double side : {-1.0, 1.0}) {
      Vec3 d[7];
      r.evaluate(std::nextafter(t[i], side * 1e300), 6, d);
      EXPECT_LT((d[0] - spec.points[i]).norm(), 1e-12) << i << " " << side;
    }
    // Derivatives 1..6 from either side of every knot agree, the first and last
    // included (the time law (W3) brings them to rest there), 1e-12 s either side: a C⁶
    // curve's 6th derivative moves by 2e-12 |y⁽⁷⁾| there, |y⁽⁷⁾| < 0.1 m/s⁷ for this
    // 23 s path, against 1e-9 scale[6] = 7e-11 m/s⁶, while a jump would be of the order
    // of scale[6].
    Vec3 left[7], right[7];
    r.evaluate(t[i] - 1e-12, 6, left);
    r.evaluate(t[i] + 1e-12, 6, right);
    for (int k = 1; k <= 6; ++k)
      EXPECT_LT((left[k] - right[k]).norm(), 1e-9 * scale[k]) << "knot " << i << ", order " << k;
  }
  // The knots are passed at speed, not stopped at: 0.50 m/s at the first interior one
  // (a spline at rest at its knots would give 0 there).
  Vec3 d[2];
  r.evaluate(t[1], 1, d);
  EXPECT_GT(d[1].norm(), 0.4);
}

TEST(MinimumSnap, TheTimeLawBringsDerivatives1To6ToRestAtBothEnds) {
  // The spline p of the example has p⁽⁴⁾ of 0.19 and 0.32 m/s⁴ at its ends (degree 7
  // leaves 4..6 free there); y_d = p(σ) has every derivative 1..6 going to 0 (W4).
  // Near t_0, σ = 7 δ²/a (1 + O(δ/a)) (a the first leg's time, g(x) = 7x² + O(x³)) and
  // p = P_0 + p⁽⁴⁾ σ⁴/24 + O(σ⁵), so y_d - P_0 = c δ⁸ (1 + O(δ/a)), c = p⁽⁴⁾ 7⁴/(24 a⁴),
  // and |y⁽ᵏ⁾| = O(δ^(8-k)), within C δ^(7-k) once δ is small. Checked at δ = a·10⁻ʲ,
  // j = 2..4, against the bound with C_k = 8!/(8-k)! |c| (the leading term at δ = 1 s)
  // plus a floor for rounding, 1e-13 of the path's largest |y⁽ᵏ⁾| (p's derivatives at σ
  // near 0, which ought to vanish, come out of Horner's sums at ~1e-16 of their scale).
  // Without the time law y⁽⁴⁾ stays at 0.19 m/s⁴, against a bound of 4e-6 m/s⁴ at
  // δ = 8.8e-3 s; and the same from t_m, mirrored.
  const WaypointsSpec spec = example_spec(WaypointReference::Minimize::snap);
  const std::vector<double> t = spec.knot_times();
  const WaypointReference r(spec.minimize, spec.points, t);
  const std::size_t m = t.size() - 1;
  double scale[7] = {};
  for (int i = 0; i <= 4000; ++i) {
    Vec3 d[7];
    r.evaluate(t.back() * i / 4000.0, 6, d);
    for (int k = 0; k <= 6; ++k) scale[k] = std::max(scale[k], d[k].norm());
  }
  for (bool first : {true, false}) {
    const double a = first ? t[1] - t[0] : t[m] - t[m - 1];
    Vec3 p[7];
    r.spline(first ? t[0] + 1e-9 : t[m] - 1e-9, 6, p);
    EXPECT_GT(p[4].norm(), first ? 0.18 : 0.31) << first;  // 0.19, 0.32: the jumps of p
    for (int k = 1; k <= 3; ++k) EXPECT_LT(p[k].norm(), 1e-9) << first << " " << k;
    const double c = p[4].norm() * std::pow(7.0 / a, 4) / 24.0;
    for (double x : {1e-2, 1e-3, 1e-4}) {
      const double delta = a * x;
      Vec3 d[7];
      r.evaluate(first ? t[0] + delta : t[m] - delta, 6, d);
      double falling = 1.0;  // 8!/(8-k)!
      for (int k = 1; k <= 6; ++k) {
        falling *= 9 - k;
        const double bound = falling * c * std::pow(delta, 7 - k) + 1e-13 * scale[k];
        EXPECT_LT(d[k].norm(), bound) << (first ? "t_0" : "t_m") << " + " << delta << ", " << k;
      }
    }
    // Closer still, the leading term itself, to 1 % at δ = 1e-4 a (the next term is of
    // relative size 12·9/(9-k) δ/a <= 4e-3), for the derivatives large enough there to
    // be far above rounding (~1e-16): y⁽⁴⁾..y⁽⁶⁾, of 3e-12 m/s⁴ (y⁽⁴⁾ near t_0) and more.
    const double delta = 1e-4 * a;
    Vec3 d[7];
    r.evaluate(first ? t[0] + delta : t[m] - delta, 6, d);
    double falling = 1.0;
    for (int k = 1; k <= 6; ++k) {
      falling *= 9 - k;
      if (k < 4) continue;
      const double leading = falling * c * std::pow(delta, 8 - k);
      EXPECT_NEAR(d[k].norm(), leading, 0.01 * leading) << (first ? "t_0" : "t_m") << ", " << k;
    }
  }
}

TEST(MinimumSnap, TheTimeLawKeepsTheKnotsTimesAndIsMonotone) {
  // σ (W3) on the example: σ(t_j) = t_j at every knot (so y_d passes P_j at t_j, the
  // times given or found for `speed`), σ' = 0 at t_0 and t_m, σ' > 0 inside, σ' at most
  // 1.178 (g' at x = 1/4), the identity on the middle legs, and σ's derivatives 1..6
  // against 4th-order central differences of the one below (Δ = 1e-3 s: truncation
  // ~Δ⁴|σ⁽ᵏ⁺⁴⁾|/30 <= 1e-13 for these end legs of 8.8 and 6.1 s, σ being of degree 8
  // there; rounding ~1e-16 t_m/Δ < 1e-11), to 1e-8 absolute, σ's derivatives
  // a^(1-k) g⁽ᵏ⁾ being at most 2 here.
  const WaypointsSpec spec = example_spec(WaypointReference::Minimize::snap);
  const std::vector<double> t = spec.knot_times();
  const WaypointReference r(spec.minimize, spec.points, t);
  for (std::size_t j = 0; j < t.size(); ++j) {
    double s[7];
    r.time_law(t[j], s);
    EXPECT_EQ(s[0], t[j]) << j;
    Vec3 y;
    r.evaluate(t[j], 0, &y);
    EXPECT_LT((y - spec.points[j]).norm(), 1e-12) << j;  // the linear system's rounding
  }
  double s[7];
  r.time_law(t.front(), s);
  EXPECT_EQ(s[1], 0.0);
  r.time_law(t.back(), s);
  EXPECT_EQ(s[1], 0.0);
  double top = 0.0, previous = -1.0;
  for (int i = 1; i < 20000; ++i) {
    const double ti = t.back() * i / 20000.0;
    r.time_law(ti, s);
    EXPECT_GT(s[1], 0.0) << ti;
    EXPECT_GT(s[0], previous) << ti;
    previous = s[0];
    top = std::max(top, s[1]);
    if (ti >= t[1] && ti <= t[t.size() - 2]) {
      EXPECT_EQ(s[0], ti);
      EXPECT_EQ(s[1], 1.0);
    }
  }
  EXPECT_NEAR(top, 1.178, 1e-3);
  const double delta = 1e-3;
  for (int i = 0; i < 200; ++i) {
    const double ti = t.back() * (i + 0.5) / 200.0;
    if (near_knot(ti, t, 3 * delta)) continue;
    double at[5][7];
    for (int j = 0; j < 5; ++j) r.time_law(ti + (j - 2) * delta, at[j]);
    for (int k = 1; k <= 6; ++k) {
      const double fd =
          (at[0][k - 1] - 8.0 * at[1][k - 1] + 8.0 * at[3][k - 1] - at[4][k - 1]) / (12.0 * delta);
      EXPECT_NEAR(fd, at[2][k], 1e-8) << ti << " " << k;
    }
  }
}

TEST(MinimumSnap, IsTheSplineOnItsTimeLaw) {
  // y_d(t) = p(σ(t)) with the derivatives of Faà di Bruno (W4): position against the
  // spline at σ, and each derivative 1..6 against 4th-order central differences of the
  // one below at 300 instants drawn at random in the end legs (where the law is not
  // the identity), Δ = 1e-3 s, relative 1e-6 of max(|y⁽ᵏ⁾|, 1e-3 of its largest over
  // the path): truncation ~Δ⁴|y⁽ᵏ⁺⁴⁾|/30 and rounding ~ε|y⁽ᵏ⁻¹⁾|/Δ below 1e-9 of those.
  // In the middle legs y_d is p itself, bit for bit.
  const WaypointsSpec spec = example_spec(WaypointReference::Minimize::snap);
  const std::vector<double> t = spec.knot_times();
  const WaypointReference r(spec.minimize, spec.points, t);
  const std::size_t m = t.size() - 1;
  double largest[7] = {};
  for (int i = 0; i <= 4000; ++i) {
    Vec3 d[7];
    r.evaluate(t.back() * i / 4000.0, 6, d);
    for (int k = 0; k <= 6; ++k) largest[k] = std::max(largest[k], d[k].norm());
  }
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double delta = 1e-3;
  for (int i = 0; i < 300; ++i) {
    const bool first = i % 2 == 0;
    const double lo = first ? t[0] : t[m - 1], hi = first ? t[1] : t[m];
    const double ti = lo + 3 * delta + (hi - lo - 6 * delta) * unit(random);
    double s[7];
    r.time_law(ti, s);
    Vec3 y, p;
    r.evaluate(ti, 0, &y);
    r.spline(s[0], 0, &p);
    EXPECT_EQ(y, p) << ti;
    Vec3 at[5][7];
    for (int j = 0; j < 5; ++j) r.evaluate(ti + (j - 2) * delta, 6, at[j]);
    for (int k = 1; k <= 6; ++k) {
      const Vec3 fd =
          (at[0][k - 1] - 8.0 * at[1][k - 1] + 8.0 * at[3][k - 1] - at[4][k - 1]) / (12.0 * delta);
      const double scale = std::max(at[2][k].norm(), 1e-3 * largest[k]);
      ASSERT_LT((fd - at[2][k]).norm(), 1e-6 * scale) << "order " << k << ", t = " << ti;
    }
  }
  for (int i = 0; i <= 100; ++i) {
    const double ti = t[1] + (t[m - 1] - t[1]) * i / 100.0;
    Vec3 y[7], p[7];
    r.evaluate(ti, 6, y);
    r.spline(ti, 6, p);
    for (int k = 0; k <= 6; ++k) EXPECT_EQ(y[k], p[k]) << ti << " " << k;
  }
}

TEST(MinimumSnap, SatisfiesItsOptimalityConditionsNotThoseOfOrder7) {
  // The minimiser p of ∫|y⁽⁴⁾|² has degree 7 on each leg, so p⁽⁷⁾ is constant on a leg
  // and p⁽⁸⁾ = 0: p⁽⁶⁾ sampled at 3 points of a leg lies on a line (to rounding, 1e-9 of
  // its scale). The degree-13 spline's does not (its curvature is of order one). The
  // spline itself, without the time law (W3) that y_d = p(σ) adds.
  const std::vector<double> times{0.0, 2.0, 3.5, 6.0};
  const std::vector<Vec3> points{Vec3(1, 0, 0), Vec3(3, 0, -1), Vec3(3, 2, -1), Vec3(0, 1, 0)};
  auto bend = [&](WaypointReference::Minimize w) {
    const WaypointReference r(w, points, times);
    double worst = 0, size = 0;
    for (std::size_t j = 0; j + 1 < times.size(); ++j) {
      const double a = times[j] + 0.1, b = times[j + 1] - 0.1, c = (a + b) / 2;
      Vec3 da[7], db[7], dc[7];  // of the spline p, without minimum snap's time law
      r.spline(a, 6, da), r.spline(b, 6, db), r.spline(c, 6, dc);
      worst = std::max(worst, (dc[6] - (da[6] + db[6]) / 2).norm());
      size = std::max({size, da[6].norm(), db[6].norm()});
    }
    return worst / size;
  };
  EXPECT_LT(bend(WaypointReference::Minimize::snap), 1e-9);
  EXPECT_GT(bend(WaypointReference::Minimize::order7), 1e-2);
}

TEST(MinimumSnap, Order7IsTodaysSplineToTheBit) {
  // y_d and its derivatives 1..6 of `minimize: order7` with each leg's length in metres
  // as its time in seconds (a mean speed of 1 m/s: what `speed: 1` meant before `speed`
  // became the largest speed), as the degree-13 spline gave them before minimum snap was
  // added (hexadecimal: every bit).
  const WaypointsSpec spec = example_spec(WaypointReference::Minimize::order7);
  const std::vector<double> knots{0x0p+0, 0x1.2548eb9151e85p+2, 0x1.1a682c2fa45afp+3,
                                  0x1.7f998d1b0dc84p+3};
  const std::unique_ptr<Reference> r =
      std::make_unique<WaypointReference>(spec.minimize, spec.points, knots);
  // `speed` is now the largest speed for order7 too: the same knots scaled by 3.83.
  {
    const std::vector<double> scaled = spec.knot_times();
    ASSERT_EQ(scaled.size(), knots.size());
    const double c = scaled.back() / knots.back();
    EXPECT_GT(c, 3.8);
    for (std::size_t j = 0; j < knots.size(); ++j) EXPECT_NEAR(scaled[j], c * knots[j], 1e-12 * c * knots.back());
    EXPECT_NEAR(WaypointReference(spec.minimize, spec.points, scaled).max_speed().value, spec.speed, 1e-9);
  }
  struct Row {
    double t;
    double d[7][3];
  };
  const Row rows[] = {
      // clang-format off
      {0x1.6666666666666p-1, {{0x1.8aa5245556p-12, 0x1.a7886816e18p-13, -0x1.95588986efp-15}, {0x1.c889c56909e5p-9, 0x1.ea29198ca71acp-10, -0x1.d8afebaea21a3p-12}, {0x1.b77fe67b370f5p-6, 0x1.d823b4bffda7bp-7, -0x1.cc530ba7105b8p-9}, {0x1.4ecad84abb808p-3, 0x1.67f7c675dc00cp-4, -0x1.651f0869859fcp-6}, {0x1.6ede23466ecb8p-1, 0x1.8b0d1de7b1286p-2, -0x1.94fef0ba90bb8p-4}, {0x1.bca14fdcd121ap+0, 0x1.e0a25339a622ep-1, -0x1.0e43bd5bb30bcp-2}, {-0x1.e216a76874787p-1, -0x1.f51c28d6f49ebp-2, -0x1.af647e8b40c74p-6}}},
      {0x1.a666666666666p+1, {{0x1.ea9ca0ac660c7p+0, 0x1.069868eed0a6p+0, -0x1.5abfd0a17fedcp-2}, {0x1.ff4538275e4fcp+0, 0x1.0d8fe350f34dap+0, -0x1.addb9847cfda8p-2}, {0x1.f9a767a669cb5p-2, 0x1.9fb6bf27c7edfp-3, -0x1.13f4cdfcedb91p-2}, {-0x1.158fdf20e7facp+1, -0x1.4c9491e7f0bfap+0, 0x1.48d067c480aedp-3}, {-0x1.2251dbf35f8fbp+1, -0x1.66ed19164ba24p+0, 0x1.c5d131a770d0bp-2}, {0x1.c192e3bdb30d6p+1, 0x1.ceeae77b2d078p+0, -0x1.785f4c5b7d9bcp-4}, {0x1.bf1e8a97c282ap+2, 0x1.ff0306e730b8p+1, -0x1.ccde03741f6ap-1}}},
      {0x1.4p+2, {{0x1.01df9759d7426p+2, 0x1.dd513a27a61a4p+0, -0x1.316456c6e27b4p+0}, {-0x1.c9581e4294cc2p-2, -0x1.65b190e58de37p-1, -0x1.9ceb08eb54494p-2}, {-0x1.33b2177f8e7d1p+1, -0x1.cb487c3300857p+0, 0x1.4e060c2c19439p-2}, {0x1.028b49f255f85p+0, 0x1.1192daed13df4p-2, 0x1.1a8efdd461a13p-2}, {0x1.2e1a5b1823fcp+2, 0x1.5d299620ae1a7p+1, -0x1.9874404cb4f06p-2}, {-0x1.424ef4d1257e8p-1, 0x1.179d9d4ee76aap-3, -0x1.8e8e27d7a2118p-2}, {-0x1.348936f329cbep+3, -0x1.47ca7e4e7599cp+2, 0x1.66a14d20944e2p-1}}},
      {0x1.eb851eb851eb8p+2, {{0x1.8457024ec89afp+1, -0x1.bfda80474d633p+0, -0x1.22241e43b4bf8p+0}, {0x1.5919464d017ccp+1, -0x1.e25913d8abbc3p-6, 0x1.8efd34a429892p-3}, {0x1.52fd765a3489dp+1, 0x1.af1fd20fc8395p+0, -0x1.be2bfd79b6b75p-4}, {-0x1.581097021a706p+1, -0x1.8b939e18f71a8p-1, -0x1.4efa6750fea6ap-3}, {-0x1.04482829042b3p+2, -0x1.33f6f587fd291p+1, 0x1.4ccad5b4fcd46p-2}, {0x1.542f80777f3c9p+2, 0x1.0369af865764cp+1, 0x1.5232cfaaa8c6dp-4}, {0x1.06f98f255511p+3, 0x1.2454def0e41cfp+2, -0x1.5debf27d106dbp-1}}},
      {0x1.4333333333333p+3, {{0x1.36c9fcd529146p+3, -0x1.be762840ffed4p-4, -0x1.fe0c8198a638cp-1}, {0x1.9a9abc401842dp-1, 0x1.2f951f6fe6ad3p-2, -0x1.105290a2fdb4bp-7}, {-0x1.a374191efb55ap+0, -0x1.2745f9ec58e15p-1, 0x1.04c256f57dcf6p-7}, {0x1.d6b6ee6db3bdep+0, 0x1.15233a149d577p-1, 0x1.758ca7b24763dp-6}, {0x1.0aa44c1298a0ep+0, 0x1.737f44d89141p-1, -0x1.b7903e6e28946p-4}, {-0x1.9cd6d3e232ad6p+2, -0x1.57cc9c7105f1dp+1, 0x1.fe052a8d5064bp-4}, {0x1.886d167169f7fp-1, -0x1.bb41fde96d485p-2, 0x1.211d1b880d81ap-2}}},
      {0x1.7cccccccccccdp+3, {{0x1.3fffffffadf2bp+3, -0x1.0cb9cep-32, -0x1.ffffffffe0c66p-1}, {0x1.9664d2b1cff16p-25, 0x1.4ca03bc4ae8e8p-26, -0x1.349e746198647p-30}, {-0x1.aded9906ccccap-19, -0x1.5fb90b31ffffep-20, 0x1.45830939b3331p-24}, {0x1.790caf9d70c17p-13, 0x1.3441c2402263ep-14, -0x1.1c41ab6dea262p-18}, {-0x1.06199b8585e63p-7, -0x1.ac1e8c83e62f1p-9, 0x1.88974df112f58p-13}, {0x1.0c23101b7e281p-2, 0x1.b5321014ce0ccp-4, -0x1.8d018c223f949p-8}, {-0x1.5bbb97c8a55d7p+2, -0x1.1a5d81e88b1bdp+1, 0x1.f5a533d13a206p-4}}},
      // clang-format on
  };
  for (const Row& row : rows) {
    Vec3 d[7];
    r->evaluate(row.t, 6, d);
    for (int k = 0; k <= 6; ++k)
      for (int a = 0; a < 3; ++a) EXPECT_EQ(d[k][a], row.d[k][a]) << row.t << " " << k << " " << a;
  }
  // And it is what minimum snap cures: 17.4 m of path, 0.76 m outside the box, x going
  // back by 2.2 m, at up to 3.8 m/s for a mean of 1.
  const Figures f = figures_of(WaypointReference(spec.minimize, spec.points, knots));
  EXPECT_GT(f.length, 1.4 * sum_of_legs(spec.points));
  EXPECT_GT(f.outside, 0.7);
  EXPECT_GT(f.back, 2.0);
  EXPECT_GT(f.speed, 3.7);
}

TEST(MinimumSnap, TheBoxWarningIsForOrder7OnTheExample) {
  // Loaded from YAML, as a user writes it (the keys of docs/scenarios.md).
  const std::string path = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";
  const std::string waypoints =
      "reference={type: waypoints, points: [[0,0,0],[4,2,-1],[7,-1,-1],[10,0,-1]], speed: 1";
  const Scenario snap = load_scenario_file(path, {waypoints + "}"});
  const Scenario order7 = load_scenario_file(path, {waypoints + ", minimize: order7}"});
  ASSERT_EQ(std::get<WaypointsSpec>(snap.reference).minimize, WaypointReference::Minimize::snap);
  // Snap: 0.23 m out, under 10 % of the longest leg (0.458 m); order 7: 0.76 m.
  EXPECT_EQ(reference_warning(snap.reference), "");
  const std::string w = reference_warning(order7.reference);
  EXPECT_NE(w.find("bounding box by 0.76"), std::string::npos) << w;
  EXPECT_NE(w.find("longest leg, 4.58 m"), std::string::npos) << w;
  // 29.4 s, to the sampling: 7.68 s of the mean-speed times, scaled by max |ẏ_d| = 3.83
  EXPECT_NE(w.find("at t = 29."), std::string::npos) << w;
  // The other references have nothing to say.
  EXPECT_EQ(reference_warning(load_scenario_file(path).reference), "");
  // Velocities are refused with snap, by key.
  try {
    load_scenario_file(path, {"reference={type: waypoints, points: [[0,0,0],[1,0,0],[2,0,0]], "
                              "times: [0, 1, 2], velocities: [[0,0,0],[1,0,0],[0,0,0]]}"});
    ADD_FAILURE() << "velocities with snap accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("minimize: order7"), std::string::npos) << e.what();
  }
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

// The shipped scenarios of these references, tracked to the end: |e_y| at the end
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

// Minimum-snap waypoints flown by transfer-n4's vehicles (full model, 30 s): the example
// of docs/references.md at 1 m/s, 23.13 s. With y_d's derivatives 4..6 jumping at t_m, as
// before the time law (W3), the feedforward's M_i jumped there and |e_y| rose to
// 4.9e-4 m after the path (2e-10 m still at 30 s); on the time law it stays at rounding,
// 4.9e-14 m measured, from t_m to the end. 1e-9 m: far above rounding, far below the
// jump's error.
TEST(ShippedTrajectories, MinimumSnapWaypointsEndWithoutAJolt) {
  const multilift::testing::ScenarioRun r = multilift::testing::run_scenario(
      "transfer-n4", {"reference={type: waypoints, points: [[0,0,0],[4,2,-1],[7,-1,-1],"
                      "[10,0,-1]], speed: 1}",
                      "duration=30"});
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const double end = std::get<WaypointsSpec>(r.scenario.reference).knot_times().back();
  EXPECT_NEAR(end, 23.13, 0.01);
  EXPECT_LT(r.max_over("e_y", end, r.scenario.duration), 1e-9);
  EXPECT_LT(r.at(r.rows.size() - 1, "e_y"), 1e-9);
  EXPECT_GT(r.max_over("yd_x", 0.0, r.scenario.duration), 9.9);  // it flew the path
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

// The paper's claims (Section III–IV, Remarks 1–2, Propositions 1–2), checked on the
// shipped scenarios exactly as `make demo` runs them. Each bound is stated where it is
// used; none is tuned to what the code happens to give beyond the paper's statements
// and the tolerances of the issue.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scenario_run.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

std::size_t vehicles(const ScenarioRun& r) {
  return r.scenario.vehicles.size();
}

// Per-second maxima of |channel| over [k, k+1) for k = from..9.
std::vector<double> per_second_maxima(const ScenarioRun& r, const std::string& c, int from) {
  std::vector<double> m;
  for (int k = from; k < 10; ++k) m.push_back(r.max_over(c, k, k + 1.0 - 1e-9));
  return m;
}

// Least-squares slope of log(value) against time (1/s).
double log_slope(const std::vector<double>& v, int from) {
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double n = static_cast<double>(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double t = from + static_cast<double>(k) + 0.5, y = std::log(v[k]);
    st += t, sy += y, stt += t * t, sty += t * y;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

std::vector<std::string> error_channels(const ScenarioRun& r, bool attitude) {
  std::vector<std::string> c{"e_y", "e_ydot"};
  for (std::size_t i = 1; i <= vehicles(r); ++i) {
    c.push_back("e_q" + std::to_string(i));
    c.push_back("e_w" + std::to_string(i));
    if (attitude) c.push_back("e_R" + std::to_string(i));
  }
  return c;
}

}  // namespace

class Simplified : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Paper, Simplified,
                         ::testing::Values("paper-relative-n4-simplified",
                                           "paper-inertial-n4-simplified",
                                           "paper-inverted-pendulum-n1-simplified"));

TEST_P(Simplified, ErrorsDecayExponentiallyBelow1e8) {
  // Proposition 1: (e_y, ė_y, e_q, e_ω) → 0 exponentially. With exact feedforward the
  // zero-error trajectory is invariant, so the errors keep falling to 1e-8 by t = 10 s
  // (a bound far below any physical effect): per-second maxima from 2 s on fall on a line in log scale with
  // a slope below -1/s (e-folding time under a second), and none exceeds the maximum
  // two seconds earlier.
  const ScenarioRun r = run_scenario(GetParam());
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  for (const std::string& c : error_channels(r, false)) {
    const auto m = per_second_maxima(r, c, 2);
    EXPECT_LT(r.max_over(c, 10.0, 10.0), 1e-8) << c;
    EXPECT_LT(log_slope(m, 2), -1.0) << c;
    for (std::size_t k = 2; k < m.size(); ++k)
      EXPECT_LT(m[k], m[k - 2]) << c << " second " << k + 2;
  }
}

class Full : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Paper, Full,
                         ::testing::Values("paper-relative-n4", "paper-inertial-n4",
                                           "paper-inverted-pendulum-n1"));

TEST_P(Full, ErrorsBelow1e6OverTheLastSecond) {
  // Proposition 2: |e_y|, e_q, e_R below 1e-6 on [9, 10] s (converged, far above rounding).
  const ScenarioRun r = run_scenario(GetParam());
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  for (const std::string& c : error_channels(r, true))
    EXPECT_LT(r.max_over(c, 9.0, 10.0), 1e-6) << c;
}

TEST_P(Full, AttitudeErrorsStartLarge) {
  // The paper's figures start with attitude errors near 180°; the n = 4 scenarios
  // (R_i(0) = I) do too, and the n = 1 scenario was built with a large one.
  const ScenarioRun r = run_scenario(GetParam(), {"duration=0.01"});
  double worst = 0.0;
  for (std::size_t i = 1; i <= vehicles(r); ++i)
    worst = std::max(worst, r.at(0, "psi" + std::to_string(i)));
  EXPECT_GT(worst, 150.0);
}

TEST(PaperRelative, TensionsBecomeEqualToFdOverSumR) {
  // Remark 1: |μ_i| → |F_d| / |Σ r_id| for all i; the link tension is -q_i·μ_i when the
  // law is in force. Σ r_id = 4 cos 30° e3 for this formation.
  const ScenarioRun r = run_scenario("paper-relative-n4");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const std::size_t k = r.rows.size() - 1;
  const double expected = r.vec(k, "Fd").norm() / (4.0 * std::cos(std::numbers::pi / 6.0));
  for (std::size_t i = 1; i <= 4; ++i)
    EXPECT_NEAR(r.at(k, "tension" + std::to_string(i)) / expected, 1.0, 1e-6);
}

TEST(PaperRelative, FirstLinkConvergesToThePlaneOfAccelerationAndHeading) {
  // Proposition 1/2: q_1 → the plane spanned by ÿ_d - g e3 and s_d = -e2.
  const ScenarioRun r = run_scenario("paper-relative-n4");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const std::size_t k = r.rows.size() - 1;
  Vec3 d[3];
  paper_reference()->evaluate(r.t(k), 2, d);
  const Vec3 normal = (d[2] - 9.81 * e3).cross(-e2).normalized();
  EXPECT_LT(std::abs(r.vec(k, "q1").dot(normal)), 1e-6);
}

TEST(PaperInertial, ResultantOfMuIsFdAtEveryInstant) {
  // (22): Σ μ_i = F_d always, even while q_i ≠ q_id. (21) solves a 3×3 system whose
  // condition stays below ~10 here, so 1e-9 relative is ample for rounding.
  const ScenarioRun r = run_scenario("paper-inertial-n4");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t i = 1; i <= 4; ++i) sum += r.vec(k, "mu" + std::to_string(i));
    const Vec3 F_d = r.vec(k, "Fd");
    ASSERT_LT((sum - F_d).norm(), 1e-9 * F_d.norm()) << "t = " << r.t(k);
  }
}

TEST(PaperInertial, HeightTransientSmallerThanInRelativeMode) {
  // Remark 1 / Fig. 3(b): a better initial transient, especially in height (e3).
  const auto height_error = [](const ScenarioRun& r) {
    double m = 0.0;
    for (std::size_t k = 0; k < r.rows.size(); ++k)
      if (r.t(k) <= 3.0) m = std::max(m, std::abs(r.at(k, "y_z") - r.at(k, "yd_z")));
    return m;
  };
  const ScenarioRun rel = run_scenario("paper-relative-n4"),
                    iner = run_scenario("paper-inertial-n4");
  ASSERT_TRUE(rel.outcome.ok && iner.outcome.ok);
  EXPECT_LT(height_error(iner), height_error(rel));
}

TEST(PaperPendulum, LoadStaysAboveTheVehicleWithTheLinkInCompression) {
  // Remark 2 with the sign flipped: q_1·e3 < 0 (load above) and, the link being a
  // rigid rod, a negative tension, from 2 s on.
  const ScenarioRun r = run_scenario("paper-inverted-pendulum-n1");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    if (r.t(k) < 2.0) continue;
    ASSERT_LT(r.at(k, "q1_z"), 0.0) << "t = " << r.t(k);  // q_1·e3
    ASSERT_LT(r.at(k, "tension1"), 0.0) << "t = " << r.t(k);
  }
}

TEST(Hover, EquilibriumStaysExactlyWithConstantThrust) {
  // At the equilibrium every error is zero and stays so (to rounding), and the thrust
  // is the weight of vehicle and load, (m_1 + m_y) g.
  const ScenarioRun r =
      run_scenario("hover-equilibrium-n1", {"controller={type: relative, b1: [1, 0, 0]}"});
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const double weight = (0.755 + 0.4) * 9.81;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    for (const std::string& c : error_channels(r, true))
      ASSERT_LT(std::abs(r.at(k, c)), 1e-12) << c;
    ASSERT_NEAR(r.at(k, "f1"), weight, 1e-12 * weight) << "t = " << r.t(k);
  }
}

TEST(Feedforward, DroppingItLeavesAClearlyLargerError) {
  // Without ω̇_id and with Ω_c = Ω̇_c = 0 the errors do not converge on the paper's
  // moving trajectory: the residual over the last second must exceed the exact one
  // by at least three orders of magnitude.
  const ScenarioRun exact = run_scenario("paper-relative-n4");
  const ScenarioRun none = run_scenario("paper-relative-n4", {"controller.feedforward=none"});
  ASSERT_TRUE(exact.outcome.ok && none.outcome.ok);
  const double e_exact = exact.max_over("e_y", 9.0, 10.0), e_none = none.max_over("e_y", 9.0, 10.0);
  EXPECT_GT(e_none, 1e3 * e_exact) << e_none << " vs " << e_exact;
  EXPECT_GT(e_none, 1e-3);  // millimetres and more, visible in a plot
}

// ---- the shipped scenarios with real vehicles: what their headers state -------------

namespace {

double figure(const multilift::RunOutcome& o, const std::string& name) {
  for (const auto& [k, v] : o.diagnostics)
    if (k == name) return v;
  throw std::out_of_range("no diagnostic " + name);
}

bool has_line(const std::vector<std::string>& lines, const std::string& line) {
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

bool has_start(const std::vector<std::string>& lines, const std::string& start) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.starts_with(start); });
}

}  // namespace

TEST(RealVehicles, ThePaperRunOnRealRotorsIsLost) {
  // The header of paper-relative-n4-rotors: |e_y| = 175 m at 10 s, saturated throughout.
  const ScenarioRun r = run_scenario("paper-relative-n4-rotors");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  EXPECT_GT(r.at(r.rows.size() - 1, "e_y"), 100.0);
  for (int i = 1; i <= 4; ++i) {
    EXPECT_GT(figure(r.outcome, "saturation_time" + std::to_string(i)), 9.9);
    EXPECT_LT(figure(r.outcome, "min_tension" + std::to_string(i)), -10.0);
  }
  // And it says so: every vehicle at a limit throughout (10 s of 10 s), and commanding
  // thousands of N m of the 1.70 N m (√2 · 0.2 m · 6 N) its rotors make.
  for (int i = 1; i <= 4; ++i) {
    const std::string v = "vehicle " + std::to_string(i) + ": ";
    EXPECT_TRUE(has_line(r.outcome.warnings, v + "a rotor at its limit for 10 s of 10 s (100.0 %)"))
        << v;
    EXPECT_TRUE(has_start(r.outcome.warnings, v + "moment commanded up to |M| = ")) << v;
    EXPECT_GT(figure(r.outcome, "peak_M_command" + std::to_string(i)), 1000.0);
  }
}

TEST(RealVehicles, FromTheFormationTheRotorsConverge) {
  // rotors-relative-n4: saturated only in the first 0.3 s, tensions positive, and
  // |e_y| = 2.6e-3 m at 10 s.
  const ScenarioRun r = run_scenario("rotors-relative-n4");
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  EXPECT_LT(r.at(r.rows.size() - 1, "e_y"), 3e-3);
  // Saturated for 0.276, 0.198, 0.276 and 0.082 s of 10 s (at most 2.8 %): below the 5 %
  // that warns (saturation_warning_share), so no saturation line. The initial attitude
  // errors do command 3.2-5.0 N m of the 1.70 N m the rotors make: a line per vehicle
  // for that, and nothing else.
  ASSERT_EQ(r.outcome.warnings.size(), 4u);
  for (int i = 1; i <= 4; ++i) {
    const double share = figure(r.outcome, "saturation_time" + std::to_string(i)) / 10.0;
    EXPECT_GT(share, 0.005);
    EXPECT_LT(share, 0.03);
    EXPECT_TRUE(has_start(r.outcome.warnings,
                          "vehicle " + std::to_string(i) + ": moment commanded up to |M| = "));
  }
  for (int i = 1; i <= 4; ++i) {
    EXPECT_LT(r.max_over("saturated" + std::to_string(i), 0.3, 10.0), 0.5);
    EXPECT_GT(figure(r.outcome, "min_tension" + std::to_string(i)), 0.0);
  }
}

TEST(RealVehicles, ModerateTurbulenceIsHeldWithTheRecommendedSettings) {
  // realistic-relative-n4 (cables, k_q = 7, k_omega = 3, integral terms): within 1.13 m
  // of y_d for seeds 1-10, as its header says; seed 9 comes closest. The paper's law
  // with the same gains (controller.integral null) loses seed 9 (|e_y| > 10 m at 10 s)
  // and holds seed 5 (within 1 m).
  const ScenarioRun held =
      run_scenario("realistic-relative-n4", {"sensing.seed=9", "environment.seed=9"});
  ASSERT_TRUE(held.outcome.ok) << held.outcome.error;
  EXPECT_LT(held.max_over("e_y", 0.0, 10.0), 1.15);
  const ScenarioRun lost =
      run_scenario("realistic-relative-n4",
                   {"controller.integral=null", "sensing.seed=9", "environment.seed=9"});
  EXPECT_GT(lost.at(lost.rows.size() - 1, "e_y"), 10.0);
  const ScenarioRun plain =
      run_scenario("realistic-relative-n4",
                   {"controller.integral=null", "sensing.seed=5", "environment.seed=5"});
  EXPECT_LT(plain.max_over("e_y", 0.0, 10.0), 1.0);
}

TEST(RealVehicles, LightTurbulenceIsRiddenOut) {
  // realistic-relative-n4-light: within 0.60 m of y_d for seeds 1-10; three checked.
  for (const char* seed : {"1", "6", "8"}) {
    const ScenarioRun r = run_scenario(
        "realistic-relative-n4-light",
        {std::string("sensing.seed=") + seed, std::string("environment.seed=") + seed});
    ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
    EXPECT_LT(r.max_over("e_y", 0.0, 10.0), 0.6) << "seed " << seed;
  }
}

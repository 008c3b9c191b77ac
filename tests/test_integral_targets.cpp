// What the integral terms of docs/model.md §17 are for, on a point load: the paper's
// four vehicles (relative formation, full model, the gains of paper-relative-n4)
// hovering where they start, against the steady disturbances of
// realistic-relative-n4-light taken one at a time with nothing random left (no
// turbulence, no sensing noise, no rotors): a constant mean wind through drag, and a
// payload-mass error. Without the terms each leaves a steady offset; with them, at their
// defaults, the load settles on the reference. And where nothing disturbs the load and
// the law starts on its reference, the terms change nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "scenario_run.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

// A hover at payload.position (1, 0, 0), where the paper's run starts, for 60 s.
std::vector<std::string> hover(std::vector<std::string> more) {
  std::vector<std::string> sets = {"duration=60", "reference.type=hover"};
  sets.insert(sets.end(), more.begin(), more.end());
  return sets;
}

std::vector<std::string> with_integral(std::vector<std::string> sets) {
  sets.push_back("controller.integral={}");  // the defaults of §17
  return sets;
}

// The decay rate of |e_y| over [t0, t1]: the least-squares slope of -ln|e_y| against t.
double decay_rate(const ScenarioRun& r, double t0, double t1) {
  double n = 0, st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const double t = r.t(k), e = r.at(k, "e_y");
    if (t < t0 || t > t1 || !(e > 0)) continue;
    const double l = std::log(e);
    n += 1;
    st += t;
    sl += l;
    stt += t * t;
    stl += t * l;
  }
  return -(n * stl - st * sl) / (n * stt - st * st);
}

double final_error(const ScenarioRun& r) {
  return r.at(r.rows.size() - 1, "e_y");
}

// The wind and drag of realistic-relative-n4-light, without its turbulence.
const char* const wind_and_drag =
    "environment={wind: {mean: [3, 0, 0]}, drag: {payload: {linear: 0.0, quadratic: 0.01}, "
    "vehicles: {linear: 0.1, quadratic: 0.03}}}";

}  // namespace

// (a) A 3 m/s mean wind along e1, through drag on the load and the vehicles. Without the
// terms the drag leaves the load 0.237 m off (as run, steady from 10 s on); the bound
// 1e-2 m is far below that, so the test fails if the wind stops reaching the load. With
// them |e_y| decays at 0.166/s (fit over 20-60 s, as run; the same rate as against the
// constant force of tests/test_controller.cpp) to 7.4e-6 m at 60 s: the target 1e-4 m
// leaves a factor 13, about 16 s of the decay. The fitted rate is only asked to be
// above 0.1/s, which would still bring 0.237 m below 1e-4 m by 60 s plus the transient.
TEST(IntegralTargets, AMeanWindWithDragLeavesNoOffsetWithIntegralTerms) {
  const ScenarioRun without = run_scenario("paper-relative-n4", hover({wind_and_drag}));
  const ScenarioRun with = run_scenario("paper-relative-n4", with_integral(hover({wind_and_drag})));
  ASSERT_FALSE(without.rows.empty());
  ASSERT_FALSE(with.rows.empty());
  const double rate = decay_rate(with, 20.0, 60.0);
  const std::size_t last = with.rows.size() - 1;
  std::printf(
      "wind: |e_y| at 60 s %.3e m without, %.3e m with (decay %.3f/s); Dhat_y "
      "(%.4f, %.4f, %.4f) N\n",
      final_error(without), final_error(with), rate, with.at(last, "Dhat_y_x"),
      with.at(last, "Dhat_y_y"), with.at(last, "Dhat_y_z"));
  EXPECT_GT(final_error(without), 1e-2);
  EXPECT_LE(final_error(with), 1e-4);
  EXPECT_GT(rate, 0.1);
  // The wind pushes along +e1: so does the force the estimate takes up.
  EXPECT_GT(with.at(last, "Dhat_y_x"), 0.0);
}

// (b) The controller believes the load 20 % lighter than it is (0.32 kg of 0.4 kg).
// Without the terms the load sags 9.6e-3 m (as run, steady from 10 s on): the bound
// 5e-3 m is half of it. With them |e_y| is 5.6e-6 m at 60 s (decaying at 0.17/s), the
// target 1e-4 m a factor 18 above; the estimate takes up the weight the law does not
// know, (m_0 - m̂_0) g e3 = 0.7848 N down, within 1.6e-4 N at 60 s (the same decay): the
// bound 1e-3 N leaves a factor 6.
TEST(IntegralTargets, APayloadMassErrorLeavesNoSagWithIntegralTerms) {
  const char* const lighter = "controller.estimates.payload_mass=0.32";
  const ScenarioRun without = run_scenario("paper-relative-n4", hover({lighter}));
  const ScenarioRun with = run_scenario("paper-relative-n4", with_integral(hover({lighter})));
  ASSERT_FALSE(without.rows.empty());
  ASSERT_FALSE(with.rows.empty());
  const std::size_t last = with.rows.size() - 1;
  const Vec3 weight(0.0, 0.0, (0.4 - 0.32) * 9.81);
  std::printf(
      "mass error: |e_y| at 60 s %.3e m without, %.3e m with (decay %.3f/s); "
      "|Dhat_y - (m - m_hat) g e3| %.2e N\n",
      final_error(without), final_error(with), decay_rate(with, 20.0, 60.0),
      (with.vec(last, "Dhat_y") - weight).norm());
  EXPECT_GT(final_error(without), 5e-3);
  EXPECT_LE(final_error(with), 1e-4);
  EXPECT_LT((with.vec(last, "Dhat_y") - weight).norm(), 1e-3);
}

// (c) No disturbance and exact estimates: the terms' rates (17.1), (17.3) are driven by
// the errors, so on a run that starts on its reference they stay at rounding and the
// run is the one without them. The start: the paper's vehicles at rest with their links
// vertical (formation φ_d = 0), R_i = R_id = I (b_1i = e1), hovering where they are — an
// equilibrium of the closed loop, where the errors are rounding (|e_y| up to 2e-16 m as
// run). Measured over the paper's 10 s: the estimates stay below 3.5e-15 N and every
// logged column agrees with the run without the terms to 1.1e-14 (the energy, of
// 22 J); the bounds 1e-12 leave a factor 90 for rounding that differs between builds.
//
// On the paper's own run, which starts 1 m off its reference with the links 50° off
// their formation, the errors are not zero and the estimates move: the terms do change
// that run (measured |Dhat_y| = 0.87 N at 10 s, |e_y| 0.195 m against 1e-10 m without),
// as they change any run with a transient.
TEST(IntegralTargets, WithoutDisturbanceTheTermsChangeNothingOnTheReference) {
  std::vector<std::string> rest = {
      "reference.type=hover", "controller.b1=[1, 0, 0]",
      "controller.formation=[{theta: 0, phi: 0}, {theta: 0, phi: 0}, {theta: 0, phi: 0}, "
      "{theta: 0, phi: 0}]"};
  for (int i = 1; i <= 4; ++i)
    rest.push_back("vehicles." + std::to_string(i) + ".link_direction=[0, 0, 1]");
  const ScenarioRun without = run_scenario("paper-relative-n4", rest);
  const ScenarioRun with = run_scenario("paper-relative-n4", with_integral(rest));
  ASSERT_EQ(without.rows.size(), with.rows.size());
  ASSERT_EQ(without.rows.size(), 1001u);
  double diff = 0.0, dhat = 0.0;
  std::string worst;
  for (std::size_t c = 0; c < without.columns.size(); ++c) {
    const std::size_t cw = with.column(without.columns[c]);
    for (std::size_t k = 0; k < without.rows.size(); ++k) {
      const double d = std::abs(without.rows[k][c] - with.rows[k][cw]);
      if (d > diff) diff = d, worst = without.columns[c];
    }
  }
  std::size_t estimates = 0;
  for (std::size_t c = 0; c < with.columns.size(); ++c)
    if (with.columns[c].rfind("Dhat", 0) == 0) {
      ++estimates;
      for (const auto& row : with.rows) dhat = std::max(dhat, std::abs(row[c]));
    }
  std::printf("at rest: largest difference %.2e (%s), largest estimate %.2e N\n", diff,
              worst.c_str(), dhat);
  EXPECT_EQ(estimates, 15u);  // Dhat_y and Dhat1..4, three components each
  EXPECT_LE(diff, 1e-12) << worst;
  EXPECT_LE(dhat, 1e-12);

  // The contrast: the paper's run itself, with its initial error.
  const ScenarioRun paper = run_scenario("paper-relative-n4", with_integral({}));
  EXPECT_GT(paper.vec(paper.rows.size() - 1, "Dhat_y").norm(), 0.1);
}

// (a) and (b) on realistic-relative-n4-light itself, its turbulence, sensing noise and
// rotors switched off, its 200 Hz hold kept, hovering where it starts (at rest). Its
// attitude gains (k_R = 0.74, k_Omega = 0.4: a 15 rad/s roll loop, the paper's is 40)
// make the links slower, and the default integral gains diverge on it (as run: the
// state is no longer finite at 14.3 s in the wind, at 6.3 s with the mass error).
// Integral gains that hold, from a trial grid h_y ∈ {0.9, 1.8, 3.6} × h_q ∈ {3, 6, 12,
// 48} over 100 s in the wind: h_y = 1.8 (half the default) with h_q = 6 (a quarter);
// h_q = 12 diverges with it, h_y = 3.6 swings by 0.2 m or diverges, h_y = 0.9 is slower
// (7.7e-5 m at 100 s). With them, as run at 90 s: the wind leaves 2.2e-6 m (0.31 m
// without), the mass error 9.3e-6 m (6.7e-3 m without); the target 1e-4 m is a factor 10
// above the slower. The offsets without are bounded below at half of what is measured.
TEST(IntegralTargets, TheRealisticScenarioHoldsWithSlowerIntegralGains) {
  std::vector<std::string> quiet = {"duration=90", "reference.type=hover",
                                    "payload.velocity=[0, 0, 0]", "sensing=null",
                                    "environment.wind.turbulence=null"};
  for (int i = 1; i <= 4; ++i) quiet.push_back("vehicles." + std::to_string(i) + ".rotors=null");
  struct Case {
    const char* what;
    const char* drop;  // the other disturbance, switched off
    double without_at_least;
  };
  for (const Case& c : {Case{"wind", "controller.estimates=null", 0.15},
                        Case{"mass error", "environment=null", 3e-3}}) {
    std::vector<std::string> sets = quiet;
    sets.push_back(c.drop);
    sets.push_back("controller.integral=null");
    const ScenarioRun without = run_scenario("realistic-relative-n4-light", sets);
    sets.back() = "controller.integral={h_y: 1.8, h_q: 6}";
    const ScenarioRun with = run_scenario("realistic-relative-n4-light", sets);
    sets.pop_back();  // the scenario's own, recommended integral terms
    const ScenarioRun own = run_scenario("realistic-relative-n4-light", sets);
    std::printf("realistic, %s: |e_y| at 90 s %.3e m with its own integral terms (decay "
                "%.3f/s over 40-90 s)\n",
                c.what, final_error(own), decay_rate(own, 40.0, 90.0));
    ASSERT_FALSE(without.rows.empty()) << c.what;
    ASSERT_TRUE(with.outcome.ok) << c.what << ": " << with.outcome.error;
    std::printf(
        "realistic, %s: |e_y| at 90 s %.3e m without, %.3e m with h_y 1.8, h_q 6 "
        "(decay %.3f/s over 40-90 s)\n",
        c.what, final_error(without), final_error(with), decay_rate(with, 40.0, 90.0));
    EXPECT_GT(final_error(without), c.without_at_least) << c.what;
    EXPECT_LE(final_error(with), 1e-4) << c.what;
    // The recommended terms of the scenario (h_y 0.15, h_q 1, for the turbulent Monte
    // Carlo) converge, but slowly (measured 0.007/s in both cases): docs/model.md §17.
    EXPECT_GT(decay_rate(own, 40.0, 90.0), 0.0) << c.what;
    EXPECT_LT(decay_rate(own, 40.0, 90.0), 0.02) << c.what;
  }
}

// (17.4) Every estimate stays within its bound at every logged row, through the
// Simulator's steps, however the bound is met: a force on the load beyond a small
// `limit` (the links' estimates swing along the bound while the links move), the same
// at a hover sampled at 100 Hz and held (each period integrates the rate of its sample),
// and the rigid body's three kinds with both bounds. Before the estimates were put back
// onto their bound after each step, the largest |Dhat| was 0.078 N against 0.01 N,
// 1.49 N against 1 N and 0.015 against 0.001. The bound here is the limit to 1e-14
// relative: the scaling back rounds each coordinate to within an ulp (2.2e-16 of it). Every
// estimate must reach its bound (within 1e-6), or the test would prove nothing. Each run
// warns that an estimate was held at its bound; the shipped realistic run, whose
// estimates stay inside, does not.
TEST(IntegralTargets, EveryEstimateStaysWithinItsBoundAtEveryRow) {
  struct Case {
    std::string name;
    std::vector<std::string> sets;
    double limit, limit_R0;
  };
  const std::vector<Case> cases = {
      {"paper-relative-n4",
       {"duration=3", "payload.external_force=[2, -1, 1.5]", "controller.integral.limit=0.01"},
       0.01,
       0.0},
      {"paper-relative-n4",
       {"duration=5", "reference={type: hover, point: [0, 0, 0]}", "payload.position=[0, 0, 0]",
        "payload.external_force=[2, -1, 1.5]", "controller.rate=100",
        "controller.integral.limit=1"},
       1.0,
       0.0},
      {"rigid-triangle-n3",
       {"duration=3", "payload.external_force=[0.8, -0.5, 0.6]", "controller.integral.limit=0.001",
        "controller.integral.limit_R0=0.001"},
       0.001,
       0.001}};
  for (const Case& c : cases) {
    const ScenarioRun r = run_scenario(c.name, c.sets);
    ASSERT_TRUE(r.outcome.ok) << c.name << ": " << r.outcome.error;
    std::vector<std::pair<std::string, double>> estimates = {{"Dhat_y", c.limit}};
    if (c.limit_R0 > 0.0) estimates.push_back({"Dhat_R0", c.limit_R0});
    for (std::size_t i = 1; i <= r.scenario.vehicles.size(); ++i)
      estimates.push_back({"Dhat" + std::to_string(i), c.limit});
    for (const auto& [name, limit] : estimates) {
      double largest = 0.0;
      for (std::size_t k = 0; k < r.rows.size(); ++k)
        largest = std::max(largest, r.vec(k, name).norm());
      std::printf("%s %s: largest |%s| %.17g against %g\n", c.name.c_str(), c.sets.back().c_str(),
                  name.c_str(), largest, limit);
      EXPECT_LE(largest, limit * (1.0 + 1e-14)) << c.name << " " << name;
      EXPECT_GE(largest, limit * (1.0 - 1e-6)) << c.name << " " << name;
    }
    const auto& w = r.outcome.warnings;
    const auto said = std::find_if(w.begin(), w.end(), [](const std::string& s) {
      return s.rfind(
                 "an integral estimate of the controller was held at its bound "
                 "(controller.integral.limit, or limit_R0) for ",
                 0) == 0;
    });
    ASSERT_NE(said, w.end()) << c.name;
    std::printf("  %s\n", said->c_str());
  }
  const ScenarioRun inside = run_scenario("realistic-relative-n4", {"duration=3"});
  for (const std::string& w : inside.outcome.warnings)
    EXPECT_EQ(w.find("integral estimate"), std::string::npos) << w;
}

// The disturbance observer of a point load (docs/model.md §18): its estimate F̂_y obeys
// the first-order law (18.3) whatever the closed loop does, because the rate of its
// state p̂ (18.2) is the rate (5) gives the momentum p (18.1) without a disturbance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"
#include "scenario_run.hpp"

namespace multilift {
namespace {

using testing::run_scenario;
using testing::ScenarioRun;

// The paper's four vehicles hovering at rest against a constant force on the load from
// t = 0: a step of the disturbance at t = 0, where the estimate starts at 0 (18.5).
std::vector<std::string> hover_against(const std::string& force, double bandwidth) {
  return {"reference.type=hover", "payload.velocity=[0, 0, 0]",
          "payload.external_force=" + force,
          "controller.disturbance_observer.bandwidth=" + std::to_string(bandwidth)};
}

// Least-squares slope of log|F - F̂| against t over [t0, t1]: -1/time constant.
double fitted_time_constant(const ScenarioRun& r, const Vec3& F, double t0, double t1) {
  double n = 0, st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const double t = r.t(k);
    if (t < t0 || t > t1) continue;
    const double l = std::log((F - r.vec(k, "Fhat_y")).norm());
    n += 1, st += t, sl += l, stt += t * t, stl += t * l;
  }
  const double slope = (n * stl - st * sl) / (n * stt - st * st);
  return -1.0 / slope;
}

TEST(LoadObserver, AStepForceIsEstimatedWithTheFirstOrderResponseOfItsBandwidth) {
  const Vec3 F(2.0, -1.0, 1.5);
  const double K = 5.0;
  std::vector<std::string> sets = hover_against("[2, -1, 1.5]", K);
  sets.push_back("duration=20");
  const ScenarioRun r = run_scenario("paper-relative-n4", sets);
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  // (18.3) holds exactly in continuous time; what is left is the integrator's error on
  // p̂ against p evaluated at the state (rkmk4, h = 1 ms: measured 2.7e-10 N over the
  // run against a 2.7 N step).
  double worst = 0.0;
  for (std::size_t k = 0; k < r.rows.size(); ++k)
    worst = std::max(worst, (r.vec(k, "Fhat_y") - (1.0 - std::exp(-K * r.t(k))) * F).norm());
  const double tau = fitted_time_constant(r, F, 0.2, 3.0);
  const std::size_t last = r.rows.size() - 1;
  std::printf("|Fhat - F(1 - exp(-Kt))| <= %.2e N; time constant %.6f s (1/K = %.6f s); "
              "|e_y(20 s)| = %.2e m\n",
              worst, tau, 1.0 / K, r.at(last, "e_y"));
  EXPECT_LT(worst, 1e-8);
  EXPECT_NEAR(tau, 1.0 / K, 0.05 / K);  // the 5 %; measured to 1e-6 of it
  // Fed forward in F_d (18.4), the estimated force leaves no offset: the load's loop
  // converges as without a disturbance once F̂_y = F (measured 3e-14 m at 20 s).
  EXPECT_LT(r.at(last, "e_y"), 1e-10);
  const ScenarioRun without = run_scenario(
      "paper-relative-n4", {"reference.type=hover", "payload.velocity=[0, 0, 0]",
                            "payload.external_force=[2, -1, 1.5]", "duration=20"});
  EXPECT_GT(without.at(without.rows.size() - 1, "e_y"), 0.1);
}

TEST(LoadObserver, RotorsAtTheirLimitsAreNotReadAsADisturbance) {
  // rotors-relative-n4's vehicles (6 N rotors) without motor lag, hovering against a
  // step: their rotors are at a limit throughout (the run is lost, which is not what is
  // tested). The observer takes the thrust the mixer gives the rotors, which without lag
  // is the plant's, so the first-order law still holds to the integrator's error; with
  // the commanded thrust it would read the thrust cut off as a force on the load.
  const Vec3 F(2.0, -1.0, 1.5);
  const double K = 5.0;
  // From the scenario's own start (moving at ẏ_d(0) of its reference), which the
  // rotors cannot stop within their limits.
  std::vector<std::string> sets = {"reference.type=hover", "payload.external_force=[2, -1, 1.5]",
                                   "controller.disturbance_observer.bandwidth=5", "duration=5"};
  for (int i = 1; i <= 4; ++i)
    sets.push_back("vehicles." + std::to_string(i) + ".rotors.time_constant=0");
  const ScenarioRun r = run_scenario("rotors-relative-n4", sets);
  double worst = 0.0, saturated = 0.0;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    worst = std::max(worst, (r.vec(k, "Fhat_y") - (1.0 - std::exp(-K * r.t(k))) * F).norm());
    bool any = false;
    for (int i = 1; i <= 4; ++i) any |= r.at(k, "saturated" + std::to_string(i)) != 0.0;
    saturated += any;
  }
  saturated /= static_cast<double>(r.rows.size());
  std::printf("rotors at a limit %.0f %% of the rows; |Fhat - F(1 - exp(-Kt))| <= %.2e N\n",
              100.0 * saturated, worst);
  EXPECT_GT(saturated, 0.5);
  // Measured 3.7e-7 N against the 2.7 N step, through loads swinging far off.
  EXPECT_LT(worst, 1e-5);
}

TEST(LoadObserver, ASlackCablesVehicleIsLeftOutOfTheModel) {
  // Vehicle 1 on a cable that starts slack (0.45 of its 0.6 m): until it snaps taut its
  // vehicle is not the load's, and (5) without it is exact, so the first-order law holds
  // (measured 1.3e-10 N). The snaps are impulses on the load, which the momentum (18.1)
  // sees as a force: after the last one the estimate's error decays at the bandwidth.
  const Vec3 F(2.0, -1.0, 1.5);
  const double K = 5.0;
  std::vector<std::string> sets = hover_against("[2, -1, 1.5]", K);
  sets.push_back("duration=3");
  sets.push_back("vehicles.1.link={type: cable, distance: 0.45}");
  const ScenarioRun r = run_scenario("paper-relative-n4", sets);
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  double first_taut = 1e9, last_event = 0.0;
  for (const CableEvent& e : r.outcome.cable_events) {
    if (e.taut) first_taut = std::min(first_taut, e.t);
    last_event = std::max(last_event, e.t);
  }
  ASSERT_LT(first_taut, 1.0);
  ASSERT_LT(last_event, 1.5);
  double before = 0.0, e_last = 0.0, e_end = 0.0, t_last = 0.0, t_end = 0.0;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const double t = r.t(k);
    const double e = (r.vec(k, "Fhat_y") - (1.0 - std::exp(-K * t)) * F).norm();
    if (t < first_taut) before = std::max(before, e);
    if (t >= last_event + 0.5 && t_last == 0.0) t_last = t, e_last = e;
    t_end = t, e_end = e;
  }
  const double rate = std::log(e_last / e_end) / (t_end - t_last);
  std::printf("slack until %.4f s: error <= %.2e N; after the last event (%.4f s) it decays "
              "at %.4f/s\n",
              first_taut, before, last_event, rate);
  EXPECT_LT(before, 1e-8);
  EXPECT_NEAR(rate, K, 0.05 * K);
}

TEST(LoadObserver, UnderAZeroOrderHoldTheResponseIsThatOfTheSampledObserver) {
  // Held over T = 5 ms (200 Hz), the rate of p̂ is a forward-Euler step of (18.3): the
  // error F - F̂ shrinks by 1 - K T per sample, a time constant -T/ln(1 - K T) =
  // 0.19749 s for 1/K = 0.2 s, plus K ∫ (τ(t) - τ(t_k)) dt per period from the part of
  // the rate (18.2) that moves within a period with the state. A step of the force on a
  // hover that has settled (no motion but the one the step causes) keeps that part small.
  const double K = 5.0, T = 1.0 / 200.0;
  Scenario s = load_scenario_file(
      testing::scenario_path("paper-relative-n4"),
      {"reference.type=hover", "payload.velocity=[0, 0, 0]", "controller.rate=200",
       "controller.disturbance_observer.bandwidth=5", "duration=40"});
  Simulator sim(s);
  for (int k = 0; k < 20000; ++k) ASSERT_TRUE(sim.step());  // 20 s: |e_y| ~ 1e-13 m
  const std::size_t c = sim.schema().column("Fhat_y_x");
  const Vec3 F(0.2, -0.1, 0.15);
  sim.applied_forces().set(F, std::vector<Vec3>(4, Vec3::Zero()));
  const double t0 = sim.time();
  double n = 0, st = 0, sl = 0, stt = 0, stl = 0, worst = 0.0;
  for (int k = 1; k <= 1000; ++k) {  // 1 s, sampled at the holds' boundaries
    ASSERT_TRUE(sim.step());
    if (k % 5 != 0) continue;
    const std::span<const double> row = sim.sample();
    const Vec3 F_hat(row[c], row[c + 1], row[c + 2]);
    const double t = sim.time() - t0, e = (F - F_hat).norm();
    const double sampled = F.norm() * std::pow(1.0 - K * T, std::round(t / T));
    worst = std::max(worst, std::abs(e - sampled) / F.norm());
    const double l = std::log(e);
    n += 1, st += t, sl += l, stt += t * t, stl += t * l;
  }
  const double tau = -1.0 / ((n * stl - st * sl) / (n * stt - st * st));
  const double sampled = -T / std::log(1.0 - K * T);
  std::printf("time constant %.5f s (sampled observer %.5f s, 1/K %.5f s); |e - (1-KT)^k| <= "
              "%.2e of |F|\n",
              tau, sampled, 1.0 / K, worst);
  EXPECT_NEAR(tau, 1.0 / K, 0.05 / K);  // the 5 %
  // The motion within a period leaves the response within 1 % of |F| of the sampled
  // observer's at every sample.
  EXPECT_LT(worst, 1e-2);
}

TEST(LoadObserver, WithoutADisturbanceTheEstimateStaysZeroAndChangesNothing) {
  // The paper's run, moving from t = 0 (ẏ(0) = 1.6 m/s): p̂ starts at p(0) (18.5), so
  // F̂_y starts at 0, and with the true model it stays within the integrator's error
  // (measured 6.8e-10 N); the trajectory moves by what that estimate does (3.5e-8 m,
  // through the run's 266 rad/s body rates).
  const ScenarioRun paper = run_scenario("paper-relative-n4");
  const ScenarioRun with =
      run_scenario("paper-relative-n4", {"controller.disturbance_observer.bandwidth=5"});
  ASSERT_EQ(with.rows.size(), paper.rows.size());
  double F_hat = 0.0, dy = 0.0;
  for (std::size_t k = 0; k < with.rows.size(); ++k) {
    F_hat = std::max(F_hat, with.vec(k, "Fhat_y").norm());
    dy = std::max(dy, (with.vec(k, "y") - paper.vec(k, "y")).norm());
  }
  std::printf("|Fhat_y| <= %.2e N, |y - y_paper| <= %.2e m\n", F_hat, dy);
  EXPECT_EQ(with.vec(0, "Fhat_y").norm(), 0.0);
  EXPECT_LT(F_hat, 1e-8);
  EXPECT_LT(dy, 1e-6);
}

TEST(LoadObserver, APayloadMassErrorIsEstimatedAsTheMissingWeight) {
  // Believed 0.32 kg of the true 0.4 kg: at rest (5) with the believed masses leaves
  // (m_y - m̂_y) g e3 = 0.08 × 9.81 N along e3 unexplained, which F̂_y converges to and
  // F_d then carries.
  const ScenarioRun r = run_scenario(
      "paper-relative-n4", {"reference.type=hover", "payload.velocity=[0, 0, 0]",
                            "controller.estimates.payload_mass=0.32", "duration=20",
                            "controller.disturbance_observer.bandwidth=5"});
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  const std::size_t last = r.rows.size() - 1;
  const Vec3 expected = (0.4 - 0.32) * 9.81 * Vec3::UnitZ();
  std::printf("|Fhat - dm g e3| = %.2e N, |e_y| = %.2e m\n",
              (r.vec(last, "Fhat_y") - expected).norm(), r.at(last, "e_y"));
  EXPECT_LT((r.vec(last, "Fhat_y") - expected).norm(), 1e-9);
  EXPECT_LT(r.at(last, "e_y"), 1e-9);
}

TEST(LoadObserver, AResetOrANewStateStartsTheEstimateAtZero) {
  Scenario s = load_scenario_file(testing::scenario_path("paper-relative-n4"),
                                  {"controller.disturbance_observer.bandwidth=5"});
  Simulator sim(s);
  const FactorBlock* observer = sim.model().space().find("observer");
  ASSERT_NE(observer, nullptr);
  const auto p_hat = [&](const State& x) {
    return Vec3(x.data()[observer->x], x.data()[observer->x + 1], x.data()[observer->x + 2]);
  };
  // p(0) = M_q ẏ(0) with the paper's masses: ẏ(0) = 0 in the scenario, so a velocity
  // is given here, (1.6, 0.08, 0) m/s, the reference's.
  State x0 = sim.state();
  x0.y_dot() = Vec3(1.6, 0.08, 0.0);
  sim.start_controller_states(x0);
  sim.set_state(x0);
  const Vec3 p0 = p_hat(sim.state());
  EXPECT_GT(p0.norm(), 1.0);
  for (int k = 0; k < 200; ++k) sim.step();
  EXPECT_NE(p_hat(sim.state()), p0);
  // reset() goes back to the scenario's state, at rest: p̂ = p = 0.
  sim.reset();
  EXPECT_EQ(p_hat(sim.state()).norm(), 0.0);
}

}  // namespace
}  // namespace multilift

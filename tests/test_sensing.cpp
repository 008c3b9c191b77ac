// Sensing: the statistics of the noise the controller sees, its independence across
// vehicles and parts, the delay, and runs that repeat to the bit for a seed
// (docs/model.md §11).
#include <gtest/gtest.h>

#include <cmath>

#include "multilift/control/controllers.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "multilift/sim/sensing.hpp"
#include "multilift/sim/simulator.hpp"
#include "support.hpp"

namespace multilift {
namespace {

// A law that keeps what it was shown.
class Recorder final : public InputSource {
 public:
  void evaluate(double, const State& x, Inputs&) override { seen = x; }
  State seen;
};

struct Moments {
  double n = 0.0, sum = 0.0, sum2 = 0.0;
  void add(double v) {
    n += 1.0;
    sum += v;
    sum2 += v * v;
  }
  double mean() const { return sum / n; }
  double stddev() const { return std::sqrt(sum2 / n - mean() * mean()); }
};

// Over N independent normal draws of standard deviation σ, the sample mean has
// standard error σ/√N and the sample standard deviation about σ/√(2N); both must be
// within 3 of them (a 0.3 % chance each of a false alarm, for a fixed seed).
void expect_normal(const Moments& m, double sigma, const char* what) {
  const double N = m.n;
  EXPECT_LT(std::abs(m.mean()), 3.0 * sigma / std::sqrt(N)) << what;
  EXPECT_LT(std::abs(m.stddev() - sigma), 3.0 * sigma / std::sqrt(2.0 * N)) << what;
}

TEST(Sensing, NoiseHasTheStatedMeanAndDeviation) {
  const std::size_t n = 2, N = 100000;
  const double rate = 200.0;
  SensingSpec spec;
  spec.noise = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06};
  spec.seed = 11;
  auto recorder = std::make_unique<Recorder>();
  Recorder& r = *recorder;
  Sensor sensor(std::move(recorder), spec, rate, 1e-3, nullptr);
  const State x = testing::spinning_state(n);
  Inputs u(n);
  Moments y[3], y_dot[3], q[2], omega[2], R[3], Omega[3];
  double cross = 0.0;  // Σ of the products of the two vehicles' Ω noise (x axis)
  for (std::size_t k = 0; k < N; ++k) {
    sensor.evaluate(static_cast<double>(k) / rate, x, u);
    const State& m = r.seen;
    for (int a = 0; a < 3; ++a) {
      y[a].add(m.y()[a] - x.y()[a]);
      y_dot[a].add(m.y_dot()[a] - x.y_dot()[a]);
    }
    // Vehicle 0: the link turned about an axis normal to q; its two components in a
    // basis of the tangent plane. exp(v̂) q with v ⊥ q turns q by |v| toward v × q.
    const Vec3 q0 = x.q(0), qm = m.q(0);
    const Vec3 t1 = q0.cross(e1).normalized(), t2 = q0.cross(t1);
    const double angle = std::acos(std::clamp(q0.dot(qm), -1.0, 1.0));
    const Vec3 along = (qm - q0.dot(qm) * q0).normalized() * angle;
    q[0].add(along.dot(t1));
    q[1].add(along.dot(t2));
    // ω: noise projected normal to the measured link; with σ_q small the projection
    // is onto nearly the same plane, so test its two tangent components.
    const Vec3 dw = m.omega(0) - x.omega(0);
    const Vec3 u1 = qm.cross(e1).normalized(), u2 = qm.cross(u1);
    omega[0].add(dw.dot(u1));
    omega[1].add(dw.dot(u2));
    const Vec3 dR = log_so3(x.R(0).transpose() * m.R(0));
    const Vec3 dW = m.Omega(0) - x.Omega(0);
    for (int a = 0; a < 3; ++a) {
      R[a].add(dR[a]);
      Omega[a].add(dW[a]);
    }
    cross += dW.x() * (m.Omega(1) - x.Omega(1)).x();
  }
  for (int a = 0; a < 3; ++a) {
    expect_normal(y[a], 0.01, "y");
    expect_normal(y_dot[a], 0.02, "y_dot");
    expect_normal(R[a], 0.05, "R");
    expect_normal(Omega[a], 0.06, "Omega");
  }
  for (int a = 0; a < 2; ++a) {
    expect_normal(q[a], 0.03, "q");
    // The projection onto the measured link's plane differs from the true one by
    // angles of σ_q, which changes the spread by O(σ_q²) ≈ 1e-3 relative: far below
    // the 3/√(2N) ≈ 7e-3 allowed.
    expect_normal(omega[a], 0.04, "omega");
  }
  // Independent vehicles: the sample correlation of two independent series has
  // standard error 1/√N.
  EXPECT_LT(std::abs(cross / N) / (0.06 * 0.06), 3.0 / std::sqrt(double(N)));
}

TEST(Sensing, AnUpdateEvaluatedTwiceSeesTheSameNoise) {
  SensingSpec spec;
  spec.noise.y = 0.1;
  auto recorder = std::make_unique<Recorder>();
  Recorder& r = *recorder;
  Sensor sensor(std::move(recorder), spec, 100.0, 1e-3, nullptr);
  const State x = testing::spinning_state(1);
  Inputs u(1);
  sensor.evaluate(0.37, x, u);
  const Vec3 first = r.seen.y();
  sensor.evaluate(0.12, x, u);
  sensor.evaluate(0.37, x, u);
  EXPECT_EQ(r.seen.y(), first);
}

TEST(Sensing, TheDelayedStateIsTheOneOfThatManyStepsBefore) {
  const State x0 = testing::spinning_state(1);
  StateHistory h(3, x0);
  State x = x0;
  for (int k = 1; k <= 10; ++k) {
    x.y() = Vec3(k, 0, 0);
    h.push(k * 1e-3, x);
  }
  EXPECT_EQ(h.at(10e-3 - 3e-3, 1e-3).y().x(), 7.0);
  EXPECT_EQ(h.at(10e-3, 1e-3).y().x(), 10.0);
  StateHistory early(5, x0);
  EXPECT_EQ(early.at(-4e-3, 1e-3).y(), x0.y());  // before t = 0: the initial state
}

std::string scenario(const std::string& sensing) {
  return "name: s\nduration: 1\npayload: {mass: 0.4, position: [0.1, 0, 0]}\n"
         "reference: {type: hover, point: [0, 0, 0]}\nvehicles:\n"
         "  - {mass: 0.755, inertia: [0.082, 0.0845, 0.1377], link_length: 1.0}\n"
         "controller: {type: relative, rate: 200, formation: [[0, 0, 1]]}\n" +
         sensing;
}

std::vector<double> final_state(const std::string& yaml) {
  Simulator sim(parse_scenario(yaml, "<sensing>"));
  EXPECT_TRUE(sim.run()) << sim.error();
  return {sim.state().data(), sim.state().data() + sim.state().space().coordinates()};
}

TEST(Sensing, TheSameSeedGivesTheSameRunAnotherSeedAnother) {
  const std::string noise = "sensing: {noise: {y: 0.01, q: 0.01, Omega: 0.02}, seed: ";
  EXPECT_EQ(final_state(scenario(noise + "4}\n")), final_state(scenario(noise + "4}\n")));
  EXPECT_NE(final_state(scenario(noise + "4}\n")), final_state(scenario(noise + "5}\n")));
  // A sensing section without noise or delay is no sensing at all.
  EXPECT_EQ(final_state(scenario("sensing: {seed: 9}\n")), final_state(scenario("")));
}

TEST(Sensing, ADelayChangesTheRunAndRepeats) {
  const std::string delay = "sensing: {delay: 0.003}\n";
  EXPECT_EQ(final_state(scenario(delay)), final_state(scenario(delay)));
  EXPECT_NE(final_state(scenario(delay)), final_state(scenario("")));
  EXPECT_EQ(final_state(scenario("sensing: {delay: 0}\n")), final_state(scenario("")));
}

// The law is shown the true state of the sample instant t_k (docs/model.md §11), or of
// t_k - delay, with the noise of update k: the command held from t_k is what a law of its
// own, behind a sensor of its own, commands from the state recorded at the end of the step
// that reached t_k (or delay/h steps earlier). Compared bit for bit: the same law on the
// same numbers gives the same numbers. A sample taken at a stage inside the step (at
// x_n + h K_3, not x_{n+1}) differs in every digit that the stage's error reaches.
TEST(Sensing, TheLawSeesTheStateOfTheSampleInstant) {
  for (const char* delay : {"", ", delay: 0.003"}) {
    const Scenario sc = parse_scenario(
        scenario("sensing: {noise: {y: 0.01, y_dot: 0.02, q: 0.01, omega: 0.02, R: 0.005, "
                 "Omega: 0.01}, seed: 3" +
                 std::string(delay) + "}\nlog: {every: 0.001}\n"),
        "<sensing>");
    Simulator sim(sc);
    std::vector<State> x{sim.state()};  // x[j]: the state at t_j = j h
    sim.on_step([&](const Simulator& s) { x.push_back(s.state()); });
    struct Rows final : SampleSink {
      std::vector<std::vector<double>> rows;
      void write(std::span<const double> r) override { rows.emplace_back(r.begin(), r.end()); }
    } rows;
    ASSERT_TRUE(sim.run(&rows)) << sim.error();
    const auto& columns = sim.schema().columns();
    const std::size_t f1 = std::find(columns.begin(), columns.end(), "f1") - columns.begin();
    ASSERT_LT(f1, columns.size());
    ASSERT_EQ(rows.rows.size(), x.size());
    SensingSpec undelayed = sc.sensing;
    const auto lag = static_cast<std::size_t>(std::llround(undelayed.delay / 1e-3));
    undelayed.delay = 0.0;
    Sensor sensor(
        make_controller(sc.controller, sim.model(), make_reference(sc.reference), false).inputs,
        undelayed, 200.0, 1e-3, nullptr);
    Inputs u(1);
    std::size_t samples = 0;
    for (std::size_t j = 0; j < x.size(); j += 5, ++samples) {  // 200 Hz: every 5 steps
      sensor.evaluate(static_cast<double>(j) * 1e-3, x[j >= lag ? j - lag : 0], u);
      EXPECT_EQ(rows.rows[j][f1], u.vehicles[0].f)
          << "delay '" << delay << "', t_k = " << j << " ms";
    }
    EXPECT_EQ(samples, 201u);  // t_k = 0, 5, ..., 1000 ms
  }
}

}  // namespace
}  // namespace multilift

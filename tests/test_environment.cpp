// The environment: the wind (mean, gusts, Dryden turbulence) at sampled instants, the
// drag and the measured force profiles against their formulas, the energy balance with
// all of them on, and a wind that does not depend on the integrator's step
// (docs/model.md §9).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "../src/sim/disturbances/dryden.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/format.hpp"
#include "scenario_run.hpp"

namespace multilift {
namespace {

struct Rows final : SampleSink {
  std::vector<std::vector<double>> rows;
  void write(std::span<const double> row) override { rows.emplace_back(row.begin(), row.end()); }
};

Scenario paper(const std::vector<std::string>& sets) {
  return load_scenario_file(testing::scenario_path("paper-relative-n4"), sets);
}

const char* gusty =
    "environment={wind: {mean: [2, -1, 0.5], gusts: [{start: 0.4, duration: 0.6, peak: [0, 3, "
    "-1]}]}, drag: {payload: {linear: 0.3, quadratic: 0.2}, vehicles: {linear: 0.05, "
    "quadratic: 0.1}}}";

Vec3 gusty_wind(double t) {
  Vec3 w(2, -1, 0.5);
  if (t > 0.4 && t < 1.0)
    w += 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * (t - 0.4) / 0.6)) * Vec3(0, 3, -1);
  return w;
}

Vec3 drag(double c1, double c2, const Vec3& v) {
  return -c1 * v - c2 * v.norm() * v;
}

TEST(Environment, WindAndDragAreTheirFormulasAtSampledInstants) {
  Simulator sim(paper({"duration=1.2", gusty}));
  const std::size_t wx = sim.schema().column("wind_x");
  ASSERT_LT(wx, sim.schema().width());
  for (int k = 0; k < 12; ++k) {
    sim.advance_to(0.1 * k);
    const auto row = sim.sample();
    const double t = sim.time();
    const Vec3 w = gusty_wind(t);
    const Vec3 logged(row[wx], row[wx + 1], row[wx + 2]);
    EXPECT_LT((logged - w).norm(), 1e-14) << "t = " << t;
    // The forces the sample used: drag on the load and on each vehicle, nothing else.
    const ExternalForces& F = sim.sampled_forces();
    const State& x = sim.state();
    EXPECT_LT((F.load - drag(0.3, 0.2, x.y_dot() - w)).norm(), 1e-13);
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_LT((F.vehicles[i] - drag(0.05, 0.1, vehicle_velocity(sim.model(), x, i) - w)).norm(),
                1e-13);
  }
}

TEST(Environment, TurbulenceIsTheDrydenProcessTurnedIntoTheWindAxes) {
  // u along the horizontal mean wind, v across it (e3 × u), w along e3; the same seed
  // and parameters as the generator on its own give the same numbers.
  Simulator sim(paper({"duration=1",
                       "environment={wind: {mean: [3, 4, 0], turbulence: {intensity: severe, "
                       "altitude: 20}}, drag: {payload: {linear: 0.1}}, seed: 17}"}));
  DrydenParameters p;
  dryden_low_altitude(TurbulenceIntensity::severe, 20.0, p.sigma, p.scale_length);
  p.airspeed = 5.0;
  p.grid_step = 0.01;
  p.seed = 17;
  DrydenTurbulence d(p);
  const Vec3 u(0.6, 0.8, 0.0), v = e3.cross(u);
  const std::size_t wx = sim.schema().column("wind_x");
  for (int k = 0; k <= 10; ++k) {
    sim.advance_to(0.1 * k);
    const auto row = sim.sample();
    const Vec3 g = d.at(sim.time());
    const Vec3 expected = Vec3(3, 4, 0) + g.x() * u + g.y() * v + g.z() * e3;
    EXPECT_LT((Vec3(row[wx], row[wx + 1], row[wx + 2]) - expected).norm(), 1e-14);
  }
}

TEST(Environment, TheWindDoesNotDependOnTheIntegratorStep) {
  const std::string wind =
      "environment={wind: {mean: [1, 0, 0], turbulence: {intensity: moderate}, gusts: [{start: "
      "0.1, duration: 0.3, peak: [0, 1, 0]}]}, drag: {payload: {quadratic: 0.1}}, seed: 5}";
  Rows coarse, fine;
  Simulator a(paper({"duration=0.5", "log.every=0.01", wind}));
  // A quarter of the step: k·h and 4k·(h/4) are the same double, so the instants are.
  Simulator b(paper({"duration=0.5", "log.every=0.01", "integrator.step=2.5e-4", wind}));
  ASSERT_TRUE(a.run(&coarse));
  ASSERT_TRUE(b.run(&fine));
  ASSERT_EQ(coarse.rows.size(), fine.rows.size());
  const std::size_t wx = a.schema().column("wind_x"), t = a.schema().column("t");
  for (std::size_t k = 0; k < coarse.rows.size(); ++k) {
    ASSERT_EQ(coarse.rows[k][t], fine.rows[k][t]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(coarse.rows[k][wx + c], fine.rows[k][wx + c]) << k;
  }
}

std::string write_profile(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(Environment, ForceProfilesAreInterpolatedLinearlyAndHeldOutside) {
  const std::string file =
      write_profile("multilift-profile.csv", "t, F_x, F_y, F_z\n0.2, 1, 0, 0\n0.6, 3, -2, 0.5\n");
  Simulator sim(paper(
      {"duration=1", "environment={forces: [{file: " + file + ", on: vehicle, vehicle: 3}]}"}));
  const struct {
    double t;
    Vec3 F;
  } expected[] = {{0.0, {1, 0, 0}},          {0.2, {1, 0, 0}},    {0.3, {1.5, -0.5, 0.125}},
                  {0.5, {2.5, -1.5, 0.375}}, {0.6, {3, -2, 0.5}}, {0.9, {3, -2, 0.5}}};
  for (const auto& e : expected) {
    sim.advance_to(e.t);
    sim.sample();
    EXPECT_LT((sim.sampled_forces().vehicles[2] - e.F).norm(), 1e-14) << "t = " << e.t;
    EXPECT_EQ(sim.sampled_forces().vehicles[1], Vec3::Zero());
    EXPECT_EQ(sim.sampled_forces().load, Vec3::Zero());
  }
}

TEST(Environment, BadForceProfilesNameTheFileAndLine) {
  const auto rejects = [](const std::string& text, const std::string& what) {
    const std::string file = write_profile("multilift-bad-profile.csv", text);
    try {
      Simulator sim(paper({"environment={forces: [{file: " + file + "}]}"}));
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("environment.forces.1.file"), std::string::npos);
    }
  };
  rejects("0, 1, 2\n", "multilift-bad-profile.csv:1: expected 4 numbers");
  rejects("0, 1, 2, 3\n1, 0, 0, x\n", "multilift-bad-profile.csv:2:");
  rejects("0, 1, 2, 3\n0, 0, 0, 0\n", "times must increase");
  rejects("0, 1, 2, nan\n", "finite");
  rejects("t, F_x, F_y, F_z\n", "no rows");
  EXPECT_THROW(Simulator(paper({"environment={forces: [{file: /nonexistent/f.csv}]}"})),
               std::invalid_argument);
}

// E(T) - E(0) - ∫ power dt over a 2 s drop at step h, relative to ∫ |power| dt.
double energy_mismatch(double h) {
  const std::string file = write_profile("multilift-energy-profile.csv",
                                         "0, 0, 0, 0\n0.4, 0.5, -0.2, 0.1\n1, 0, 0.3, 0\n");
  const Scenario s = load_scenario_file(
      testing::scenario_path("spinning-drop-n4"),
      {"duration=2", "integrator.step=" + std::to_string(h), "log.every=" + std::to_string(h),
       "environment={wind: {mean: [2, 0, 0], turbulence: {intensity: moderate}, gusts: [{start: "
       "0.2, duration: 0.4, peak: [0, 2, 0]}]}, drag: {payload: {linear: 0.2, quadratic: 0.1}, "
       "vehicles: {linear: 0.05, quadratic: 0.05}}, forces: [{file: " +
           file + "}], seed: 2}"});
  Simulator sim(s);
  Rows rows;
  EXPECT_TRUE(sim.run(&rows)) << sim.error();
  const std::size_t N = rows.rows.size() - 1, P = sim.schema().column("power"),
                    E = sim.schema().column("energy");
  EXPECT_EQ(N % 2, 0u);
  double W = rows.rows[0][P] + rows.rows[N][P], scale = 0.0;
  for (std::size_t k = 1; k < N; ++k) W += (k % 2 ? 4.0 : 2.0) * rows.rows[k][P];
  W *= h / 3.0;
  for (const auto& r : rows.rows) scale += std::abs(r[P]) * h;
  const double dE = rows.rows[N][E] - rows.rows[0][E];
  EXPECT_GT(std::abs(dE), 1.0);
  return (dE - W) / scale;
}

TEST(Environment, EnergyChangesByTheWorkOfInputsWindDragAndForces) {
  // The spinning drop (constant thrusts and moments) falling through turbulence and a
  // gust, with drag on every body and a measured force on the load: E(T) - E(0) must
  // equal the integral of the power column, which counts the drag and the profile.
  // The turbulence's knots (every 0.01 s), the gust's ends and the profile's rows fall on
  // even step boundaries, so each step and each Simpson pair sees one smooth piece and
  // the mismatch is the 4th-order truncation error of both: measured 3e-9 of the work's
  // scale at h = 1e-3, 16 times less at h/2. A power term left out would leave a
  // mismatch of the size of the drag's work (~10 % of the scale) at any h.
  const double coarse = energy_mismatch(1e-3), fine = energy_mismatch(5e-4);
  EXPECT_LT(std::abs(coarse), 1e-8);
  const double order = std::log2(std::abs(coarse / fine));
  EXPECT_GT(order, 3.5) << coarse << " -> " << fine;
  EXPECT_LT(order, 4.5) << coarse << " -> " << fine;
  ::testing::Test::RecordProperty("mismatch", sci_text(coarse) + ", " + sci_text(fine));
}

TEST(Environment, BadSettingsAreRejectedWithTheirKeys) {
  const auto rejects = [](const std::string& set, const std::string& key) {
    try {
      Simulator sim(paper({set}));
      ADD_FAILURE() << "accepted " << set;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  rejects("environment={wind: {mean: [1, 0, 0]}}", "environment.wind");
  rejects("environment={wind: {turbulence: {}}, drag: {payload: {linear: 1}}}",
          "environment.wind.turbulence.airspeed");
  rejects("environment={wind: {mean: [1, 0, 0], turbulence: {altitude: 400}}, drag: {}}",
          "environment.wind.turbulence.altitude");
  rejects("environment={drag: {payload: {linear: -1}}}", "environment.drag.payload.linear");
  rejects("environment={seed: 0.5}", "environment.seed");
  rejects("environment={forces: [{file: f.csv, on: vehicle, vehicle: 5}]}",
          "environment.forces.1.vehicle");
  rejects("environment={wind: {gusts: [{start: 1, duration: 0, peak: [1, 0, 0]}]}, drag: {}}",
          "environment.wind.gusts.1.duration");
}

}  // namespace
}  // namespace multilift

// Sweep files and plans: what is rejected and where, the cases a file stands for, the
// draws and perturbations, the metrics against the trajectory they summarise, and the
// journal a resumed sweep reads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../src/io/sha256.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/scenario_document.hpp"
#include "multilift/io/scenario_schema.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/sweep/sweep_runner.hpp"
#include "text_file.hpp"

namespace fs = std::filesystem;
using namespace multilift;
using multilift::testing::read_text;

namespace {

const std::string paper = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";

// A sweep text over the paper's scenario; `source` sits next to it so `base` is relative.
SweepPlan plan_of(const std::string& body) {
  const std::string text = "base: paper-relative-n4.yaml\n" + body;
  return SweepPlan(parse_sweep(text, std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/test.yaml"));
}

ScenarioError rejection(const std::string& body) {
  try {
    plan_of(body);
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << body;
  return ScenarioError("", 0, "", "");
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string t = (fs::temp_directory_path() / "multilift-sweep-XXXXXX").string();
    ASSERT_NE(::mkdtemp(t.data()), nullptr);
    dir_ = t;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST(SweepFile, RejectionsNameFileLineAndKey) {
  struct Case {
    std::string body, key, words;
    int line;
  };
  const std::vector<Case> cases = {
      {"grdi: {}\n", "grdi", "did you mean 'grid'", 2},
      {"grid:\n  controller.gains.epsilon: []\n", "grid.controller.gains.epsilon", "at least one",
       3},
      {"grid:\n  controller.gains.epsilonn: [0.2]\n", "grid.controller.gains.epsilonn", "epsilon",
       3},
      {"grid:\n  controller.gains.epsilon: [0.2, -1]\n", "grid.controller.gains.epsilon",
       "positive", 3},
      {"grid:\n  controller.gains.k_R: {linspace: [3, 15]}\n", "grid.controller.gains.k_R.linspace",
       "[first, last, count]", 3},
      {"random:\n  samples: 0\n", "random.samples", "whole number from 1", 3},
      {"random:\n  samples: 2\n  axes:\n    payload.mass: {normal: {mean: 0.5}}\n",
       "random.axes.payload.mass.normal", "mean and std", 5},
      {"random:\n  samples: 2\n  axes:\n    payload.mass: {uniform: [2, 1]}\n",
       "random.axes.payload.mass.uniform", "low <= high", 5},
      {"random:\n  samples: 2\n  axes:\n    payload.mass: {uniform: [0, 1], min: 2}\n",
       "random.axes.payload.mass", "within [min, max]", 5},
      {"random:\n  samples: 2\n  axes:\n    payload.mass: {uniform: [-1, -0.5]}\n",
       "random.axes.payload.mass", "mass", 5},
      {"random:\n  samples: 2\n  axes:\n    mass.*.x: {uniform: [0, 1]}\n", "random.axes.mass.*.x",
       "vehicles.*.KEY", 5},
      {"grid:\n  initial_attitude_eror: [0, 10]\n", "grid.initial_attitude_eror",
       "did you mean 'initial_attitude_error'", 3},
      {"grid:\n  initial_link_error: [-5]\n", "grid.initial_link_error", ">= 0", 3},
      {"metrics: [final_e_y, peak_e_z]\n", "metrics", "no channel or column 'e_z'", 2},
      {"metrics: [peak_tensoin]\n", "metrics", "did you mean 'peak_tension'", 2},
      {"save: all\n", "save", "none, summary or full", 2},
      {"set: {duration: -1}\n", "set.duration", "positive", 2},
      // A set path whose first part is unknown: the error is at that part, a prefix.
      {"set: {durationn.x: 1}\n", "set.durationn.x", "unknown key 'durationn'", 2},
      // A rule across keys broken by a set (log.every >= integrator.step) is the set's.
      {"set: {integrator.step: 0.5}\n", "set", "log.every: must be at least", 2},
      // A run of more than 1e12 steps is refused when the sweep is read, not in its cases.
      {"grid: {duration: [1, 1e10]}\n", "grid.duration", "at most 1e12", 2},
      {"seed: 1\nrandom: {samples: 2, seed: 3}\n", "seed", "twice", 2},
      {"set: {duration: 1}\ngrid: {duration: [1, 2]}\n", "grid.duration", "also fixed by set", 3},
      // A section set whole fixes its keys (the grid's value silently replaced the set's),
      // and a grid over a section replaced a key set inside it.
      {"set: {payload: {mass: 0.5}}\ngrid: {payload.mass: [0.4]}\n", "grid.payload.mass",
       "also fixed by set as payload, a section that holds it or a key in it (line 2)", 3},
      {"set: {controller.gains.k_y: 3}\ngrid: {controller.gains: [{k_y: 4}]}\n",
       "grid.controller.gains", "also fixed by set as controller.gains.k_y, a section", 3},
      {"grid:\n  controller.gains: [{k_y: 4}]\n  controller.gains.k_y: [5]\n",
       "grid.controller.gains.k_y", "also varied as controller.gains, a section that holds it", 4},
      {"settling: {fraction: 2}\n", "settling.fraction", "(0, 1)", 2},
      {"timeout: 0\n", "timeout", "> 0", 2},
  };
  for (const Case& c : cases) {
    const ScenarioError e = rejection(c.body);
    EXPECT_EQ(e.key(), c.key) << c.body << e.what();
    EXPECT_EQ(e.line(), c.line) << c.body << e.what();
    EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << c.body << e.what();
    EXPECT_NE(e.file().find("test.yaml"), std::string::npos) << e.what();
  }
  // A base that cannot be read is named with its line.
  try {
    parse_sweep("name: x\nbase: nowhere.yaml\n", "/tmp/s.yaml");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "base");
    EXPECT_EQ(e.line(), 2);
  }
}

// sweep.json keeps each distribution as the file wrote it: a quoted value stays text.
TEST(SweepFile, DistributionsAreKeptAsWritten) {
  const SweepSpec s = parse_sweep(
      "base: paper-relative-n4.yaml\nrandom:\n  samples: 1\n  axes:\n"
      "    integrator.method: {choice: ['rk4', \"rkmk4\"]}\n"
      "    log.every: {choice: [\"0.01\", 0.02]}\n"
      "    payload.mass: {normal: {mean: 0.4, std: 0.05}, min: 0.2}\n",
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/test.yaml");
  ASSERT_EQ(s.random.size(), 3u);
  EXPECT_EQ(s.random[0].distribution.json, R"({"choice":["rk4","rkmk4"]})");
  EXPECT_EQ(s.random[1].distribution.json, R"({"choice":["0.01",0.02]})");
  EXPECT_EQ(s.random[2].distribution.json, R"({"min":0.2,"normal":{"mean":0.4,"std":0.05}})");
  EXPECT_EQ(s.random[2].distribution.kind, Distribution::Kind::normal);
  EXPECT_EQ(s.random[2].distribution.min, 0.2);
}

// sweep.json gives every axis and metric the unit of what it varies or measures: a
// scenario key's as docs/scenarios.md has it (before, only the perturbations had one),
// a channel's or a column's as the log's (before, none).
TEST(SweepPlan, AxesAndMetricsHaveTheirUnits) {
  const SweepPlan p = plan_of(
      "set: {duration: 0.1}\ngrid:\n  payload.mass: [0.3, 0.4]\n  vehicles.2.mass: [0.7]\n"
      "  controller.gains.epsilon: [0.2]\n  initial_attitude_error: [10]\n"
      "random:\n  samples: 1\n  axes:\n    vehicles.*.link_length: {uniform: [0.9, 1.1]}\n"
      "metrics: [final_e_y, final_psi, rms_tension2, final_omega, peak_e_q]\n");
  const nlohmann::json axes = nlohmann::json::parse(p.axes_json());
  std::map<std::string, std::string> unit;
  for (const auto& a : axes) unit[a.at("column")] = a.value("unit", "");
  EXPECT_EQ(unit.at("payload.mass"), "kg");
  EXPECT_EQ(unit.at("vehicles.2.mass"), "kg");
  EXPECT_EQ(unit.at("controller.gains.epsilon"), "");  // a ratio
  EXPECT_EQ(unit.at("initial_attitude_error"), "deg");
  for (int i = 1; i <= 4; ++i)
    EXPECT_EQ(unit.at("vehicles." + std::to_string(i) + ".link_length"), "m");
  const nlohmann::json metrics = nlohmann::json::parse(p.metrics_json());
  std::map<std::string, std::string> mu;
  for (const auto& m : metrics) mu[m.at("name")] = m.value("unit", "");
  EXPECT_EQ(mu.at("final_e_y"), "m");
  EXPECT_EQ(mu.at("final_psi"), "deg");
  EXPECT_EQ(mu.at("rms_tension2"), "N");  // a column of the channel tension
  EXPECT_EQ(mu.at("final_omega"), "rad/s");
  EXPECT_EQ(mu.at("peak_e_q"), "");  // e_q has none
  EXPECT_EQ(scenario_key_unit("vehicles.*.rotors.thrust_max"), "N");
  EXPECT_EQ(scenario_key_unit("no.such.key"), "");
  // An element of a vector key has the vector's unit (before: none, so sweep.json's axis
  // environment.wind.mean.1 of controllers-under-wind had no unit).
  EXPECT_EQ(scenario_key_unit("environment.wind.mean.1"), "m/s");
  EXPECT_EQ(scenario_key_unit("payload.position.3"), "m");
  EXPECT_EQ(scenario_key_unit("vehicles.2"), "");
}

TEST(SweepPlan, CasesAreTheGridTimesTheSamplesLastAxisFastest) {
  const SweepPlan p = plan_of(
      "set: {duration: 0.5}\n"
      "grid:\n  controller.gains.epsilon: [0.2, 0.3]\n  controller.gains.k_R: {linspace: [3, 15, "
      "3]}\n"
      "random:\n  samples: 2\n  seed: 7\n  axes:\n    vehicles.*.link_length: {uniform: [0.9, "
      "1.1]}\n");
  ASSERT_EQ(p.size(), 12u);
  EXPECT_EQ(p.grid_points(), 6u);
  const std::vector<std::string> expected_columns = {"case",
                                                     "seed",
                                                     "controller.gains.epsilon",
                                                     "controller.gains.k_R",
                                                     "vehicles.1.link_length",
                                                     "vehicles.2.link_length",
                                                     "vehicles.3.link_length",
                                                     "vehicles.4.link_length",
                                                     "status"};
  EXPECT_TRUE(std::equal(expected_columns.begin(), expected_columns.end(), p.columns().begin()));
  std::vector<std::string> cells;
  const Scenario s7 = p.scenario(7, &cells);  // grid point 3 = (0.3, 3), sample 1
  EXPECT_EQ(cells[0], "0.3");
  EXPECT_EQ(cells[1], "3");
  EXPECT_EQ(s7.duration, 0.5);
  const Scenario s2 = p.scenario(2, &cells);  // grid point 1 = (0.2, 9)
  EXPECT_EQ(cells[0], "0.2");
  EXPECT_EQ(cells[1], "9");
  // "*": each vehicle drawn apart, within the bounds, and the cells are the values used.
  std::set<double> lengths;
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_GE(s2.vehicles[j].link_length, 0.9);
    EXPECT_LE(s2.vehicles[j].link_length, 1.1);
    EXPECT_EQ(std::to_string(s2.vehicles[j].link_length), std::to_string(std::stod(cells[2 + j])));
    lengths.insert(s2.vehicles[j].link_length);
  }
  EXPECT_EQ(lengths.size(), 4u);
  // The seeds depend on the sweep seed and the index alone; distinct cases differ.
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < p.size(); ++i) seeds.insert(p.case_seed(i));
  EXPECT_EQ(seeds.size(), p.size());
  const SweepPlan again = plan_of(
      "set: {duration: 0.5}\ngrid:\n  controller.gains.epsilon: [0.2, 0.3]\n"
      "  controller.gains.k_R: {linspace: [3, 15, 3]}\n"
      "random:\n  samples: 2\n  seed: 7\n  axes:\n    vehicles.*.link_length: {uniform: [0.9, "
      "1.1]}\n");
  EXPECT_EQ(again.case_seed(5), p.case_seed(5));
  EXPECT_EQ(again.scenario_json(5), p.scenario_json(5));
  EXPECT_EQ(p.hash(), again.hash());
}

TEST(SweepPlan, DrawsFollowTheirDistributions) {
  // 4000 draws: a mean within 4 standard errors (a false alarm once in 15,000 runs) and
  // the truncation respected by every draw.
  const SweepPlan p = plan_of(
      "set: {duration: 0.1}\nrandom:\n  samples: 4000\n  seed: 3\n  axes:\n"
      "    payload.mass: {normal: {mean: 0.5, std: 0.05}}\n"
      "    gravity: {uniform: [9, 10]}\n"
      "    vehicles.1.mass: {normal: {mean: 0.7, std: 0.2}, min: 0.6}\n");
  const std::size_t N = p.size();
  double sm = 0, sm2 = 0, sg = 0, lo = 1e9;
  for (std::size_t i = 0; i < N; ++i) {
    const Scenario s = p.scenario(i);
    sm += s.payload.mass;
    sm2 += s.payload.mass * s.payload.mass;
    sg += s.gravity;
    lo = std::min(lo, s.vehicles[0].mass);
  }
  const double mean = sm / N, var = sm2 / N - mean * mean;
  EXPECT_NEAR(mean, 0.5, 4 * 0.05 / std::sqrt(N));
  EXPECT_NEAR(std::sqrt(var), 0.05, 4 * 0.05 / std::sqrt(2.0 * N));
  EXPECT_NEAR(sg / N, 9.5, 4 * (1 / std::sqrt(12.0)) / std::sqrt(N));
  EXPECT_GE(lo, 0.6);
}

TEST(SweepPlan, PerturbationsHaveTheirSizeExactly) {
  const SweepPlan p = plan_of(
      "set: {duration: 0.1, vehicles.1.link_rate: [0, 0.3, 0]}\n"
      "grid:\n  initial_attitude_error: [37]\n  initial_link_error: [12]\n"
      "  initial_load_offset: [0.25]\n  initial_load_velocity: [0.4]\n"
      "random: {samples: 3, seed: 1}\n");
  const Scenario base = load_scenario_file(paper, {"vehicles.1.link_rate=[0, 0.3, 0]"});
  std::set<double> axes_x;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Scenario s = p.scenario(i);
    EXPECT_NEAR((s.payload.position - base.payload.position).norm(), 0.25, 1e-12);
    EXPECT_NEAR((s.payload.velocity - base.payload.velocity).norm(), 0.4, 1e-12);
    for (std::size_t j = 0; j < 4; ++j) {
      const VehicleSpec &v = s.vehicles[j], &b = base.vehicles[j];
      EXPECT_NEAR(rotation_angle_between(v.attitude, b.attitude) * 180 / M_PI, 37.0, 1e-9);
      EXPECT_NEAR(
          std::acos(std::clamp(v.link_direction.dot(b.link_direction), -1.0, 1.0)) * 180 / M_PI,
          12.0, 1e-9);
      EXPECT_NEAR(v.link_rate.dot(v.link_direction), 0.0, 1e-12);  // still in T_q S²
      EXPECT_NEAR(v.link_rate.norm(), b.link_rate.norm(), 1e-12);
      axes_x.insert(log_so3(b.attitude.transpose() * v.attitude).x());
    }
  }
  EXPECT_EQ(axes_x.size(), 12u);  // an axis of its own per vehicle and case
}

TEST(SweepPlan, ScenarioDocumentCopiesAreIndependent) {
  // A copy edited must leave the original as it was (the sweep copies its base per case).
  ScenarioDocument base = ScenarioDocument::from_file(paper);
  ScenarioDocument copy = base.copy();
  copy.set("controller.gains.epsilon", "0.7");
  copy.set("vehicles.1.attitude", "[[0, 1, 0], [-1, 0, 0], [0, 0, 1]]");
  copy.resolve();
  ScenarioDocument again = base.copy();
  again.set("duration", "0.5");  // an edit, so that the tree is read again
  EXPECT_EQ(std::get<RelativeSpec>(again.resolve().controller).config.gains.epsilon, 0.2);
  EXPECT_EQ(again.resolved().vehicles[0].attitude, Mat3::Identity());
  EXPECT_EQ(std::get<RelativeSpec>(copy.resolved().controller).config.gains.epsilon, 0.7);
}

TEST(SweepPlan, MetricsAreThoseOfTheCasesTrajectory) {
  // The metrics of a case recomputed from its own trajectory.csv, written by the plan for
  // save: full, with the threshold of settling.threshold.
  const SweepPlan p = plan_of(
      "set: {duration: 3}\nsettling: {threshold: 0.05}\n"
      "metrics: [final_e_y, peak_e_y, rms_e_y, settling_time, min_tension, peak_M, final_psi, "
      "peak_tension2, rms_e_q]\n");
  const fs::path dir =
      fs::temp_directory_path() / ("multilift-metrics-" + std::to_string(::getpid()));
  CaseOptions o;
  o.output = dir.string();
  const CaseResult r = p.run(0, o);
  ASSERT_EQ(r.status, "ok") << r.message;
  std::ifstream in(dir / "trajectory.csv");
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> names;
  for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  auto col = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (std::stringstream s(line); std::getline(s, header, ',');) v.push_back(std::stod(header));
    rows.push_back(v);
  }
  fs::remove_all(dir);
  auto e_y = [&](const std::vector<double>& v) {
    return std::hypot(v[col("y_x")] - v[col("yd_x")], v[col("y_y")] - v[col("yd_y")],
                      v[col("y_z")] - v[col("yd_z")]);
  };
  double peak = 0, sum = 0, last_above = -1, peak_t2 = 0, psi_final = 0;
  int count = 0;
  for (const auto& v : rows) {
    peak = std::max(peak, e_y(v));
    if (e_y(v) > 0.05) last_above = v[0];
    peak_t2 = std::max(peak_t2, std::abs(v[col("tension2")]));
    if (v[0] >= 2.0 - 1e-9) {
      sum += e_y(v) * e_y(v);
      ++count;
    }
  }
  for (int i = 1; i <= 4; ++i)
    psi_final = std::max(psi_final, std::abs(rows.back()[col("psi" + std::to_string(i))]));
  // The CSV holds every number exactly (shortest round-trip), so the agreement is to
  // rounding of the few operations done here.
  EXPECT_NEAR(r.metrics[0], e_y(rows.back()), 1e-15);
  EXPECT_NEAR(r.metrics[1], peak, 1e-15);
  EXPECT_NEAR(r.metrics[2], std::sqrt(sum / count), 1e-15);
  ASSERT_GT(last_above, 0);
  EXPECT_NEAR(r.metrics[3], last_above + 0.01, 1e-9);  // the next row, 10 ms later
  EXPECT_LT(r.metrics[4], 0.0);  // the paper's start compresses the links (tension < 0)
  EXPECT_GT(r.metrics[5], 0.0);
  EXPECT_NEAR(r.metrics[6], psi_final, 1e-15);
  EXPECT_NEAR(r.metrics[7], peak_t2, 1e-15);
  EXPECT_TRUE(std::isfinite(r.metrics[8]));
}

TEST(SweepPlan, FailuresAreRowsWithTheirKind) {
  // epsilon = 0.9 diverges (docs/model.md) until the law overflows; a negative drawn mass
  // is invalid for its case. When it overflows is chaotic: changes of one ulp in y(0) move
  // it between 2.2 and 4.2 s, so the run is 10 s long.
  const SweepPlan p = plan_of(
      "set: {duration: 10}\ngrid:\n  controller.gains.epsilon: [0.9]\n"
      "random:\n  samples: 1\n  axes:\n    vehicles.2.mass: {choice: [0.755]}\n");
  const CaseResult r = p.run(0);
  EXPECT_EQ(r.status, "non-finite") << r.message;
  EXPECT_NE(r.message.find("diverging"), std::string::npos);
  const std::string row = r.row();
  EXPECT_EQ(row.find("nan"), std::string::npos) << row;
  const SweepPlan q = plan_of("set: {duration: 1}\ntimeout: 1e-6\n");
  const CaseResult t = q.run(0);
  EXPECT_EQ(t.status, "timeout") << t.message;
}

TEST_F(TempDir, JournalResumesDropsATornLineAndRefusesAnotherSweep) {
  const std::string body =
      "set: {duration: 0.2}\ngrid: {controller.gains.epsilon: [0.2, 0.3, 0.4]}\n";
  const SweepPlan p = plan_of(body);
  {
    SweepJournal j(p, dir_.string(), false);
    EXPECT_EQ(j.pending().size(), 3u);
    ASSERT_TRUE(j.append(p.run(1)));
  }
  // A kill in the middle of writing a line leaves it without its newline.
  { std::ofstream(dir_ / "journal.csv", std::ios::app) << "0.1,ok,\"\",2,123,0.4,o"; }
  {
    SweepJournal j(p, dir_.string(), false);
    EXPECT_EQ(j.resumed(), 1u);
    EXPECT_EQ(j.pending(), (std::vector<std::size_t>{0, 2}));
    j.append(p.run(0));
    j.append(p.run(2));
    j.append(p.run(2));  // twice: kept once
    j.write_tables(1, 0.0);
  }
  const std::string table = read_text(dir_ / "cases.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4);
  std::string uninterrupted;
  {
    const fs::path other = dir_ / "fresh";
    run_sweep(p, SweepOptions{other.string(), 2, false, false, nullptr, {}});
    uninterrupted = read_text(other / "cases.csv");
  }
  EXPECT_EQ(table, uninterrupted);
  const SweepPlan changed = plan_of(body + "seed: 5\n");
  EXPECT_THROW(SweepJournal(changed, dir_.string(), false), SweepChanged);
  SweepJournal restarted(changed, dir_.string(), true);
  EXPECT_EQ(restarted.pending().size(), 3u);
}

TEST_F(TempDir, TheTableIsTheSameForAnyNumberOfThreads) {
  const SweepPlan p = plan_of(
      "set: {duration: 0.6}\ngrid: {initial_attitude_error: [0, 90]}\n"
      "random:\n  samples: 3\n  seed: 11\n  axes:\n    payload.mass: {uniform: [0.3, 0.5]}\n");
  run_sweep(p, SweepOptions{(dir_ / "one").string(), 1, false, false, nullptr, {}});
  run_sweep(p, SweepOptions{(dir_ / "two").string(), 2, false, false, nullptr, {}});
  run_sweep(p, SweepOptions{(dir_ / "five").string(), 5, false, false, nullptr, {}});
  const std::string one = read_text(dir_ / "one" / "cases.csv");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 7);
  EXPECT_EQ(one, read_text(dir_ / "two" / "cases.csv"));
  EXPECT_EQ(one, read_text(dir_ / "five" / "cases.csv"));
}

TEST(SweepPlan, MetricsOfTheStateEqualThoseOfSampledRows) {
  // Without channel metrics, |e_y| is read off the state at the logged instants and the
  // law is evaluated only where the logged run would fail; the rows, statuses and
  // messages must be those of sampling every row, for runs that finish, diverge, meet a
  // singularity (case 96 of the shipped epsilon map, and a heading parallel to F_d found
  // at a logged instant) and run on a 200 Hz hold with noise.
  const std::string root = std::string(MULTILIFT_SOURCE_DIR) + "/sweeps/";
  const SweepPlan paper = SweepPlan::load(root + "paper-epsilon-attitude.yaml");
  const SweepPlan realistic = SweepPlan::load(root + "realistic-monte-carlo.yaml");
  // A heading that F_d meets at t = 0.212 s: logged at every step, the logged run finds
  // the singularity in the row's sample, one step before the step would.
  const SweepPlan singular(
      parse_sweep("base: singular-heading.yaml\ngrid: {log.every: [0.001, 0.002, 0.01]}\n",
                  std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/sweep.yaml"));
  const std::vector<std::pair<const SweepPlan*, std::size_t>> cases = {
      {&paper, 0},     {&paper, 96},   {&paper, 88},   {&paper, 140}, {&realistic, 0},
      {&realistic, 7}, {&singular, 0}, {&singular, 1}, {&singular, 2}};
  std::set<std::string> statuses;
  CaseOptions sampled;
  sampled.sample_rows = true;
  for (const auto& [plan, i] : cases) {
    const CaseResult fast = plan->run(i), slow = plan->run(i, sampled);
    EXPECT_EQ(fast.row(), slow.row()) << "case " << i;
    EXPECT_EQ(fast.message, slow.message) << "case " << i;
    statuses.insert(fast.status);
  }
  EXPECT_EQ(statuses, (std::set<std::string>{"ok", "singularity", "non-finite"}));
}

// The fingerprint of a resumed sweep's files: FIPS 180-4's vectors (one block, two
// blocks, a tail that needs a second padding block) and a million 'a's.
TEST(SweepJournal, Sha256MatchesTheStandardsVectors) {
  using multilift::detail::sha256_hex;
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(sha256_hex(std::string(55, 'x')).size(), 64u);
  EXPECT_NE(sha256_hex(std::string(55, 'x')), sha256_hex(std::string(56, 'x')));
}

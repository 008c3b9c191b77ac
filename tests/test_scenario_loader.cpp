// The YAML scenario loader: defaults, accepted forms, exact normalisation, overrides,
// and every rejection with its key and line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "multilift/geometry/so3.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/version.hpp"
#include "scenario_cases.hpp"

using namespace multilift;
using multilift::testing::base_scenario;
using multilift::testing::edited;
using multilift::testing::RejectCase;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

Scenario parse(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  return parse_scenario(yaml, "dir/cases-file.yaml", sets);
}

// The vehicle-2 block of base_scenario with extra lines appended.
std::string with_vehicle2(const std::string& extra) {
  return edited("    link_length: 0.8\n", "    link_length: 0.8\n" + extra);
}

}  // namespace

TEST(ScenarioError, FormatsFileLineKeyMessage) {
  const ScenarioError e("a.yaml", 7, "vehicles.2.mass", "must be positive");
  EXPECT_STREQ(e.what(), "a.yaml:7: vehicles.2.mass: must be positive");
  EXPECT_EQ(e.file(), "a.yaml");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.key(), "vehicles.2.mass");
  EXPECT_EQ(e.message(), "must be positive");
}

TEST(ScenarioError, OmitsUnknownLine) {
  const ScenarioError e("a.yaml", 0, "duration", "bad (from --set)");
  EXPECT_STREQ(e.what(), "a.yaml: duration: bad (from --set)");
  EXPECT_EQ(e.line(), 0);
}

TEST(ScenarioLoader, FillsDefaults) {
  const Scenario s = parse(edited("name: cases\n", ""));
  EXPECT_EQ(s.name, "cases-file");  // the file's stem
  EXPECT_EQ(s.source, "dir/cases-file.yaml");
  EXPECT_EQ(s.gravity, 9.81);
  EXPECT_EQ(s.duration, 0.1);
  EXPECT_EQ(s.integrator.method, "rkmk4");
  EXPECT_EQ(s.integrator.step, 1e-3);
  EXPECT_EQ(s.log.every, 0.01);
  EXPECT_EQ(s.payload.mass, 0.4);
  EXPECT_EQ(s.payload.position, Vec3::Zero());
  EXPECT_EQ(s.payload.velocity, Vec3::Zero());
  EXPECT_EQ(s.payload.external_force, Vec3::Zero());
  ASSERT_EQ(s.vehicles.size(), 2u);
  for (const VehicleSpec& v : s.vehicles) {
    EXPECT_EQ(v.mass, 0.755);
    EXPECT_EQ(v.inertia, Vec3(0.0820, 0.0845, 0.1377).asDiagonal().toDenseMatrix());
    EXPECT_EQ(v.link_direction, e3);
    EXPECT_EQ(v.link_rate, Vec3::Zero());
    EXPECT_EQ(v.attitude, Mat3::Identity());
    EXPECT_EQ(v.body_rate, Vec3::Zero());
    EXPECT_EQ(v.external_force, Vec3::Zero());
  }
  EXPECT_EQ(s.vehicles[1].link_length, 0.8);
  EXPECT_EQ(s.controller.type, "open-loop");
  EXPECT_EQ(s.controller.open_loop.thrust, (std::vector<double>{7.4, 7.4}));
  ASSERT_EQ(s.controller.open_loop.moment.size(), 2u);
  EXPECT_EQ(s.controller.open_loop.moment[1], Vec3::Zero());
}

TEST(ScenarioLoader, ReadsEveryKey) {
  const std::string yaml =
      "name: all-keys\n"
      "gravity: 9.8\n"
      "duration: 3\n"
      "integrator: {method: rk4, step: 2.0e-3}\n"
      "log: {every: 0.02}\n"
      "payload: {mass: 0.5, position: [1, 2, 3], velocity: [4, 5, 6], external_force: [0, 0, 1]}\n"
      "vehicles:\n"
      "  - mass: 0.7\n"
      "    inertia: [[0.1, 0.01, 0], [0.01, 0.2, 0], [0, 0, 0.3]]\n"
      "    link_length: 1.5\n"
      "    link_direction: [0.6, 0, 0.8]\n"
      "    link_rate: [0, 2, 0]\n"
      "    attitude: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]\n"
      "    body_rate: [0.1, 0.2, 0.3]\n"
      "    external_force: [1, 0, 0]\n"
      "controller: {type: open-loop, thrust: [8.5], moment: [[0.01, 0, -0.01]]}\n";
  const Scenario s = parse(yaml);
  EXPECT_EQ(s.name, "all-keys");
  EXPECT_EQ(s.gravity, 9.8);
  EXPECT_EQ(s.duration, 3.0);
  EXPECT_EQ(s.integrator.method, "rk4");
  EXPECT_EQ(s.integrator.step, 2e-3);
  EXPECT_EQ(s.log.every, 0.02);
  EXPECT_EQ(s.payload.position, Vec3(1, 2, 3));
  EXPECT_EQ(s.payload.velocity, Vec3(4, 5, 6));
  EXPECT_EQ(s.payload.external_force, Vec3(0, 0, 1));
  const VehicleSpec& v = s.vehicles.at(0);
  EXPECT_EQ(v.inertia(0, 1), 0.01);
  EXPECT_EQ(v.inertia(1, 0), 0.01);
  EXPECT_EQ(v.link_length, 1.5);
  EXPECT_NEAR((v.link_direction - Vec3(0.6, 0, 0.8)).norm(), 0.0, 1e-16);
  EXPECT_EQ(v.link_rate, Vec3(0, 2, 0));
  EXPECT_NEAR((v.attitude - (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished()).norm(), 0.0, 1e-15);
  EXPECT_EQ(v.body_rate, Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(v.external_force, Vec3(1, 0, 0));
  EXPECT_EQ(s.controller.open_loop.thrust.at(0), 8.5);
  EXPECT_EQ(s.controller.open_loop.moment.at(0), Vec3(0.01, 0, -0.01));
}

TEST(ScenarioLoader, LinkDirectionFromPaperAngles) {
  const Scenario s = parse(with_vehicle2("    link_direction: {theta: 90, phi: 80}\n"));
  const Vec3 expected(std::cos(90 * deg) * std::sin(80 * deg),
                      std::sin(90 * deg) * std::sin(80 * deg), std::cos(80 * deg));
  EXPECT_NEAR((s.vehicles[1].link_direction - expected).norm(), 0.0, 1e-16);
}

TEST(ScenarioLoader, NormalisesWhatItChecked) {
  // Deviations within the 1e-9 tolerance are accepted and then removed exactly.
  const std::string yaml = with_vehicle2(
      "    link_direction: [0.6, 0.0, 0.8000000004]\n"
      "    link_rate: [0.8, 0.0, -0.6000000002]\n"
      "    attitude: [[1, 1.0e-10, 0], [-1.0e-10, 1, 0], [0, 0, 1.0000000001]]\n");
  const VehicleSpec& v = parse(yaml).vehicles[1];
  EXPECT_NEAR(v.link_direction.norm(), 1.0, 1e-15);
  EXPECT_NEAR(v.link_direction.dot(v.link_rate), 0.0, 4e-16);  // rounding only
  EXPECT_LT(orthogonality_error(v.attitude), 1e-14);
  EXPECT_GT(v.attitude.determinant(), 0.0);
}

TEST(ScenarioLoader, AcceptsQuotedName) {
  EXPECT_EQ(parse(edited("name: cases", "name: \"my run\"")).name, "my run");
}

TEST(ScenarioLoader, LongStepWithoutLogSectionLogsEveryStep) {
  const Scenario s = parse(base_scenario + "integrator: {step: 0.05}\n");
  EXPECT_EQ(s.log.every, 0.05);
}

TEST(ScenarioOverrides, SetScalarsListsAndMaps) {
  const Scenario s = parse(
      base_scenario,
      {"integrator.step=1e-4", "vehicles.2.mass=0.9", "payload.position=[0, 0, 1]",
       "vehicles.1.link_direction={theta: 0, phi: 90}", "controller.thrust.2=6.5", "name=renamed"});
  EXPECT_EQ(s.integrator.step, 1e-4);  // no integrator section in the file
  EXPECT_EQ(s.integrator.method, "rkmk4");
  EXPECT_EQ(s.vehicles[1].mass, 0.9);
  EXPECT_EQ(s.vehicles[0].mass, 0.755);
  EXPECT_EQ(s.payload.position, Vec3(0, 0, 1));
  EXPECT_NEAR((s.vehicles[0].link_direction - e1).norm(), 0.0, 1e-16);
  EXPECT_EQ(s.controller.open_loop.thrust, (std::vector<double>{7.4, 6.5}));
  EXPECT_EQ(s.name, "renamed");
}

TEST(ScenarioOverrides, AppliedInOrder) {
  const Scenario s = parse(base_scenario, {"duration=1", "duration=2"});
  EXPECT_EQ(s.duration, 2.0);
}

TEST(ScenarioOverrides, CanReplaceAWholeVehicleList) {
  const Scenario s =
      parse(base_scenario,
            {"vehicles=[{mass: 1, inertia: [1, 1, 1], link_length: 1}]", "controller.thrust=[3]"});
  ASSERT_EQ(s.vehicles.size(), 1u);
  EXPECT_EQ(s.vehicles[0].mass, 1.0);
}

TEST(ScenarioLoader, ModelParametersAndInitialState) {
  const Scenario s = parse(with_vehicle2("    link_direction: [0, 0.6, 0.8]\n"
                                         "    link_rate: [1, 0, 0]\n"
                                         "    body_rate: [0, 0, 3]\n") +
                           "gravity: 9.7\n");
  const ModelParameters p = model_parameters(s);
  EXPECT_EQ(p.m_y, 0.4);
  EXPECT_EQ(p.g, 9.7);
  ASSERT_EQ(p.vehicles.size(), 2u);
  EXPECT_EQ(p.vehicles[1].l, 0.8);
  EXPECT_EQ(p.vehicles[1].m, 0.755);
  EXPECT_EQ(p.vehicles[1].J(2, 2), 0.1377);
  const State x = initial_state(s);
  ASSERT_EQ(x.n(), 2u);
  EXPECT_EQ(x.vehicles[1].q, s.vehicles[1].link_direction);
  EXPECT_EQ(x.vehicles[1].omega, Vec3(1, 0, 0));
  EXPECT_EQ(x.vehicles[1].Omega, Vec3(0, 0, 3));
  EXPECT_EQ(x.vehicles[0].R, Mat3::Identity());
  EXPECT_NO_THROW(Model{p});
}

TEST(ScenarioLoader, ResolvedJsonLoadsBackToTheSameScenario) {
  const Scenario a = parse(with_vehicle2("    link_direction: {theta: 30, phi: 70}\n"
                                         "    attitude: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]\n"),
                           {"payload.velocity=[0.1, 0.2, 0.3]"});
  const Scenario b = parse_scenario(scenario_json(a), "again.json");
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.duration, a.duration);
  EXPECT_EQ(b.integrator.step, a.integrator.step);
  EXPECT_EQ(b.payload.velocity, a.payload.velocity);
  ASSERT_EQ(b.vehicles.size(), a.vehicles.size());
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    EXPECT_EQ(b.vehicles[i].inertia, a.vehicles[i].inertia);
    EXPECT_EQ(b.vehicles[i].link_direction, a.vehicles[i].link_direction) << i;
    EXPECT_EQ(b.vehicles[i].attitude, a.vehicles[i].attitude) << i;
  }
  EXPECT_EQ(b.controller.open_loop.thrust, a.controller.open_loop.thrust);
  EXPECT_EQ(scenario_json(b), scenario_json(a));
}

TEST(ScenarioLoader, MissingFile) {
  try {
    load_scenario_file("/nonexistent/dir/x.yaml");
    FAIL() << "no exception";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/dir/x.yaml");
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
}

TEST(ScenarioLoader, LoadsFromFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("multilift-loader-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << edited("name: cases\n", "");
  const Scenario s = load_scenario_file(path.string(), {"duration=0.5"});
  std::filesystem::remove(path);
  EXPECT_EQ(s.name, path.stem().string());
  EXPECT_EQ(s.duration, 0.5);
}

TEST(Version, MatchesTheProjectVersion) {
  EXPECT_STREQ(version, MULTILIFT_PROJECT_VERSION);
}

class ScenarioRejects : public ::testing::TestWithParam<RejectCase> {};

TEST_P(ScenarioRejects, NamesKeyAndLine) {
  const RejectCase& c = GetParam();
  try {
    parse(c.yaml, c.sets);
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "dir/cases-file.yaml");
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_NE(e.message().find(c.phrase), std::string::npos)
        << "expected \"" << c.phrase << "\" in: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(All, ScenarioRejects,
                         ::testing::ValuesIn(multilift::testing::reject_cases()),
                         [](const auto& info) { return info.param.name; });

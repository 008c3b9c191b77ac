// The multilift program as a user meets it: exit statuses, messages naming the key and
// line, --set, and the files a run writes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "scenario_cases.hpp"
#include "text_file.hpp"

namespace fs = std::filesystem;
using multilift::testing::base_scenario;
using multilift::testing::edited;
using multilift::testing::inertial3;
using multilift::testing::read_text;
using multilift::testing::RejectCase;
using multilift::testing::relative2;
using multilift::testing::three_vehicles;
using multilift::testing::with_controller;
using nlohmann::json;

extern char** environ;

namespace {

struct Result {
  int status = -1;  // exit status, or -1 if killed by a signal
  std::string out, err;
};

// A fresh directory per test, removed afterwards.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "multilift-cli-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  // Runs the program in `cwd` (default: the test directory), capturing both streams.
  Result run(const std::vector<std::string>& args, const fs::path& cwd = {}) const {
    const fs::path out = dir_ / ".stdout", err = dir_ / ".stderr";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const std::string where = (cwd.empty() ? dir_ : cwd).string();
    posix_spawn_file_actions_addchdir_np(&actions, where.c_str());
    std::vector<std::string> storage = {MULTILIFT_CLI_PATH};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, MULTILIFT_CLI_PATH, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    Result r;
    if (rc != 0) {
      r.err = "posix_spawn failed: " + std::string(std::strerror(rc));
      return r;
    }
    int wstatus = 0;
    ::waitpid(pid, &wstatus, 0);
    r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

  fs::path dir_;
};

// A short two-vehicle run with motion in every column.
const std::string run_scenario = edited("    link_length: 0.8\n",
                                        "    link_length: 0.8\n"
                                        "    link_direction: {theta: 90, phi: 30}\n"
                                        "    link_rate: [0.5, 0, 0]\n"
                                        "    body_rate: [0.1, -0.2, 0.3]\n");

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  return lines;
}

}  // namespace

class CliRejects : public Cli, public ::testing::WithParamInterface<RejectCase> {};

TEST_P(CliRejects, ExitsTwoNamingKeyAndLine) {
  const RejectCase& c = GetParam();
  const fs::path file = write("case.yaml", c.yaml);
  std::vector<std::string> args = {"run", file.string(), "-o", (dir_ / "out").string()};
  for (const std::string& s : c.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const Result r = run(args);
  EXPECT_EQ(r.status, 2) << r.err;
  std::string where = "multilift: error: ";
  where.append(file.string());
  if (c.line > 0) where.append(":").append(std::to_string(c.line));
  where.append(": ");
  if (!c.key.empty()) where.append(c.key).append(": ");
  EXPECT_NE(r.err.find(where), std::string::npos) << "expected \"" << where << "\" in: " << r.err;
  EXPECT_NE(r.err.find(c.phrase), std::string::npos)
      << "expected \"" << c.phrase << "\" in: " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "nothing is written for rejected input";
}

INSTANTIATE_TEST_SUITE_P(All, CliRejects, ::testing::ValuesIn(multilift::testing::reject_cases()),
                         [](const auto& info) { return info.param.name; });

TEST_F(Cli, EveryRejectedKeyIsALineOfItsOwn) {
  // docs/scenarios.md, "All errors at once": two mistakes, two lines, then the count.
  std::string yaml = base_scenario;
  yaml.replace(yaml.find("duration: 0.1"), 13, "duration: -1");
  yaml.replace(yaml.find("type: open-loop"), 15, "type: open-lop");
  const fs::path file = write("two.yaml", yaml);
  for (const std::string command : {"run", "validate"}) {
    std::vector<std::string> args = {command, file.string()};
    if (command == "run") args.insert(args.end(), {"-o", (dir_ / "out").string()});
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << r.err;
    const std::string f = file.string();
    const std::string expected = "multilift: error: " + f +
                                 ":2: duration: must be positive [s], found -1\n"
                                 "multilift: error: " +
                                 f + ":12: controller.type: unknown controller type 'open-lop'";
    EXPECT_EQ(r.err.rfind(expected, 0), 0u) << command << ":\n" << r.err;
    EXPECT_NE(r.err.find("\nmultilift: error: " + f + ": 2 errors\n"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
}

TEST_F(Cli, MissingScenarioFileIsBadInput) {
  const Result r = run({"run", "no-such.yaml"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no-such.yaml: cannot open"), std::string::npos) << r.err;
}

TEST_F(Cli, CommandLineErrorsAreBadInput) {
  EXPECT_EQ(run({}).status, 2);
  EXPECT_EQ(run({"fly"}).status, 2);
  EXPECT_EQ(run({"run"}).status, 2);
  const fs::path file = write("ok.yaml", base_scenario);
  EXPECT_EQ(run({"run", file.string(), "--bogus"}).status, 2);
  EXPECT_EQ(run({"run", file.string(), "--set"}).status, 2);
  // Said as every other error, with where to look. Before: CLI11's bare lines, "A
  // subcommand is required" for a command misspelt, and --keys --columns printing the
  // columns alone.
  Result r = run({"fly"});
  EXPECT_EQ(r.err.rfind("multilift: error: unknown command 'fly'; the commands are run, ", 0), 0u)
      << r.err;
  r = run({"run", file.string(), "--bogus"});
  EXPECT_EQ(r.err.rfind("multilift: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--bogus (multilift run --help)"), std::string::npos) << r.err;
  for (const char* other : {"--keys", "--sweep"}) {
    r = run({"schema", "--columns", other});
    EXPECT_EQ(r.status, 2) << other;
    EXPECT_TRUE(r.out.empty()) << other;
    EXPECT_NE(r.err.find("excludes"), std::string::npos) << r.err;
  }
}

TEST_F(Cli, HelpExplainsOptionsDefaultsAndExitStatuses) {
  const Result top = run({"--help"});
  EXPECT_EQ(top.status, 0);
  for (const char* s : {"run", "validate", "--version", "Exit status", "bad input"})
    EXPECT_NE(top.out.find(s), std::string::npos) << s << " in:\n" << top.out;
  const Result r = run({"run", "--help"});
  EXPECT_EQ(r.status, 0);
  for (const char* s :
       {"SCENARIO", "-o,--output", "results/<scenario name>/", "--set", "vehicles.2.mass=0.8",
        "trajectory.csv", "summary.json", "0  ", "1  ", "2  ", "3  "})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " in:\n" << r.out;
  // The others describe their own statuses, not the run's.
  for (const char* command : {"validate", "plot", "schema"}) {
    const Result h = run({command, "--help"});
    EXPECT_EQ(h.status, 0) << command;
    EXPECT_NE(h.out.find("Exit status"), std::string::npos) << command << ":\n" << h.out;
    EXPECT_EQ(h.out.find("the run failed"), std::string::npos) << command << ":\n" << h.out;
    EXPECT_EQ(h.out.find("the flight was lost"), std::string::npos) << command;
  }
  EXPECT_NE(run({"validate", "--help"}).out.find("the scenario is valid"), std::string::npos);
  EXPECT_NE(run({"plot", "--help"}).out.find("holds no run"), std::string::npos);
}

TEST_F(Cli, Version) {
  const Result r = run({"--version"});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "multilift " MULTILIFT_VERSION_FOR_TEST "\n");
}

TEST_F(Cli, ValidatePrintsResolvedScenarioWithDefaults) {
  const fs::path file = write("ok.yaml", base_scenario);
  const Result r = run({"validate", file.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["name"], "cases");
  EXPECT_EQ(j["gravity"], 9.81);
  EXPECT_EQ(j["integrator"]["method"], "rkmk4");
  EXPECT_EQ(j["integrator"]["step"], 1e-3);
  EXPECT_EQ(j["log"]["every"], 0.01);
  EXPECT_EQ(j["vehicles"][1]["link_direction"], json::array({0.0, 0.0, 1.0}));
  EXPECT_EQ(j["vehicles"][0]["attitude"][2], json::array({0.0, 0.0, 1.0}));
  EXPECT_EQ(j["controller"]["moment"].size(), 2u);
  // stderr holds the predicted cost alone: 100 steps of 1 ms logged every 10.
  EXPECT_EQ(r.err.rfind("multilift: cost: 100 steps, 11 rows of ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(Cli, SetOverridesApply) {
  const fs::path file = write("ok.yaml", base_scenario);
  const Result r = run({"validate", file.string(), "--set", "integrator.step=2e-4", "--set",
                        "vehicles.2.mass=0.9", "--set", "payload.position=[0, 0, 1]", "--set",
                        "vehicles.1.link_direction={theta: 0, phi: 90}"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["integrator"]["step"], 2e-4);
  EXPECT_EQ(j["vehicles"][1]["mass"], 0.9);
  EXPECT_EQ(j["vehicles"][0]["mass"], 0.755);
  EXPECT_EQ(j["payload"]["position"], json::array({0.0, 0.0, 1.0}));
  EXPECT_NEAR(j["vehicles"][0]["link_direction"][0].get<double>(), 1.0, 1e-15);
}

TEST_F(Cli, ValidatePrintsResolvedClosedLoopController) {
  const fs::path file = write("relative.yaml", with_controller(relative2));
  const Result r = run({"validate", file.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["reference"], json({{"type", "hover"}, {"point", {0.0, 0.0, 0.0}}}));
  const json& c = j["controller"];
  EXPECT_EQ(c["type"], "relative");
  EXPECT_EQ(c["model"], "full");
  EXPECT_EQ(c["feedforward"], "exact");
  EXPECT_EQ(c["rate"], 0.0);
  for (const char* k : {"k_y", "k_ydot", "k_q", "k_omega", "k_R", "k_Omega", "epsilon"})
    EXPECT_GT(c["gains"][k].get<double>(), 0.0) << k;
  EXPECT_EQ(c["formation"].size(), 2u);
  EXPECT_EQ(c["heading"], json::array({1.0, 0.0, 0.0}));
  EXPECT_EQ(c["inverted"], json::array({false, false}));
  EXPECT_EQ(c["b1"], json::array({{1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}}));
  EXPECT_EQ(c["b1_rate"], 0.0);
  EXPECT_FALSE(c.contains("thrust"));
  EXPECT_FALSE(c.contains("formation_rate"));
}

TEST_F(Cli, SetReachesControllerAndReferenceKeys) {
  const fs::path file = write("relative.yaml", with_controller(relative2));
  const Result r = run({"validate", file.string(), "--set", "controller.gains.k_q=20", "--set",
                        "controller.feedforward=none", "--set", "reference.type=paper"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["controller"]["gains"]["k_q"], 20.0);
  EXPECT_EQ(j["controller"]["feedforward"], "none");
  EXPECT_EQ(j["reference"], json({{"type", "paper"}}));
}

TEST_F(Cli, ResolvedInertialScenarioValidatesToItself) {
  const fs::path file =
      write("inertial.yaml", three_vehicles(inertial3 + "  formation_rate: 0.5\n") +
                                 "reference:\n  type: sinusoids\n"
                                 "  x: [{amplitude: 0.8, angular_frequency: 2, phase: 0}]\n");
  const Result r = run({"validate", file.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["controller"]["formation_rate"], 0.5);
  EXPECT_FALSE(j["controller"].contains("heading"));
  EXPECT_EQ(j["reference"]["x"][0]["angular_frequency"], 2.0);
  const fs::path again = write("again.json", r.out);
  const Result v = run({"validate", again.string()});
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_EQ(json::parse(v.out), j);
}

TEST_F(Cli, SetOverridesReachTheRun) {
  const fs::path file = write("ok.yaml", base_scenario);
  const Result r = run(
      {"run", file.string(), "-o", "out", "--set", "duration=0.05", "--set", "log.every=0.005"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = lines_of(read_text(dir_ / "out" / "trajectory.csv"));
  EXPECT_EQ(rows.size(), 1u + 11u);  // header, t = 0, 0.005, …, 0.05
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  EXPECT_EQ(j["scenario"]["duration"], 0.05);
  EXPECT_EQ(j["steps"], 50);
}

// validate warns of what run warns of before its first step. Before, it left out a
// log.every rounded to whole steps, which run said.
TEST_F(Cli, ValidateWarnsAsTheRunWill) {
  const fs::path file = write("ok.yaml", base_scenario);
  const std::vector<std::string> sets = {"--set", "duration=0.01", "--set", "log.every=0.0015"};
  std::vector<std::string> validate = {"validate", file.string()};
  validate.insert(validate.end(), sets.begin(), sets.end());
  const Result v = run(validate);
  ASSERT_EQ(v.status, 0) << v.err;
  const std::string rounded = "multilift: warning: log.every = 0.0015 s is not a multiple of";
  EXPECT_EQ(v.err.rfind(rounded, 0), 0u) << v.err;
  std::vector<std::string> args = {"run", file.string(), "-o", "out", "--no-report"};
  args.insert(args.end(), sets.begin(), sets.end());
  const Result r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), v.err.substr(0, v.err.find('\n')));
}

// What the simulator finds as it is built is named as the reader's errors are: the
// ground above the load "(from --set)" (before: without it), a force profile that
// cannot be read with the reason (before: none); a sensing delay beyond the run warned of.
TEST_F(Cli, ErrorsFoundAsTheSimulatorIsBuiltAreNamedAsTheReadersAre) {
  const fs::path file = write("ok.yaml", base_scenario);
  Result r = run({"validate", file.string(), "--set", "environment.ground.z=-10"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("environment.ground.z: the load starts at z = 0 m, on or below the "
                       "ground z = -10 m"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("(from --set)"), std::string::npos) << r.err;
  const fs::path ground = write("ground.yaml", base_scenario + "environment: {ground: {z: -5}}\n");
  r = run({"validate", ground.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("ground.yaml:14: environment.ground.z:"), std::string::npos) << r.err;
  const std::string nowhere = (dir_ / "nowhere.csv").string();
  r = run({"validate", file.string(), "--set", "environment={forces: [{file: " + nowhere + "}]}"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cannot read the force profile " + nowhere + " (No such file or directory)"),
            std::string::npos)
      << r.err;
  r = run({"validate", std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/realistic-relative-n4.yaml",
           "--set", "sensing.delay=10"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("multilift: warning: sensing.delay = 10 s is not below the duration 10 s: "
                       "the law sees the initial state for the whole run"),
            std::string::npos)
      << r.err;
}

// validate predicts a run's cost (docs/hardening.md, "Cost budgets"): 55 steps logged
// every 10 give the rows of t = 0, 0.01, ..., 0.05 and the last step's, t = 0.055.
TEST_F(Cli, ValidatePredictsTheRowsAndBytesOfTheRun) {
  const fs::path file = write("ok.yaml", base_scenario);
  const std::vector<std::string> sets = {"--set", "duration=0.055", "--set", "log.every=0.01"};
  std::vector<std::string> validate = {"validate", file.string()};
  validate.insert(validate.end(), sets.begin(), sets.end());
  const Result v = run(validate);
  ASSERT_EQ(v.status, 0) << v.err;
  const std::string line = v.err.substr(0, v.err.find('\n'));
  ASSERT_EQ(line.rfind("multilift: cost: 55 steps, 7 rows of ", 0), 0u) << v.err;
  std::vector<std::string> args = {"run", file.string(), "-o", "out", "--no-report"};
  args.insert(args.end(), sets.begin(), sets.end());
  const Result r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = read_text(dir_ / "out" / "trajectory.csv");
  const auto lines = lines_of(csv);
  ASSERT_EQ(lines.size(), 1u + 7u);  // the header and the predicted rows
  const std::size_t columns = std::count(lines[0].begin(), lines[0].end(), ',') + 1;
  EXPECT_NE(line.find("7 rows of " + std::to_string(columns) + " columns"), std::string::npos)
      << line;
  // The bytes are a bound (25 a value, the longest double and its separator), which the
  // file stays within.
  const std::size_t kb = line.find(" kB of trajectory.csv"), at = line.rfind("most ", kb);
  ASSERT_NE(kb, std::string::npos) << line;
  EXPECT_LE(static_cast<double>(csv.size()), 1e3 * std::stod(line.substr(at + 5, kb - at - 5)));
}

// A 1 s run whose turbulence has a grid step of 1e-12 s took hours inside its first step;
// its 1e12 grid points are refused when the file is read, at the key's line, naming the
// option that raises the limit; nothing is written.
TEST_F(Cli, ACostBeyondTheLimitsIsRefusedBeforeTheRun) {
  const fs::path file = write(
      "wind.yaml", base_scenario +
                       "environment:\n"
                       "  wind: {mean: [3, 0, 0], turbulence: {intensity: light, grid_step: 1e-12}}\n"
                       "  drag: {payload: {quadratic: 0.01}}\n");
  for (const char* command : {"validate", "run"}) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::string> args = {command, file.string(), "--set", "duration=1"};
    if (std::string(command) == "run") args.insert(args.end(), {"-o", "out"});
    const Result r = run(args);
    // Refused before the first step: milliseconds; 10 s is far below the hours of a run.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
              10.0);
    EXPECT_EQ(r.status, 2) << command << r.err;
    EXPECT_NE(r.err.find("wind.yaml:15: environment.wind.turbulence.grid_step: duration / "
                         "grid_step = 100000000000"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--max-steps raises the limit"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  // Raised, the same file is valid; its cost is printed.
  const Result ok = run({"validate", file.string(), "--max-steps", "1e13"});
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.err.find("multilift: cost: 100 steps, 11 rows of "), std::string::npos) << ok.err;
  EXPECT_NE(ok.err.find(" turbulence grid points"), std::string::npos) << ok.err;
  // Steps and bytes, each named by its key and option.
  const Result steps = run({"validate", file.string(), "--set", "integrator.step=1e-11"});
  EXPECT_EQ(steps.status, 2);
  EXPECT_NE(steps.err.find("integrator.step: duration / integrator.step = "), std::string::npos)
      << steps.err;
  EXPECT_NE(steps.err.find(" steps, more than the limit of 1e+09"), std::string::npos)
      << steps.err;
  const Result small =
      run({"validate", file.string(), "--max-steps", "1e13", "--max-output", "1000"});
  EXPECT_EQ(small.status, 2);
  EXPECT_NE(small.err.find("log.every: trajectory.csv would take up to"), std::string::npos)
      << small.err;
  EXPECT_NE(small.err.find("--max-output raises the limit"), std::string::npos) << small.err;
  EXPECT_EQ(run({"validate", file.string(), "--max-output", "-1"}).status, 2);
}

// A sweep's cases are counted together before the first one runs: the demo's 16 cases
// of 5 s at 1 ms are 80,000 steps, so a limit of 50,000 is passed at the 11th case.
TEST_F(Cli, ASweepWhoseCasesTogetherCostTooMuchIsRefusedBeforeItStarts) {
  const Result r = run({"sweep", std::string(MULTILIFT_SOURCE_DIR) + "/sweeps/demo-epsilon-attitude.yaml",
                        "-o", "out", "--max-steps", "5e4"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("demo-epsilon-attitude.yaml: the first 11 of its 16 cases take 55000 "
                       "integrator steps in all"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--max-steps raises the limit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Cli, CsvHeaderIsTheContractAndRowsAreComplete) {
  const fs::path file = write("run.yaml", run_scenario);
  const Result r = run({"run", file.string(), "-o", "out"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = lines_of(read_text(dir_ / "out" / "trajectory.csv"));
  ASSERT_FALSE(lines.empty());
  std::string expected = "t,y_x,y_y,y_z,v_x,v_y,v_z,yd_x,yd_y,yd_z";
  for (const char* i : {"1", "2"}) {
    const std::string n = i;
    expected += ",q" + n + "_x,q" + n + "_y,q" + n + "_z,w" + n + "_x,w" + n + "_y,w" + n + "_z,R" +
                n + "_11,R" + n + "_12,R" + n + "_13,R" + n + "_21,R" + n + "_22,R" + n + "_23,R" +
                n + "_31,R" + n + "_32,R" + n + "_33,W" + n + "_x,W" + n + "_y,W" + n + "_z,f" + n +
                ",M" + n + "_x,M" + n + "_y,M" + n + "_z,tension" + n;
  }
  expected += ",energy,kinetic_internal,power,x1_x,x1_y,x1_z,x2_x,x2_y,x2_z";
  EXPECT_EQ(lines[0], expected);
  // duration 0.1 s, a row every 0.01 s, both ends included.
  ASSERT_EQ(lines.size(), 1u + 11u);
  const std::size_t columns = std::count(expected.begin(), expected.end(), ',') + 1;
  for (std::size_t k = 1; k < lines.size(); ++k)
    EXPECT_EQ(std::count(lines[k].begin(), lines[k].end(), ',') + 1, columns) << k;
  EXPECT_EQ(lines[1].substr(0, 2), "0,");
  EXPECT_EQ(lines.back().substr(0, 4), "0.1,");
  EXPECT_EQ(lines[1].find(' '), std::string::npos);
}

TEST_F(Cli, RunsAreByteIdentical) {
  const fs::path file = write("run.yaml", run_scenario);
  ASSERT_EQ(run({"run", file.string(), "-o", "a"}).status, 0);
  ASSERT_EQ(run({"run", file.string(), "-o", "b"}).status, 0);
  const std::string a = read_text(dir_ / "a" / "trajectory.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, read_text(dir_ / "b" / "trajectory.csv"));
}

TEST_F(Cli, SummaryHasResolvedScenarioStatusAndFinalState) {
  const fs::path file = write("run.yaml", run_scenario);
  const Result r = run({"run", file.string(), "-o", "out"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["multilift_version"], MULTILIFT_VERSION_FOR_TEST);
  EXPECT_EQ(j["steps"], 100);
  EXPECT_DOUBLE_EQ(j["t_final"].get<double>(), 0.1);
  EXPECT_GE(j["wall_seconds"].get<double>(), 0.0);
  const json& s = j["scenario"];
  EXPECT_EQ(s["gravity"], 9.81);
  EXPECT_EQ(s["integrator"]["method"], "rkmk4");
  EXPECT_EQ(s["log"]["every"], 0.01);
  EXPECT_EQ(s["payload"]["velocity"], json::array({0.0, 0.0, 0.0}));
  EXPECT_EQ(s["vehicles"].size(), 2u);
  const json& x = j["final_state"];
  EXPECT_EQ(x["y"].size(), 3u);
  EXPECT_EQ(x["y_dot"].size(), 3u);
  ASSERT_EQ(x["vehicles"].size(), 2u);
  for (const char* k : {"q", "omega", "Omega"}) EXPECT_EQ(x["vehicles"][1][k].size(), 3u) << k;
  EXPECT_EQ(x["vehicles"][1]["R"].size(), 3u);
  EXPECT_TRUE(j["figures"].is_object());
  // Every figure is named as over every step or over the logged rows, once.
  std::set<std::string> named;
  for (const char* kind : {"every_step", "logged_rows"})
    for (const json& k : j["figures_over"][kind]) {
      EXPECT_TRUE(j["figures"].contains(k.get<std::string>())) << k;
      EXPECT_TRUE(named.insert(k.get<std::string>()).second) << k;
    }
  EXPECT_EQ(named.size(), j["figures"].size());
  for (const char* k : {"min_tension1", "peak_M1"})
    EXPECT_NE(std::find(j["figures_over"]["every_step"].begin(),
                        j["figures_over"]["every_step"].end(), k),
              j["figures_over"]["every_step"].end())
        << k;
  // One minimum tension of the run, every step, every link (the sweep metric's name); the
  // logged rows' is named apart (it was tension_min, read as the run's), and is no lower.
  const json& f = j["figures"];
  EXPECT_EQ(f["min_tension"], std::min(f["min_tension1"].get<double>(),
                                       f["min_tension2"].get<double>()));
  EXPECT_NE(std::find(j["figures_over"]["every_step"].begin(),
                      j["figures_over"]["every_step"].end(), "min_tension"),
            j["figures_over"]["every_step"].end());
  EXPECT_GE(f["logged_tension_min"].get<double>(), f["min_tension"].get<double>());
  EXPECT_FALSE(f.contains("tension_min"));

  // The resolved scenario is itself a valid scenario that resolves to itself.
  const fs::path again = write("again.json", s.dump());
  const Result v = run({"validate", again.string()});
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_EQ(json::parse(v.out), s);
}

// A rigid load's attitude and body-rate errors are logged as signed components; their
// figures are those of the norms, over the same rows: recomputed here from the CSV.
TEST_F(Cli, RigidLoadErrorFiguresAreTheNormsOverTheLoggedRows) {
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/rigid-triangle-n3.yaml";
  const Result r = run({"run", file, "--set", "duration=1", "-o", "out", "--no-report"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  std::istringstream csv(read_text(dir_ / "out" / "trajectory.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::stringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto at = [&](const std::string& c) {
    const auto it = std::find(header.begin(), header.end(), c);
    EXPECT_NE(it, header.end()) << c;
    return static_cast<std::size_t>(it - header.begin());
  };
  for (const std::string stem : {"eR0", "eW0"}) {
    const std::size_t x = at(stem + "_x");
    ASSERT_EQ(at(stem + "_z"), x + 2);
    double peak = 0.0, last = -1.0;
    std::size_t rows = 0;
    std::istringstream body(csv.str());
    std::getline(body, line);  // the header
    for (; std::getline(body, line); ++rows) {
      std::vector<double> v;
      for (std::stringstream c(line); std::getline(c, line, ',');) v.push_back(std::stod(line));
      last = std::sqrt(v[x] * v[x] + v[x + 1] * v[x + 1] + v[x + 2] * v[x + 2]);
      peak = std::max(peak, last);
    }
    EXPECT_EQ(rows, 101u);
    const std::string name = stem == "eR0" ? "e_R0" : "e_Omega0";
    const json& f = j["figures"];
    ASSERT_TRUE(f.contains("peak_" + name)) << name;
    // The CSV rounds each component to the shortest text that reads back the same double,
    // so the norms agree to the last bits of the sum: 1e-15 relative.
    EXPECT_NEAR(f["peak_" + name].get<double>(), peak, 1e-15 * peak) << name;
    EXPECT_NEAR(f["final_" + name].get<double>(), last, 1e-15 * std::max(last, 1e-300)) << name;
    EXPECT_GT(peak, 0.0) << name;
    const json& logged = j["figures_over"]["logged_rows"];
    EXPECT_NE(std::find(logged.begin(), logged.end(), "peak_" + name), logged.end()) << name;
  }
}

TEST_F(Cli, DefaultOutputFolderIsResultsSlashName) {
  const fs::path file = write("run.yaml", run_scenario);
  const fs::path cwd = dir_ / "work";
  fs::create_directory(cwd);
  const Result r = run({"run", file.string()}, cwd);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(cwd / "results" / "cases" / "trajectory.csv"));
  EXPECT_TRUE(fs::is_regular_file(cwd / "results" / "cases" / "summary.json"));
  EXPECT_EQ(r.out, "results/cases\n");
}

// Before: -o "" wrote the default folder without a word, and plot said of a missing
// path or a file that it "holds no trajectory.csv".
TEST_F(Cli, AnEmptyOutputNameAndAPlotOfNoFolderAreRefused) {
  const fs::path file = write("run.yaml", run_scenario);
  const fs::path cwd = dir_ / "work";
  fs::create_directory(cwd);
  Result r = run({"run", file.string(), "-o", ""}, cwd);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--output: an empty folder name"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(cwd / "results"));
  r = run({"plot", (dir_ / "nowhere").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nowhere does not exist"), std::string::npos) << r.err;
  r = run({"plot", file.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("run.yaml is not a folder"), std::string::npos) << r.err;
}

TEST_F(Cli, UnwritableOutputExitsThree) {
  const fs::path file = write("run.yaml", run_scenario);
  write("plain-file", "x");
  // A folder cannot be made inside a regular file (true even for root).
  Result r = run({"run", file.string(), "-o", (dir_ / "plain-file" / "out").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("plain-file"), std::string::npos) << r.err;
  // The folder exists but trajectory.csv cannot be created in it.
  fs::create_directories(dir_ / "blocked" / "trajectory.csv");
  r = run({"run", file.string(), "-o", (dir_ / "blocked").string()});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("trajectory.csv"), std::string::npos) << r.err;
}

TEST_F(Cli, FailedRunExitsOneAndKeepsData) {
  // A moment this large spins vehicle 1 up until its power M·Ω overflows, some steps in
  // (the axisymmetric inertia keeps Ω × JΩ at zero meanwhile): the run stops before the
  // first row that would hold an inf.
  const fs::path file = write("run.yaml", base_scenario);
  const Result r = run({"run", file.string(), "-o", "out", "--set",
                        "controller.moment=[[3e154, 3e154, 0], [0, 0, 0]]", "--set",
                        "vehicles.1.inertia=[0.08, 0.08, 0.13]", "--set", "log.every=0.001"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("multilift: error:"), std::string::npos) << r.err;
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  EXPECT_NE(j["status"], "ok");
  EXPECT_FALSE(j["status"].get<std::string>().empty());
  const auto lines = lines_of(read_text(dir_ / "out" / "trajectory.csv"));
  EXPECT_GE(lines.size(), 3u) << "the header and the rows before the failure are kept";
  EXPECT_LT(lines.size(), 50u);
  EXPECT_EQ(read_text(dir_ / "out" / "trajectory.csv").find("inf"), std::string::npos);
  EXPECT_EQ(r.out, "out\n");
}

TEST_F(Cli, ACrashExitsFiveALossFourWithTheOutcomeInTheSummary) {
  // The shipped one-vehicle drop without thrust falls at g from z = 0: it reaches a
  // ground 3 m below at sqrt(2 * 3 / g) s (test_outcome.cpp checks the time to 1e-10 s).
  const std::string drop = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/free-fall-check.yaml";
  const Result crash = run({"run", drop, "-o", "crash", "--no-report", "--set",
                            "controller.thrust=[0]", "--set", "environment={ground: {z: 3}}"});
  EXPECT_EQ(crash.status, 5) << crash.err;
  EXPECT_NE(crash.err.find("multilift: crashed: the load reached the ground"), std::string::npos)
      << crash.err;
  const json c = json::parse(read_text(dir_ / "crash" / "summary.json"));
  EXPECT_EQ(c["outcome"]["result"], "crashed");
  EXPECT_NEAR(c["outcome"]["t"].get<double>(), std::sqrt(6.0 / 9.81), 1e-10);
  EXPECT_EQ(c["t_final"], c["outcome"]["t"]);
  EXPECT_NE(c["status"], "ok");
  // The last row is the instant of the contact.
  const auto rows = lines_of(read_text(dir_ / "crash" / "trajectory.csv"));
  ASSERT_GE(rows.size(), 2u);
  EXPECT_NEAR(std::stod(rows.back()), std::sqrt(6.0 / 9.81), 1e-12);

  // A bound of 1e-3 m on a load that starts on its reference and falls: lost in the
  // first steps; with stop: false the run goes on to its duration and still exits 4.
  for (const char* stop : {"true", "false"}) {
    const Result lost =
        run({"run", drop, "-o", "lost", "--no-report", "--set", "controller.thrust=[0]", "--set",
             std::string("termination={load_error: 1e-3, stop: ") + stop + "}"});
    EXPECT_EQ(lost.status, 4) << lost.err;
    EXPECT_NE(lost.err.find("multilift: lost: the load"), std::string::npos) << lost.err;
    const json l = json::parse(read_text(dir_ / "lost" / "summary.json"));
    EXPECT_EQ(l["outcome"]["result"], "lost");
    EXPECT_LT(l["outcome"]["t"].get<double>(), 0.1);
    EXPECT_EQ(l["t_final"].get<double>() == 2.0, std::string(stop) == "false") << stop;
    if (std::string(stop) == "false")
      EXPECT_NE(lost.err.find("termination.stop: false: the run went on to t = 2 s"),
                std::string::npos)
          << lost.err;
  }
  // A completed run says so.
  const Result done = run({"run", drop, "-o", "done", "--no-report"});
  EXPECT_EQ(done.status, 0) << done.err;
  const json d = json::parse(read_text(dir_ / "done" / "summary.json"));
  EXPECT_EQ(d["outcome"]["result"], "completed");
  EXPECT_EQ(d["outcome"]["reason"], "");
  EXPECT_EQ(d["outcome"]["t"], 2.0);
}

TEST_F(Cli, WarnsWhenLogIntervalIsNotAMultipleOfTheStep) {
  const fs::path file = write("run.yaml", base_scenario);
  const Result r = run({"run", file.string(), "-o", "out", "--set", "integrator.step=0.003",
                        "--set", "log.every=0.01", "--set", "duration=0.03"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.009 s"), std::string::npos) << r.err;
}

TEST_F(Cli, SaturationWarningsReachTheOutputAndTheSummary) {
  // tests/data/light-rotors-n3.yaml saturates its rotors (tests/test_simulator.cpp,
  // RunWarnings): the lines are printed as they are listed in summary.json, the one
  // list the results index counts too (python/multilift/index.py).
  const std::string scenario =
      std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/light-rotors-n3.yaml";
  const Result r = run({"run", scenario, "-o", "out", "--no-report", "--set", "duration=2"});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  const auto& warnings = j["warnings"];
  std::size_t saturation = 0;
  for (const auto& w : warnings) {
    const std::string line = w.get<std::string>();
    EXPECT_NE(r.err.find("multilift: warning: " + line + "\n"), std::string::npos) << line;
    saturation += line.find("a rotor at its limit for") != std::string::npos &&
                  line.find(" s of 2 s (") != std::string::npos;
  }
  EXPECT_EQ(saturation, 3u) << r.err;
  std::size_t printed = 0;
  for (std::size_t at = r.err.find("multilift: warning: "); at != std::string::npos;
       at = r.err.find("multilift: warning: ", at + 1))
    ++printed;
  EXPECT_EQ(printed, warnings.size()) << r.err;
}

// validate says the attitude gains each vehicle flies with, one line per vehicle on
// stderr (stdout stays the resolved scenario, JSON), and where they come from.
TEST_F(Cli, ValidatePrintsEachVehiclesAttitudeGains) {
  const std::string scenario =
      std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/light-rotors-n3.yaml";
  const Result plain = run({"validate", scenario});
  ASSERT_EQ(plain.status, 0) << plain.err;
  // ω_n = sqrt(k_R/(ε² J)) = sqrt(9/(0.04 · 0.012)), ζ = k_Ω/(2 ε ω_n J).
  EXPECT_NE(plain.err.find("multilift: vehicle 2 attitude gains: k_R = 9, k_Omega = 3 "
                           "(controller.gains; omega_n = 136.931 rad/s, damping 4.56435 about "
                           "J_max = 0.012 kg m^2)\n"),
            std::string::npos)
      << plain.err;
  const Result sized = run({"validate", scenario, "--set",
                            "controller.gains.attitude={natural_frequency: auto, damping: 0.7}",
                            "--set", "vehicles.3.gains={k_R: 0.5, k_Omega: 0.2}"});
  ASSERT_EQ(sized.status, 0) << sized.err;
  const json j = json::parse(sized.out);  // stdout: the scenario alone
  EXPECT_EQ(j["controller"]["gains"]["attitude"]["natural_frequency"], "auto");
  EXPECT_FALSE(j["controller"]["gains"].contains("k_R"));
  EXPECT_EQ(j["vehicles"][2]["gains"], json({{"k_R", 0.5}, {"k_Omega", 0.2}}));
  // f_h = (0.6 + 0.3/3) 9.81 N; at a 30° error f_h cos 30°, whose margin to the lower
  // limit is the least: M_h = sqrt(2) 0.15 (9 - 0.2) (f_h cos 30°/4 - 0.2)/4.4 N m;
  // k_R = ε² 2 M_h, ω_n = sqrt(2 M_h / J), k_Ω = 2 ζ ε ω_n J.
  EXPECT_NE(sized.err.find("multilift: vehicle 1 attitude gains: k_R = 0.0436737, k_Omega = "
                           "0.0320501 (controller.gains.attitude: natural_frequency auto, from "
                           "the 0.545921 N m the rotors make at the thrusts from a 30 deg error "
                           "to hover (f_h cos 30 deg to f_h = 6.867 N); omega_n = 9.53871 rad/s, "
                           "damping 0.7 about J_max = 0.012 kg m^2)\n"),
            std::string::npos)
      << sized.err;
  EXPECT_NE(sized.err.find("multilift: vehicle 3 attitude gains: k_R = 0.5, k_Omega = 0.2 "
                           "(vehicles.3.gains; "),
            std::string::npos)
      << sized.err;
  // The resolved scenario reads back to itself.
  const fs::path again = write("again.json", sized.out);
  const Result v = run({"validate", again.string()});
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_EQ(json::parse(v.out), j);
}

// A run keeps the gains validate prints in summary.json's attitude_gains, where they were
// chosen (sized, or a vehicle's own); a run of controller.gains' k_R, k_Omega as written
// has no such key. The figures are validate's above.
TEST_F(Cli, ARunKeepsTheAttitudeGainsItChoseInItsSummary) {
  const std::string scenario =
      std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/light-rotors-n3.yaml";
  const Result plain =
      run({"run", scenario, "-o", "plain", "--no-report", "--set", "duration=0.01"});
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_FALSE(json::parse(read_text(dir_ / "plain" / "summary.json")).contains("attitude_gains"));
  const Result sized =
      run({"run", scenario, "-o", "sized", "--no-report", "--set", "duration=0.01", "--set",
           "controller.gains.attitude={natural_frequency: auto, damping: 0.7}", "--set",
           "vehicles.3.gains={k_R: 0.5, k_Omega: 0.2}"});
  ASSERT_EQ(sized.status, 0) << sized.err;
  const json g = json::parse(read_text(dir_ / "sized" / "summary.json"))["attitude_gains"];
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0]["vehicle"], 1);
  // The sizing of ValidatePrintsEachVehiclesAttitudeGains (f_h cos 30° binding), to the
  // digits printed there.
  EXPECT_NEAR(g[0]["k_R"].get<double>(), 0.0436737, 5e-8);
  EXPECT_NEAR(g[0]["k_Omega"].get<double>(), 0.0320501, 5e-8);
  EXPECT_EQ(g[0]["source"], "controller.gains.attitude");
  EXPECT_NEAR(g[0]["natural_frequency"].get<double>(), 9.53871, 5e-5);
  EXPECT_EQ(g[0]["damping"], 0.7);
  EXPECT_EQ(g[0]["automatic"], true);
  EXPECT_EQ(g[2],
            json({{"vehicle", 3}, {"k_R", 0.5}, {"k_Omega", 0.2}, {"source", "vehicles.3.gains"}}));
}

// validate and run warn, on stderr as the other warnings, of an attitude loop sized
// faster than the rotors' lag lets it be: rotors-relative-n4 (τ = 0.03 s) asked for
// ω_n = 50 rad/s at ζ = 0.7, above 2 ζ/τ = 46.67 rad/s; the shipped gains are not.
TEST_F(Cli, ValidateAndRunWarnOfAnAttitudeLoopFasterThanTheRotorsLag) {
  const std::string scenario =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/rotors-relative-n4.yaml";
  const std::string fast =
      "controller.gains={k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, epsilon: 0.2, "
      "attitude: {natural_frequency: 50, damping: 0.7}}";
  const std::string expected =
      "multilift: warning: vehicle 3: controller.gains.attitude asks for an attitude loop of "
      "natural_frequency 50 rad/s, above the 2 damping / time_constant = 46.6667 rad/s that its "
      "rotors' lag (vehicles.3.rotors.time_constant = 0.03 s) can follow";
  const Result plain = run({"validate", scenario});
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_EQ(plain.err.find("time_constant"), std::string::npos) << plain.err;
  const Result v = run({"validate", scenario, "--set", fast});
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_NE(v.err.find(expected), std::string::npos) << v.err;
  const Result r = run({"run", scenario, "--set", fast, "--set", "duration=0.01", "--no-report",
                        "-o", "out"});
  EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
}

TEST_F(Cli, QuietWhenStderrIsNotATerminal) {
  const fs::path file = write("run.yaml", base_scenario);
  const Result r = run({"run", file.string(), "-o", "out"});
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.err, "");
}

TEST_F(Cli, SingularityMidRunIsNamedWithItsTimeAndKeepsTheRowsBefore) {
  // F_d turns through the heading s_d near t = 0.2 s (tests/data/singular-heading.yaml).
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/singular-heading.yaml";
  const Result r = run({"run", file, "-o", "out", "--no-report"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("s_d is parallel to F_d in (17) at t = 0.2"), std::string::npos) << r.err;
  const std::string csv = read_text(dir_ / "out" / "trajectory.csv");
  const auto lines = lines_of(csv);
  EXPECT_GE(lines.size(), 10u) << "rows up to the singularity are kept";
  for (const char* bad : {"nan", "inf"}) EXPECT_EQ(csv.find(bad), std::string::npos) << bad;
  for (std::size_t k = 1; k < lines.size(); ++k)
    EXPECT_EQ(std::count(lines[k].begin(), lines[k].end(), ','),
              std::count(lines[0].begin(), lines[0].end(), ','))
        << "row " << k << " is complete";
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  EXPECT_NE(j["status"].get<std::string>().find("parallel"), std::string::npos);
}

TEST_F(Cli, CoplanarLinksInTheInertialModeStopTheRunAtOnce) {
  // (21) needs S Sᵀ invertible: four links all in the vertical x-z plane.
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-inertial-n4.yaml";
  std::vector<std::string> args = {"run", file, "-o", "out", "--no-report"};
  const char* theta[4] = {"0", "180", "0", "180"};
  for (int i = 0; i < 4; ++i) {
    args.push_back("--set");
    args.push_back("vehicles." + std::to_string(i + 1) + ".link_direction={theta: " + theta[i] +
                   ", phi: " + std::to_string(20 + 10 * i) + "}");
  }
  const Result r = run(args);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("S Sᵀ in (21) is singular"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at t = 0 s"), std::string::npos) << r.err;
  const auto lines = lines_of(read_text(dir_ / "out" / "trajectory.csv"));
  ASSERT_GE(lines.size(), 1u);
  EXPECT_EQ(lines[0].rfind("t,y_x,", 0), 0u) << "the header is written";
}

TEST_F(Cli, PlotMakesFiguresAndReplayOfARunFolder) {
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/free-fall-check.yaml";
  ASSERT_EQ(run({"run", file, "-o", "out", "--no-report", "--set", "duration=0.2"}).status, 0);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "figures"));
  const Result r = run({"plot", "out"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"snapshot", "load_position", "errors", "forces"})
    for (const char* ext : {".png", ".svg"})
      EXPECT_GT(fs::file_size(dir_ / "out" / "figures" / (std::string(f) + ext)), 1000u)
          << f << ext;
  EXPECT_GT(fs::file_size(dir_ / "out" / "replay.html"), 10000u);
  EXPECT_EQ(run({"plot", "nowhere"}).status, 2);
}

TEST_F(Cli, InterruptStopsTheRunAndKeepsWhatItLogged) {
  // SIGINT during a long run: exit 130 within a second or so, the rows so far and a
  // summary saying where it stopped.
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";
  const std::string out = (dir_ / "out").string();
  std::vector<std::string> storage = {MULTILIFT_CLI_PATH, "run", file, "-o", out, "--set",
                                      "duration=1000"};
  std::vector<char*> argv;
  for (std::string& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, MULTILIFT_CLI_PATH, &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // Wait until the run has written rows, then interrupt it.
  const fs::path csv = dir_ / "out" / "trajectory.csv";
  for (int k = 0; k < 200 && !(fs::exists(csv) && fs::file_size(csv) > 100000); ++k)
    ::usleep(20000);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int wstatus = 0;
  ::waitpid(pid, &wstatus, 0);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 130);
  const json j = json::parse(read_text(dir_ / "out" / "summary.json"));
  EXPECT_NE(j["status"].get<std::string>().find("interrupted at t = "), std::string::npos);
  EXPECT_LT(j["t_final"].get<double>(), 1000.0);
  const auto lines = lines_of(read_text(csv));
  EXPECT_GT(lines.size(), 10u);
  EXPECT_EQ(std::count(lines.back().begin(), lines.back().end(), ','),
            std::count(lines[0].begin(), lines[0].end(), ','));
}

TEST_F(Cli, DivergingClosedLoopStopsWithAMessageAndNoNaN) {
  // With ε = 0.9 the attitude loop is too slow for the paper's relative example: the
  // errors grow until the law's terms overflow. The run must say so and stop cleanly.
  const std::string file = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";
  const Result r =
      run({"run", file, "-o", "out", "--no-report", "--set", "controller.gains.epsilon=0.9"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("diverging at t = "), std::string::npos) << r.err;
  const std::string csv = read_text(dir_ / "out" / "trajectory.csv");
  for (const char* bad : {"nan", "inf"}) EXPECT_EQ(csv.find(bad), std::string::npos) << bad;
  EXPECT_GT(lines_of(csv).size(), 100u);
}

TEST_F(Cli, TextThatIsNotUtf8IsBadInputNamingItsLine) {
  // A byte 0xFF in the name (file, and --set): exit 2 with the file, line and column or
  // key, nothing written, and the byte shown escaped, never raw.
  const std::string base = base_scenario;
  const fs::path bad = write("bad.yaml",
                             "name: \"bad\xff"
                             "name\"\n" +
                                 base);
  const std::vector<std::vector<std::string>> commands = {
      {"validate", bad.string()},
      {"run", bad.string(), "--no-report", "-o", (dir_ / "out").string()}};
  for (const auto& args : commands) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args[0] << r.err;
    EXPECT_NE(r.err.find("bad.yaml:1: not UTF-8 text: byte 0xFF at column 11"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  const fs::path good = write("good.yaml", base);
  const Result r = run({"run", good.string(), "--no-report", "-o", (dir_ / "out").string(), "--set",
                        "name=bad\xff"
                        "name"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("name=bad\\xFFname' is not UTF-8 text"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\xff'), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Cli, ARowThatWouldHoldAnOverflowIsNeverWritten) {
  // A finite state whose energy overflows (|ẏ| = 1e200 m/s): the run fails at once,
  // exit 1, naming the column, and the CSV holds its header only, no inf.
  const fs::path s = write("s.yaml", base_scenario);
  const Result r = run({"run", s.string(), "--no-report", "-o", (dir_ / "out").string(), "--set",
                        "payload.velocity=[1e200, 0, 0]"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("the logged quantity energy is not finite (inf)"), std::string::npos)
      << r.err;
  const std::string csv = read_text(dir_ / "out" / "trajectory.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
  EXPECT_EQ(read_text(dir_ / "out" / "summary.json").find("null,"), std::string::npos);
}

TEST_F(Cli, ValidateWarnsOfWaypointsFarOutsideTheirBox) {
  // The example of docs/references.md, "waypoints": 0.76 m outside the points' box with
  // order7, 0.23 m with snap, against 10 % of the longest leg, 0.458 m.
  const fs::path file = write("ok.yaml", base_scenario);
  const std::string points =
      "reference={type: waypoints, points: [[0,0,0],[4,2,-1],[7,-1,-1],[10,0,-1]], speed: 1";
  const Result order7 = run({"validate", file.string(), "--set", points + ", minimize: order7}"});
  ASSERT_EQ(order7.status, 0) << order7.err;
  EXPECT_NE(order7.err.find("multilift: warning: reference: y_d leaves the waypoints' bounding "
                            "box by 0.76"),
            std::string::npos)
      << order7.err;
  const Result snap = run({"validate", file.string(), "--set", points + "}"});
  ASSERT_EQ(snap.status, 0) << snap.err;
  EXPECT_EQ(snap.err.find("warning"), std::string::npos) << snap.err;  // the cost alone
  EXPECT_EQ(json::parse(snap.out)["reference"]["minimize"], "snap");  // the default, resolved
}

// Lost flights are counted as lost at the end of a sweep, not as failed runs: both cases
// of the paper's run end at the termination criterion (the load 1e-9 m off y_d at once).
TEST_F(Cli, ASweepCountsLostCasesAsLost) {
  const fs::path file =
      write("lost.yaml", "name: lost\nbase: " + std::string(MULTILIFT_SOURCE_DIR) +
                             "/scenarios/paper-relative-n4.yaml\n"
                             "set:\n  duration: 0.2\n  termination: {load_error: 1e-9}\n"
                             "grid:\n  controller.gains.k_y: [8, 9]\nsave: none\n");
  const Result r = run({"sweep", file.string(), "-o", "out", "--no-report"});
  EXPECT_NE(r.err.find("0 of 2 cases ok, 2 lost ("), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(" failed"), std::string::npos) << r.err;
}

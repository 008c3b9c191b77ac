// The multilift command line: run and validate scenario files.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <thread>

#include "multilift/io/csv_writer.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/model/model.hpp"
#include "multilift/sim/open_loop.hpp"
#include "multilift/sim/simulation.hpp"
#include "multilift/version.hpp"

namespace {

using namespace multilift;

enum ExitStatus : int { exit_ok = 0, exit_run_failed = 1, exit_bad_input = 2, exit_output = 3 };

constexpr const char* exit_status_text =
    "Exit status:\n"
    "  0  the run finished (or the scenario is valid)\n"
    "  1  the run failed, e.g. the state stopped being finite; the rows logged so far\n"
    "     and summary.json (with the error as its status) are kept\n"
    "  2  bad input: the scenario file or the command line was rejected\n"
    "  3  the output could not be written\n";

void error(const std::string& message) {
  std::cerr << "multilift: error: " << message << "\n";
}
void warning(const std::string& message) {
  std::cerr << "multilift: warning: " << message << "\n";
}

// Loads the scenario and builds everything a run needs, or reports why not.
struct Prepared {
  Scenario scenario;
  std::unique_ptr<Model> model;
};

bool prepare(const std::string& path, const std::vector<std::string>& sets, Prepared& p) {
  try {
    p.scenario = load_scenario_file(path, sets);
    p.model = std::make_unique<Model>(model_parameters(p.scenario));
    return true;
  } catch (const ScenarioError& e) {
    error(e.what());
  } catch (const std::exception& e) {
    error(path + ": " + e.what());
  }
  return false;
}

// Records a few figures for summary.json while passing samples on to the CSV file.
class FigureSink final : public SampleSink {
 public:
  explicit FigureSink(SampleSink& next) : next_(next) {}
  void write(const Sample& s) override {
    if (first_) energy_initial_ = s.E.total();
    first_ = false;
    energy_final_ = s.E.total();
    for (double t : s.a.tension) {
      min_tension_ = std::min(min_tension_, t);
      max_tension_ = std::max(max_tension_, t);
    }
    next_.write(s);
  }
  Figures figures() const {
    if (first_) return {};
    return {{"energy_initial", energy_initial_},
            {"energy_final", energy_final_},
            {"tension_min", min_tension_},
            {"tension_max", max_tension_}};
  }

 private:
  SampleSink& next_;
  bool first_ = true;
  double energy_initial_ = 0.0, energy_final_ = 0.0;
  double min_tension_ = std::numeric_limits<double>::infinity();
  double max_tension_ = -std::numeric_limits<double>::infinity();
};

// "\r[ 42%] t = 4.20 s of 10.00 s" on a terminal, a few times a second.
class ProgressLine {
 public:
  ProgressLine(const std::atomic<double>& fraction, double duration)
      : fraction_(fraction), duration_(duration) {
    if (!isatty(STDERR_FILENO)) return;
    thread_ = std::thread([this] {
      std::unique_lock lock(mutex_);
      while (!done_) {
        draw(fraction_.load(std::memory_order_relaxed));
        wake_.wait_for(lock, std::chrono::milliseconds(250));
      }
    });
  }
  ~ProgressLine() { stop(); }

  void stop() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
    draw(fraction_.load());
    std::fputc('\n', stderr);
  }

 private:
  void draw(double f) const {
    f = std::clamp(f, 0.0, 1.0);
    std::fprintf(stderr, "\r[%3d%%] t = %.2f s of %.2f s", static_cast<int>(f * 100.0),
                 f * duration_, duration_);
    std::fflush(stderr);
  }

  const std::atomic<double>& fraction_;
  double duration_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

std::size_t log_stride(const Scenario& s) {
  const double ratio = s.log.every / s.integrator.step;
  const double stride = std::max(1.0, std::round(ratio));
  if (std::abs(ratio - stride) > 1e-9 * ratio) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "log.every = %g s is not a multiple of integrator.step = %g s; logging every "
                  "%.0f steps, i.e. every %g s",
                  s.log.every, s.integrator.step, stride, stride * s.integrator.step);
    warning(buf);
  }
  return static_cast<std::size_t>(stride);
}

int run_command(const std::string& path, const std::vector<std::string>& sets,
                std::string out_dir) {
  Prepared p;
  if (!prepare(path, sets, p)) return exit_bad_input;
  const Scenario& s = p.scenario;
  const Model& model = *p.model;

  std::unique_ptr<InputSource> inputs;
  std::unique_ptr<Reference> reference;
  try {
    inputs = make_input_source(s, model);
    reference = make_reference(s);
  } catch (const std::exception& e) {
    error(path + ": " + e.what());
    return exit_bad_input;
  }
  SimulationConfig config;
  config.duration = s.duration;
  config.step = s.integrator.step;
  config.log_stride = log_stride(s);
  config.method = s.integrator.method;

  if (out_dir.empty()) out_dir = (std::filesystem::path("results") / s.name).string();
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    error("cannot create the output folder " + out_dir + ": " + ec.message());
    return exit_output;
  }
  const std::string csv_path = (std::filesystem::path(out_dir) / "trajectory.csv").string();
  const std::string summary_path = (std::filesystem::path(out_dir) / "summary.json").string();

  std::unique_ptr<CsvWriter> csv;
  try {
    csv = std::make_unique<CsvWriter>(csv_path, model);
  } catch (const std::exception& e) {
    error(e.what());
    return exit_output;
  }
  FigureSink sink(*csv);

  std::atomic<double> progress{0.0};
  SimulationOutcome outcome;
  {
    ProgressLine line(progress, s.duration);
    try {
      outcome = simulate(model, initial_state(s), *inputs, *reference, config, sink, &progress);
    } catch (const std::exception& e) {
      outcome.ok = false;
      outcome.error = e.what();
    }
  }

  int status = outcome.ok ? exit_ok : exit_run_failed;
  if (!outcome.ok) error("the run failed: " + outcome.error);
  try {
    csv->close();
  } catch (const std::exception& e) {
    error(e.what());
    status = exit_output;
  }
  try {
    write_text_file(summary_path, summary_json(s, outcome, sink.figures()));
  } catch (const std::exception& e) {
    error(e.what());
    status = exit_output;
  }
  std::cout << out_dir << std::endl;
  return status;
}

int validate_command(const std::string& path, const std::vector<std::string>& sets) {
  Prepared p;
  if (!prepare(path, sets, p)) return exit_bad_input;
  std::cout << scenario_json(p.scenario) << std::flush;
  return exit_ok;
}

void add_set_option(CLI::App& cmd, std::vector<std::string>& sets) {
  cmd.add_option("--set", sets,
                 "Override a scenario key before validation: key.path=value. The value is "
                 "YAML (0.8, rk4, [0, 0, 1], {theta: 90, phi: 80}); list entries are "
                 "numbered from 1 (vehicles.2.mass=0.8). Repeat for several keys; applied "
                 "in order.")
      ->allow_extra_args(false)
      ->type_name("KEY.PATH=VALUE");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "multilift: simulates n quadrotors carrying a point-mass load on rigid links "
      "(Lee, Sreenath, Kumar, CDC 2013).\nScenario keys and their defaults are listed in "
      "README.md.",
      "multilift"};
  app.set_version_flag("--version", std::string("multilift ") + version);
  app.require_subcommand(1);
  app.footer(exit_status_text);

  std::string scenario_path, out_dir;
  std::vector<std::string> sets;

  CLI::App* run = app.add_subcommand(
      "run",
      "Simulate a scenario. Writes DIR/trajectory.csv (one row per logged time, the "
      "columns of the output contract) and DIR/summary.json (resolved scenario, status, "
      "timing, final state), then prints DIR on stdout.");
  run->add_option("SCENARIO", scenario_path, "Scenario file (YAML)")->required();
  run->add_option("-o,--output", out_dir,
                  "Output folder, created if needed (default: results/<scenario name>/)")
      ->type_name("DIR");
  add_set_option(*run, sets);
  run->footer(exit_status_text);

  CLI::App* validate = app.add_subcommand(
      "validate", "Check a scenario and print it resolved (every default filled in) as JSON.");
  validate->add_option("SCENARIO", scenario_path, "Scenario file (YAML)")->required();
  add_set_option(*validate, sets);
  validate->footer(exit_status_text);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and --version exit 0; every other parse error is bad input.
    return app.exit(e) == 0 ? exit_ok : exit_bad_input;
  }
  if (run->parsed()) return run_command(scenario_path, sets, out_dir);
  return validate_command(scenario_path, sets);
}

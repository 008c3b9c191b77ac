// The multilift command line: run and validate scenario files.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <thread>

#include "interrupt.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/run_folder.hpp"
#include "multilift/io/scenario_schema.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/sim/run_cost.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/sweep/sweep_spec.hpp"
#include "multilift/io/terminal_text.hpp"
#include "multilift/spec/format.hpp"
#include "multilift/version.hpp"
#include "report.hpp"
#include "sweep_command.hpp"

namespace {

using namespace multilift;

enum ExitStatus : int {
  exit_ok = 0,
  exit_run_failed = 1,
  exit_bad_input = 2,
  exit_output = 3,
  exit_lost = 4,
  exit_crashed = 5,
  exit_internal = 70,
  exit_interrupted = 130
};

constexpr const char* exit_status_text =
    "Exit status:\n"
    "  0  the run finished (or the scenario is valid)\n"
    "  1  the run failed: a singularity of the control law (named, with the time and\n"
    "     vehicle) or a state that stopped being finite; the rows logged so far and\n"
    "     summary.json (with the error as its status) are kept\n"
    "  2  bad input: the scenario file or the command line was rejected, or the run's\n"
    "     cost is beyond --max-steps or --max-output (the key responsible is named)\n"
    "  3  the output (CSV, summary, figures or replay page) could not be written\n"
    "  4  the flight was lost: a criterion of the scenario's `termination` section was\n"
    "     violated (summary.json's outcome says which, and when)\n"
    "  5  the flight crashed: the load or a vehicle reached environment.ground\n"
    "  70  internal error: a defect of multilift (please report it with the message)\n"
    "  130  interrupted (Ctrl-C, SIGTERM or SIGHUP): the run stops after the current step and\n"
    "     keeps its rows and summary.json (figures are skipped, or ended); a second\n"
    "     Ctrl-C ends it at once\n";

// The statuses of the commands that do not run a scenario.
constexpr const char* validate_status_text =
    "Exit status:\n"
    "  0  the scenario is valid: printed resolved, as JSON\n"
    "  2  bad input: the scenario file or the command line was rejected (file, line, key),\n"
    "     or its cost is beyond --max-steps or --max-output\n"
    "  70  internal error: a defect of multilift (please report it with the message)\n";
constexpr const char* plot_status_text =
    "Exit status:\n"
    "  0  the figures and the replay page (or the index) were written\n"
    "  2  bad input: DIR holds no run (no trajectory.csv), or its files cannot be read\n"
    "  3  the figures, the replay page or the index could not be written\n"
    "  70  internal error: a defect of multilift (please report it with the message)\n"
    "  130  interrupted (Ctrl-C, SIGTERM or SIGHUP): the figures finished are kept\n";
constexpr const char* schema_status_text =
    "Exit status:\n"
    "  0  printed\n"
    "  2  bad input: the command line was rejected\n"
    "  70  internal error: a defect of multilift (please report it with the message)\n";

void error(const std::string& message) {
  std::cerr << "multilift: error: " << terminal_text(message) << "\n";
}
// One line per rejected key, so that each reads "multilift: error: FILE:LINE: KEY: ...".
void error(const ScenarioError& e) {
  for (const ScenarioError& one : e.errors()) error(one.what());
  if (const std::string s = e.summary(); !s.empty()) error(s);
}
void warning(const std::string& message) {
  std::cerr << "multilift: warning: " << terminal_text(message) << "\n";
}

// -o "": before, the default folder was written without a word.
const CLI::Validator named_folder(
    [](std::string& v) {
      return v.empty() ? std::string("an empty folder name; leave -o out for the default") : "";
    },
    "DIR");

// Loads the scenario and builds its simulator, or reports why not.
struct Prepared {
  Scenario scenario;
  std::unique_ptr<Simulator> sim;
  RunCost cost;
};

bool prepare(const std::string& path, const std::vector<std::string>& sets, Prepared& p,
             const CostLimits& limits) {
  try {
    p.scenario = load_scenario_file(path, sets);
    p.sim = std::make_unique<Simulator>(p.scenario);
    p.cost = run_cost(p.scenario, p.sim->schema());
  } catch (const ScenarioError& e) {
    error(e);
    return false;
  } catch (const SpecError& e) {
    // Found as the simulator is built (the load on or below environment.ground): at the
    // key's line, or "(from --set)", as the reader's.
    error(scenario_key_error(path, sets, e.key(), e.message()).what());
    return false;
  } catch (const std::exception& e) {
    error(path + ": " + e.what());
    return false;
  }
  // Before a step is taken: a ten-line input must not run for hours or fill the disk.
  try {
    check_run_cost(p.cost, limits);
  } catch (const SpecError& e) {
    error(scenario_key_error(path, sets, e.key(), e.message()).what());
    return false;
  }
  return true;
}

// Keeps the figures of summary.json while passing rows on to the CSV file.
class FigureSink final : public SampleSink {
 public:
  FigureSink(SampleSink& next, const LogSchema& schema) : next_(next), figures_(schema) {}
  void write(std::span<const double> row) override {
    figures_.add(row);
    next_.write(row);
  }
  Figures figures() const { return figures_.figures(); }

 private:
  SampleSink& next_;
  SummaryFigures figures_;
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

// Figures and replay page; a missing plotting package only warns, the CSV is kept.
int report_status(const std::string& dir, int status, double at = -1.0, bool plot = false) {
  const cli::ReportStatus made = cli::make_report(dir, at);
  if (cli::interrupted()) {
    error("interrupted while making the figures of " + dir + "; those finished are kept");
    return exit_interrupted;
  }
  switch (made) {
    case cli::ReportStatus::ok:
    case cli::ReportStatus::skipped_figures:
      return status;
    case cli::ReportStatus::bad_run:
      if (plot) return exit_bad_input;  // a folder the user named: said above why
      [[fallthrough]];
    case cli::ReportStatus::failed:
      error("the figures or the replay page of " + dir + " could not be made (see above)");
      return status == exit_ok ? exit_output : status;
  }
  return status;
}

int run_command(const std::string& path, const std::vector<std::string>& sets, std::string out_dir,
                bool report, const CostLimits& limits) {
  Prepared p;
  {
    const cli::Loading loading;  // a signal while the scenario is read ends the command
    if (!prepare(path, sets, p, limits)) return exit_bad_input;
  }
  const Scenario& s = p.scenario;
  Simulator& sim = *p.sim;
  // What the scenario's settings warn of, said now, and again in summary.json, where the
  // run's warnings start with them.
  const std::vector<std::string>& early = sim.early_warnings();
  for (const std::string& w : early) warning(w);

  if (cli::interrupted()) return exit_interrupted;  // before anything is written
  if (out_dir.empty()) out_dir = (std::filesystem::path("results") / s.name).string();
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    error("cannot create the output folder " + out_dir + ": " + ec.message());
    return exit_output;
  }
  const std::string csv_path = (std::filesystem::path(out_dir) / "trajectory.csv").string();
  const std::string summary_path = (std::filesystem::path(out_dir) / "summary.json").string();
  // One run or sweep per folder at a time, held to the last file of the report.
  std::string locked;
  const FolderLock lock(out_dir, locked);
  if (!locked.empty()) {
    error(locked);
    return exit_output;
  }
  // Nothing of an earlier run in this folder may pass for part of this one: its summary
  // goes first (a folder without summary.json holds a run that has not finished), then
  // its figures and replay page, which this run makes again or not at all.
  if (const std::string left = remove_run_outputs(out_dir); !left.empty()) {
    error(left);
    return exit_output;
  }

  std::unique_ptr<CsvWriter> csv;
  try {
    // Written by a child process: a SIGKILL of this one still leaves whole rows.
    csv = std::make_unique<CsvWriter>(csv_path, sim.schema(), CsvWriter::Writer::process);
  } catch (const std::exception& e) {
    error(e.what());
    return exit_output;
  }
  FigureSink sink(*csv, sim.schema());

  std::atomic<double> progress{0.0};
  {
    ProgressLine line(progress, s.duration);
    sim.run(&sink, {.progress = &progress, .stop = &cli::interrupt_flag(), .interrupt = {}});
  }
  RunOutcome outcome = sim.outcome();
  for (std::size_t k = early.size(); k < outcome.warnings.size(); ++k) warning(outcome.warnings[k]);

  const FlightOutcome& flight = outcome.flight;
  int status = outcome.ok                                     ? exit_ok
               : flight.result == FlightResult::lost          ? exit_lost
               : flight.result == FlightResult::crashed       ? exit_crashed
               : sim.failure() == Failure::interrupted        ? exit_interrupted
                                                              : exit_run_failed;
  if (flight.result == FlightResult::failed) {
    error("the run failed: " + outcome.error);
  } else if (!outcome.ok) {
    // Lost or crashed: the flight's outcome, not an error of the run.
    std::string went_on;
    if (sim.status() != Status::ended)
      went_on = " (termination.stop: false: the run went on to t = " + number_text(sim.time()) +
                " s)";
    std::cerr << "multilift: " << flight_result_name(flight.result) << ": "
              << terminal_text(flight.reason)
              << went_on << "\n";
  }
  std::string csv_error;
  try {
    csv->close();
  } catch (const std::exception& e) {
    csv_error = e.what();
    error(csv_error);
    status = exit_output;
  }
  try {
    // A CSV cut short is said in summary.json too (docs/hardening.md, "Whole rows").
    write_text_file(summary_path, csv_error.empty()
                                      ? summary_json(s, outcome, sink.figures(), sim.schema())
                                      : summary_json(s, outcome, sink.figures(), sim.schema(),
                                                     read_incomplete_log(csv_path, csv_error)));
  } catch (const std::exception& e) {
    error(e.what());
    status = exit_output;
  }
  // A signal after the last step leaves a complete run: it ends the command, not the run.
  if (cli::interrupted() && status == exit_ok) {
    error("interrupted after the run; its rows and summary.json are complete, figures skipped");
    status = exit_interrupted;
  }
  // A failed run still gets its pictures: they show how it failed.
  if (report && (status == exit_ok || status == exit_run_failed || status == exit_lost ||
                 status == exit_crashed))
    status = report_status(out_dir, status);
  std::cout << out_dir << std::endl;
  return status;
}

int plot_command(const std::string& dir, const std::string& index, double at) {
  int status = exit_ok;
  if (!dir.empty()) {
    std::error_code ec;
    const auto kind = std::filesystem::status(dir, ec).type();
    if (kind == std::filesystem::file_type::not_found) {
      error(dir + " does not exist (a run folder, which 'multilift run' writes)");
      return exit_bad_input;
    }
    if (kind != std::filesystem::file_type::directory) {
      error(dir + " is not a folder (a run folder, which 'multilift run' writes)");
      return exit_bad_input;
    }
    if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / "trajectory.csv")) {
      error(dir + " holds no trajectory.csv (write one with 'multilift run')");
      return exit_bad_input;
    }
    status = report_status(dir, exit_ok, at, true);
  }
  if (!index.empty() && cli::report_failed(cli::make_index(index))) {
    error("the index of " + index + " could not be written (see above)");
    status = exit_output;
  }
  return status;
}

// One line per vehicle: k_R and k_Omega, the key they come from, and the loop they give
// about the axis of the largest inertia, ω_n = sqrt(k_R/(ε² J_max)), ζ = k_Ω/(2 ε ω_n J_max)
// (docs/model.md, "Attitude gains sized to the vehicle").
std::vector<std::string> attitude_gain_lines(const Scenario& s, const Model& model) {
  std::vector<std::string> lines;
  const ControllerConfig* c = geometric_config(s.controller);
  if (!c) return lines;
  const double eps = c->gains.epsilon;
  const std::vector<AttitudeGains> gains = vehicle_attitude_gains(s.controller, model);
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const AttitudeGains& g = gains[i];
    const double w = std::sqrt(g.k_R / (eps * eps * g.J_max));
    const double zeta = g.k_Omega / (2.0 * eps * w * g.J_max);
    std::string how = g.source;
    if (g.automatic)
      how += ": natural_frequency auto, from the " + number_text(g.largest_moment) +
             " N m the rotors make at the thrusts from a 30 deg error to hover (f_h cos 30 deg "
             "to f_h = " +
             number_text(g.hover_thrust) + " N)";
    lines.push_back("vehicle " + std::to_string(i + 1) + " attitude gains: k_R = " +
                    number_text(g.k_R) + ", k_Omega = " + number_text(g.k_Omega) + " (" + how +
                    "; omega_n = " + number_text(w) + " rad/s, damping " + number_text(zeta) +
                    " about J_max = " + number_text(g.J_max) + " kg m^2)");
  }
  return lines;
}

int validate_command(const std::string& path, const std::vector<std::string>& sets,
                     const CostLimits& limits) {
  Prepared p;
  if (!prepare(path, sets, p, limits)) return exit_bad_input;
  // The run's own, before its first step (before, validate left out the log's rounding).
  for (const std::string& w : p.sim->early_warnings()) warning(w);
  // On stderr: stdout is the resolved scenario alone, JSON for other programs.
  std::cerr << "multilift: cost: " << cost_text(p.cost) << "\n";
  // The attitude gains each vehicle flies with, and where they come from: also on
  // stderr, since stdout is the resolved scenario alone.
  for (const std::string& line : attitude_gain_lines(p.scenario, p.sim->model()))
    std::cerr << "multilift: " << line << "\n";
  std::cout << scenario_json(p.scenario) << std::flush;
  return exit_ok;
}

int schema_command(bool keys, bool columns, bool sweep) {
  std::cout << (columns         ? log_columns_markdown()
                : sweep && keys ? sweep_keys_markdown()
                : sweep         ? sweep_schema()
                : keys          ? scenario_keys_markdown()
                                : scenario_schema())
            << std::flush;
  return exit_ok;
}

void add_set_option(CLI::App& cmd, std::vector<std::string>& sets) {
  cmd.add_option("--set", sets,
                 "Override a scenario key before validation: key.path=value. The value is "
                 "YAML (0.8, rk4, [0, 0, 1], {theta: 90, phi: 80}); list entries are "
                 "numbered from 1 (vehicles.2.mass=0.8). KEY=null switches an optional section "
                 "off (sensing=null, environment.wind=null); a required one is refused. "
                 "Repeat for several keys; applied in order.")
      ->allow_extra_args(false)
      ->type_name("KEY.PATH=VALUE");
}

// --max-steps and --max-output (docs/hardening.md, "Cost budgets").
void add_limit_options(CLI::App& cmd, CostLimits& limits) {
  const auto positive = CLI::Validator(
      [](std::string& v) {
        double x = 0.0;
        return CLI::detail::lexical_cast(v, x) && x > 0.0 && std::isfinite(x)
                   ? std::string()
                   : "must be a number > 0, got " + v;
      },
      "> 0");
  cmd.add_option("--max-steps", limits.steps,
                 "Refuse a run (a sweep: its cases together) of more integrator steps "
                 "(duration / integrator.step), or more "
                 "grid points of the turbulence (duration / environment.wind.turbulence."
                 "grid_step), than N (default 1e9)")
      ->type_name("N")
      ->check(positive);
  cmd.add_option("--max-output", limits.output,
                 "Refuse a run whose trajectory.csv could take more than BYTES (rows x columns "
                 "x 25 bytes, the longest value; a sweep: the files of its cases together, "
                 "with save: full; default 1e10, 10 GB)")
      ->type_name("BYTES")
      ->check(positive);
}

}  // namespace

int main_command(int argc, char** argv) {
  CLI::App app{
      "multilift: simulates n quadrotors carrying one load, a point mass (Lee, Sreenath, "
      "Kumar, CDC 2013) or a rigid body, on rigid links, cables that go slack or elastic "
      "cables.\nScenario keys and their defaults are listed in "
      "docs/scenarios.md and by 'multilift schema --keys'.",
      "multilift"};
  app.set_version_flag("--version", std::string("multilift ") + version);
  app.require_subcommand(1);
  app.footer(exit_status_text);

  std::string scenario_path, out_dir;
  std::vector<std::string> sets;

  CLI::App* run = app.add_subcommand(
      "run",
      "Simulate a scenario. Writes DIR/trajectory.csv (one row per logged time, the "
      "columns of the output contract), DIR/summary.json (resolved scenario, status, "
      "timing, final state, peak and final errors), the figures DIR/figures/ and the "
      "replay page DIR/replay.html, then prints DIR on stdout.");
  run->add_option("SCENARIO", scenario_path, "Scenario file (YAML)")->required();
  run->add_option("-o,--output", out_dir,
                  "Output folder, created if needed (default: results/<scenario name>/)")
      ->type_name("DIR")
      ->check(named_folder);
  add_set_option(*run, sets);
  CostLimits limits;
  add_limit_options(*run, limits);
  bool no_report = false;
  run->add_flag("--no-report", no_report,
                "Skip the figures (DIR/figures/*.png, *.svg) and the replay page "
                "(DIR/replay.html), e.g. for sweeps");
  run->footer(exit_status_text);

  CLI::App* validate = app.add_subcommand(
      "validate",
      "Check a scenario and print it resolved (every default filled in) as JSON; print its "
      "predicted cost on stderr (steps, rows and bytes of trajectory.csv, turbulence grid "
      "points), refusing it above --max-steps or --max-output.");
  validate->add_option("SCENARIO", scenario_path, "Scenario file (YAML)")->required();
  add_set_option(*validate, sets);
  add_limit_options(*validate, limits);
  validate->footer(validate_status_text);

  std::string plot_dir, index_dir;
  CLI::App* plot = app.add_subcommand(
      "plot",
      "Make the figures (DIR/figures/, PNG and SVG) and the replay page (DIR/replay.html) of "
      "a run folder; 'run' does this itself unless given --no-report. Needs /usr/bin/python3 "
      "with python3-matplotlib; without it the replay page is still written.");
  plot->add_option("DIR", plot_dir, "Run folder holding trajectory.csv and summary.json");
  double snapshot_at = -1.0;
  plot->add_option("--at", snapshot_at,
                   "Time of the 3D snapshot figure in seconds (default: the end of the run)")
      ->type_name("T")
      ->check(CLI::Validator(
          [](std::string& v) {
            double t = -1.0;
            return CLI::detail::lexical_cast(v, t) && t >= 0.0 ? std::string()
                                                               : "must be a time >= 0 s, got " + v;
          },
          "T >= 0"));
  plot->add_option("--index", index_dir,
                   "Also write RESULTS/index.html linking every run folder in RESULTS")
      ->type_name("RESULTS");
  plot->footer(plot_status_text);

  cli::SweepArgs sweep_args;
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run the cases of a sweep file (a grid and random draws over a base scenario, "
      "docs/sweeps.md) on every core or a Dask cluster. Writes DIR/cases.csv (one row per "
      "case), DIR/sweep.json, DIR/report.html and DIR/figures/; every finished case is kept "
      "in DIR/journal.csv, and the same command resumes an interrupted sweep.");
  sweep->add_option("SWEEP", sweep_args.path, "Sweep file (YAML)")->required();
  sweep
      ->add_option("-o,--output", sweep_args.output,
                   "Output folder, created if needed (default: results/sweeps/<sweep name>/)")
      ->type_name("DIR")
      ->check(named_folder);
  sweep->add_option("--jobs", sweep_args.jobs, "Threads running cases (default: every core)")
      ->type_name("N")
      ->check(CLI::Range(1u, 4096u));
  sweep
      ->add_option("--scheduler", sweep_args.scheduler,
                   "Run the cases on the workers of a Dask cluster, e.g. tcp://host:8786 "
                   "(needs python3-distributed); the journal is kept here as for --jobs. "
                   "An empty or malformed address is refused; while the cluster has no "
                   "worker, a line on stderr says so every 10 s")
      ->type_name("ADDRESS");
  sweep->add_flag("--restart", sweep_args.restart,
                  "Discard the cases of DIR/journal.csv and start again (needed when the sweep "
                  "file or its base scenario changed)");
  sweep->add_flag("--write-cases", sweep_args.write_cases,
                  "Also write DIR/cases/<case>.yaml, each case's resolved scenario, which "
                  "'multilift run' reproduces");
  add_limit_options(*sweep, sweep_args.limits);
  bool sweep_no_report = false;
  sweep->add_flag("--no-report", sweep_no_report, "Skip DIR/report.html and DIR/figures/");
  sweep->footer(
      "Exit status:\n  0  every case ran (failed cases are rows with their status)\n"
      "  1  --scheduler: the Dask scheduler cannot be reached, or was lost (the finished\n"
      "     cases are kept, the same command resumes)\n"
      "  2  bad input: the sweep file, its base scenario or the command line (a --scheduler\n"
      "     that is not an address included) was rejected,\n"
      "     DIR/journal.csv belongs to another version of the sweep (see --restart), or its\n"
      "     cases together cost more than --max-steps or --max-output\n"
      "  3  the output could not be written\n"
      "  130  interrupted: the finished cases are kept, the same command resumes\n");

  bool schema_keys = false;
  CLI::App* schema = app.add_subcommand(
      "schema",
      "Print the JSON Schema (draft 2020-12) of scenario files, for editors that complete and "
      "check YAML (yaml-language-server: add '# yaml-language-server: $schema=FILE' to a "
      "scenario), or with --keys the key reference as a Markdown table.");
  bool schema_columns = false;
  CLI::Option* keys_flag =
      schema->add_flag("--keys", schema_keys, "Print the key reference (Markdown) instead");
  CLI::Option* columns_flag = schema->add_flag(
      "--columns", schema_columns, "Print the columns of trajectory.csv (Markdown) instead");
  bool schema_sweep = false;
  CLI::Option* sweep_flag =
      schema->add_flag("--sweep", schema_sweep,
                       "Of sweep files instead of scenarios (docs/sweeps.md); with --keys, their "
                       "key reference");
  // The columns are a run's, of no file kind: given with another flag, one was ignored.
  columns_flag->excludes(keys_flag)->excludes(sweep_flag);
  schema->footer(schema_status_text);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and --version exit 0; every other parse error is bad input, said as every
    // other error is, with where to look.
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? exit_ok : exit_bad_input;
    std::string what = e.what();
    std::string help = "multilift --help";
    for (const CLI::App* sub : app.get_subcommands({}))
      if (sub->parsed()) help = "multilift " + sub->get_name() + " --help";
    if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      what = "unknown command '" + std::string(argv[1]) + "'; the commands are " + names;
    }
    error(what + " (" + help + ")");
    return exit_bad_input;
  }
  // Only the commands that write files keep what they finished on Ctrl-C; validate and
  // schema end at once, by the default action.
  if (run->parsed() || sweep->parsed() || plot->parsed()) cli::catch_interrupts();
  // Beyond a file size limit (`ulimit -f`) a write fails with EFBIG, which is reported
  // and cut back to whole rows like a full disk, instead of a SIGXFSZ ending the process
  // (docs/hardening.md, "Whole rows"). The writer and report children inherit this.
  std::signal(SIGXFSZ, SIG_IGN);
  if (run->parsed()) return run_command(scenario_path, sets, out_dir, !no_report, limits);
  if (sweep->parsed()) {
    sweep_args.report = !sweep_no_report;
    sweep_args.scheduler_given = sweep->count("--scheduler") > 0;
    return cli::sweep_command(sweep_args);
  }
  if (schema->parsed()) return schema_command(schema_keys, schema_columns, schema_sweep);
  if (plot->parsed()) {
    if (plot_dir.empty() && index_dir.empty()) {
      error("plot needs a run folder DIR, or --index RESULTS");
      return exit_bad_input;
    }
    return plot_command(plot_dir, index_dir, snapshot_at);
  }
  return validate_command(scenario_path, sets, limits);
}

int main(int argc, char** argv) {
  // The commands that stop cleanly on a signal catch it from their first instant, before
  // the command line is parsed, so that a SIGTERM while a scenario loads still ends as
  // "interrupted" (130); validate and schema keep the default (they end at once).
  if (argc > 1) {
    const std::string command = argv[1];
    if (command == "run" || command == "sweep" || command == "plot") cli::catch_interrupts();
  }
  try {
    return main_command(argc, argv);
  } catch (const std::exception& e) {
    error(std::string("internal error, please report: ") + e.what());
  } catch (...) {
    error("internal error, please report: an exception that is not a std::exception");
  }
  return exit_internal;
}

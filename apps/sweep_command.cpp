// `multilift sweep`: the cases of a sweep file on every core (or on a Dask cluster),
// into a journal that a later run resumes, then the table, sweep.json and the report.
#include "sweep_command.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include "interrupt.hpp"
#include "multilift/io/run_folder.hpp"
#include "multilift/io/terminal_text.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/format.hpp"
#include "multilift/sweep/sweep_runner.hpp"
#include "report.hpp"

namespace multilift::cli {

namespace {

std::string duration_text(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, int(s) % 3600 / 60);
  return buf;
}

// "\r[ 42%] 84 of 200 cases, 3 failed, 1m12s left" on a terminal, at most 4 times a second.
class SweepProgressLine {
 public:
  SweepProgressLine() : tty_(isatty(STDERR_FILENO)) {}
  void update(const SweepProgress& p) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (p.done < p.total && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const std::size_t ran = p.done - p.resumed;
    const double left = ran == 0 ? 0.0 : p.elapsed / ran * static_cast<double>(p.total - p.done);
    std::fprintf(stderr, "\r[%3d%%] %zu of %zu cases, %zu failed, %s left   ",
                 static_cast<int>(100.0 * p.done / std::max<std::size_t>(p.total, 1)), p.done,
                 p.total, p.failed, duration_text(left).c_str());
    std::fflush(stderr);
    drawn_ = true;
  }
  void end() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  bool tty_, drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

// Removes the report of DIR, which no longer shows its table (remove_sweep_report; it
// is made again at the end of a whole sweep unless --no-report). False, having said why,
// where it cannot be removed.
bool stale_report(const std::string& out) {
  if (const std::string left = remove_sweep_report(out); !left.empty()) {
    std::cerr << "multilift: error: " << terminal_text(left) << "\n";
    return false;
  }
  return true;
}

int dask_sweep(const SweepArgs& a, const std::string& out) {
  std::vector<std::string> args{a.path, "--output", out, "--scheduler", a.scheduler};
  if (a.restart) args.emplace_back("--restart");
  if (a.write_cases) args.emplace_back("--write-cases");
  const int rc = run_python_module("multilift.sweep", args, false);
  if (rc == -1) {
    std::cerr << "multilift: error: --scheduler needs the Python package multilift with "
                 "python3-distributed (apt-get install python3-distributed)\n";
    return 2;
  }
  return rc;
}

// The cost of every case together, against the limits (docs/hardening.md, "Cost
// budgets"): the steps and turbulence grid points of all cases, and with `save: full`
// the bytes of their trajectory.csv files (each case's Simulator built for its columns,
// as its run will). A case its file cannot make is left out: it runs as a failed case.
// "" when within the limits, else why not.
std::string sweep_cost_error(const SweepPlan& plan, const CostLimits& limits) {
  // The table first, from the number of cases alone: journal.csv and cases.csv hold a
  // row of every case (at most 25 bytes a cell), and the sweep keeps the rows in memory
  // as well. `random.samples: 1e8` needed about 15 GB, and adding the cases' costs
  // below would have taken hours before saying anything.
  const double table = 2.0 * static_cast<double>(plan.size()) *
                       static_cast<double>(plan.columns().size()) * 25.0;
  if (table > limits.output)
    return "its " + std::to_string(plan.size()) + " cases (grid points " +
           std::to_string(plan.grid_points()) + " x random.samples " +
           std::to_string(plan.spec().samples) + ") take up to " + number_text(table) +
           " bytes of journal.csv and cases.csv (" + std::to_string(plan.columns().size()) +
           " columns of at most 25 bytes, in each file), held in memory as well, more than the "
           "limit of " + shortest(limits.output) + " (fewer cases; --max-output raises the limit)";
  const bool full = plan.spec().save == SweepSpec::Save::full;
  double steps = 0.0, points = 0.0, bytes = 0.0;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    RunCost c;
    try {
      const Scenario s = plan.scenario(i);
      c = full ? run_cost(s, Simulator(s).schema()) : run_cost(s);
    } catch (const std::exception&) {
      continue;
    }
    steps += c.steps;
    points += c.turbulence_points;
    bytes += c.csv_bytes;
    const std::string cases = "the first " + std::to_string(i + 1) + " of its " +
                              std::to_string(plan.size()) + " cases take ";
    if (steps > limits.steps)
      return cases + number_text(steps) +
             " integrator steps in all (duration / integrator.step of each), more than the "
             "limit of " +
             shortest(limits.steps) + " (--max-steps raises the limit)";
    if (points > limits.steps)
      return cases + number_text(points) +
             " grid points of the turbulence in all (duration / "
             "environment.wind.turbulence.grid_step of each), more than the limit of " +
             shortest(limits.steps) + " (--max-steps raises the limit)";
    if (bytes > limits.output)
      return cases + "up to " + number_text(bytes) +
             " bytes of trajectory.csv in all (save: full; rows of each, by its log.every, "
             "times its columns times 25 bytes), more than the limit of " +
             shortest(limits.output) + " (--max-output raises the limit)";
  }
  return "";
}

}  // namespace

int sweep_command(const SweepArgs& a) {
  // A signal while the sweep is read and its cost added ends the command at once: nothing
  // is written before the output folder is made, below.
  std::optional<Loading> loading(std::in_place);
  std::unique_ptr<SweepPlan> plan;
  try {
    plan = std::make_unique<SweepPlan>(SweepPlan::load(a.path));
  } catch (const ScenarioError& e) {
    // One line per rejected key (docs/scenarios.md, "All errors at once").
    for (const ScenarioError& one : e.errors())
      std::cerr << "multilift: error: " << terminal_text(one.what()) << "\n";
    if (const std::string s = e.summary(); !s.empty())
      std::cerr << "multilift: error: " << terminal_text(s) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "multilift: error: " << terminal_text(a.path) << ": " << terminal_text(e.what())
              << "\n";
    return 2;
  }
  // --scheduler "" ran the sweep here, silently; a malformed address failed only after
  // the folder was made (exit 1). Both are bad input, refused before anything is written
  // (the Python module's check is the one the cluster's client applies).
  if (a.scheduler_given) {
    if (a.scheduler.find_first_not_of(" \t") == std::string::npos) {
      std::cerr << "multilift: error: --scheduler needs the address of a Dask scheduler, e.g. "
                   "tcp://host:8786, but was given an empty one (without --scheduler the "
                   "cases run on this machine)\n";
      return 2;
    }
    const int rc = run_python_module("multilift.sweep",
                                     {a.path, "--scheduler", a.scheduler, "--check-address"}, false);
    if (rc == -1) {
      std::cerr << "multilift: error: --scheduler needs the Python package multilift with "
                   "python3-distributed (apt-get install python3-distributed)\n";
      return 2;
    }
    if (rc != 0) return rc == 130 ? 130 : 2;  // the child said why
  }
  // Before anything is written: a sweep of a million cases must not start for hours.
  if (const std::string why = sweep_cost_error(*plan, a.limits); !why.empty()) {
    std::cerr << "multilift: error: " << terminal_text(a.path + ": " + why) << "\n";
    return 2;
  }
  loading.reset();
  const std::string out =
      a.output.empty() ? (std::filesystem::path("results") / "sweeps" / plan->spec().name).string()
                       : a.output;
  // One run or sweep per folder at a time (the journal would be torn), held to the last
  // file of the report (docs/hardening.md, "One run per folder").
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "multilift: error: cannot create the output folder " << out << ": " << ec.message()
              << "\n";
    return 3;
  }
  std::string locked;
  const FolderLock lock(out, locked);
  if (!locked.empty()) {
    std::cerr << "multilift: error: " << terminal_text(locked) << "\n";
    return 3;
  }
  // An earlier report goes once the table it shows changes (stale_report): with a
  // scheduler before the run, which does not say what it ran; here, once run_sweep has
  // said. A sweep refused (SweepChanged) or found finished keeps it.
  int status = 0;
  if (a.scheduler_given) {
    if (!stale_report(out)) return 3;
    status = dask_sweep(a, out);
    if (status != 0) return status;
  } else {
    SweepOptions o;
    o.output = out;
    o.jobs = a.jobs;
    o.restart = a.restart;
    o.write_cases = a.write_cases;
    o.stop = &interrupt_flag();
    SweepProgressLine line;
    o.progress = [&](const SweepProgress& p) { line.update(p); };
    SweepSummary s;
    try {
      if (isatty(STDERR_FILENO))
        std::fprintf(stderr, "multilift: sweep %s: %zu cases on %u threads into %s\n",
                     terminal_text(plan->spec().name).c_str(), plan->size(),
                     a.jobs == 0 ? default_jobs() : a.jobs, terminal_text(out).c_str());
      s = run_sweep(*plan, o);
    } catch (const SweepChanged& e) {
      line.end();
      std::cerr << "multilift: error: " << terminal_text(e.what()) << "\n";
      return 2;
    } catch (const std::exception& e) {
      line.end();
      std::cerr << "multilift: error: " << terminal_text(e.what()) << "\n";
      return 3;
    }
    line.end();
    // Cases run now, or the journal restarted: an earlier report is of another table.
    if ((a.restart || s.finished != s.resumed) && !stale_report(out)) return 3;
    if (s.resumed > 0)
      std::cerr << "multilift: resumed: " << s.resumed << " of " << s.total
                << " cases were in the journal\n";
    if (!s.complete) {
      std::cerr << "multilift: interrupted after " << s.finished << " of " << s.total
                << " cases; the same command resumes the sweep\n";
      std::cout << out << std::endl;
      return 130;
    }
    // Lost and crashed are flights the termination criteria ended, not failed runs.
    const std::size_t failed = s.total - s.ok - s.lost - s.crashed;
    std::cerr << "multilift: " << s.ok << " of " << s.total << " cases ok";
    if (s.lost > 0) std::cerr << ", " << s.lost << " lost";
    if (s.crashed > 0) std::cerr << ", " << s.crashed << " crashed";
    if (failed > 0 || s.ok == s.total) std::cerr << ", " << failed << " failed";
    std::cerr << " (" << out << "/sweep.json has them by kind)\n";
  }
  if (interrupted()) {
    std::cerr << "multilift: interrupted after the last case; the table is complete, the "
                 "report skipped\n";
    std::cout << out << std::endl;
    return 130;
  }
  if (a.report && plan->spec().save != SweepSpec::Save::none) {
    if (report_failed(make_sweep_report(out))) {
      std::cerr << "multilift: error: the report of " << out << " could not be made (see above)\n";
      status = 3;
    }
    if (plan->spec().save == SweepSpec::Save::full)
      for (std::size_t i = 0; i < plan->size(); ++i) {
        const std::string dir = (std::filesystem::path(out) / "cases" / std::to_string(i)).string();
        if (!interrupted() &&
            std::filesystem::is_regular_file(std::filesystem::path(dir) / "trajectory.csv") &&
            report_failed(make_report(dir)))
          status = 3;
      }
    if (interrupted()) {
      std::cerr << "multilift: interrupted while making the report; the table is complete\n";
      status = 130;
    }
  }
  std::cout << out << std::endl;
  return status;
}

}  // namespace multilift::cli

#pragma once
// Running a sweep into a folder (docs/sweeps.md):
//
//   DIR/journal.csv  every finished case, appended and flushed as it finishes
//   DIR/cases.csv    the table, one row per case in case order (from the journal)
//   DIR/sweep.json   the resolved sweep, its hash, totals, failures by kind, wall time
//   DIR/cases/<case>.yaml, DIR/cases/<case>/   on request, and with save: full
//
// A sweep started again on the same folder skips the cases of its journal, so that a
// killed sweep (SIGKILL included) resumed ends with the table an uninterrupted run
// writes; a journal of another sweep file or base scenario is refused unless restarted.
#include <atomic>
#include <functional>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "multilift/sweep/sweep_plan.hpp"

namespace multilift {

// The journal of DIR belongs to another version of the sweep (or is not a journal).
class SweepChanged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SweepJournal {
 public:
  // Opens DIR/journal.csv (creating DIR), reading the cases it holds; `restart` discards
  // them. Throws SweepChanged, or std::runtime_error when DIR cannot be written.
  SweepJournal(const SweepPlan& plan, const std::string& dir, bool restart);
  ~SweepJournal();
  SweepJournal(const SweepJournal&) = delete;
  SweepJournal& operator=(const SweepJournal&) = delete;

  const std::string& dir() const { return dir_; }
  bool finished(std::size_t i) const { return done_[i]; }
  std::size_t finished_count() const;
  std::size_t resumed() const { return resumed_; }  // cases found when opened
  std::vector<std::size_t> pending() const;
  // Appends the case (from any thread) and flushes it to the file before returning; a
  // case already there is ignored. Returns false for a case not run (interrupted).
  bool append(const CaseResult& r);

  // DIR/cases.csv (the finished cases in case order) and DIR/sweep.json, each written
  // whole to a temporary file and renamed, so a reader never sees half of one. Returns
  // the number of cases that are ok.
  std::size_t write_tables(unsigned jobs, double wall_seconds) const;
  // The number of finished cases of `status` (ok, lost, crashed, singularity, ...).
  std::size_t count(const std::string& status) const;

 private:
  void write_line(const std::string& line);  // under mutex_, or from the constructor
  void check_files(const std::string& rest,
                   const std::vector<std::pair<std::string, std::string>>& now) const;
  struct Entry {
    bool present = false;
    std::string row, status, message;
    double wall = 0.0;
  };
  const SweepPlan& plan_;
  std::string dir_, path_;
  int fd_ = -1;
  std::int64_t committed_ = 0;  // the end of the last whole line: a failed append is cut back to it
  std::vector<Entry> entries_;
  std::vector<char> done_;
  std::size_t resumed_ = 0;
  mutable std::mutex mutex_;
};

struct SweepProgress {
  std::size_t done = 0, total = 0, failed = 0, resumed = 0;
  double elapsed = 0.0;  // [s] since this run started
};

struct SweepOptions {
  std::string output;        // DIR
  unsigned jobs = 0;         // threads; 0: every core
  bool restart = false;      // discard the journal's cases
  bool write_cases = false;  // DIR/cases/<case>.yaml, the resolved scenario of each case
  const std::atomic<bool>* stop = nullptr;  // the cases running end, unjournaled
  // Called (under a lock, from the worker threads) after each case.
  std::function<void(const SweepProgress&)> progress;
};

struct SweepSummary {
  std::size_t total = 0, finished = 0, resumed = 0, ok = 0;
  std::size_t lost = 0, crashed = 0;  // flights the termination criteria ended; not ok
  bool complete = false, interrupted = false;
  unsigned jobs = 1;
  double wall_seconds = 0.0;
};

// Runs every case not yet in the journal on `jobs` threads, then writes the tables.
// Throws SweepChanged or std::runtime_error (the output folder) before running anything.
SweepSummary run_sweep(const SweepPlan& plan, const SweepOptions& options);

// The number of threads `jobs` = 0 stands for.
unsigned default_jobs();

}  // namespace multilift

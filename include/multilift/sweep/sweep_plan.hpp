#pragma once
// The cases of a sweep and how one is run (docs/sweeps.md). Case i is grid point
// g = i / samples (the last grid axis varying fastest) and random sample i % samples; its
// seed is a counter-based function of the sweep seed and i alone, and so are its draws,
// its perturbation directions and (seeds: per_case) the seeds of its noise and
// turbulence. A case's result therefore depends on neither the number of workers nor
// the order in which cases are run.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <limits>
#include <string>
#include <vector>

#include "multilift/io/scenario_document.hpp"
#include "multilift/sweep/sweep_spec.hpp"

namespace multilift {

// What one case gave: a row of cases.csv.
struct CaseResult {
  std::size_t index = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> cells;  // the values of the varied keys, as cases.csv writes them
  std::string status = "ok";       // ok, lost, crashed, singularity, non-finite, timeout, invalid
  std::string message;             // why, when not ok
  // The flight's outcome (completed, lost, crashed, failed; "" when the case did not
  // run) and its time (termination.hpp).
  std::string outcome;
  double outcome_t = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> metrics;     // NaN: an empty cell (never settled, no such channel, ...)
  double wall = 0.0;               // [s]
  // The row of cases.csv, without its newline.
  std::string row() const;
};

struct CaseOptions {
  const std::atomic<bool>* stop = nullptr;  // ends the case early; it then counts as not run
  std::string output;  // when set: DIR/trajectory.csv and DIR/summary.json of the case
  // Sample every logged row as `multilift run` does, even when the metrics need only
  // |e_y| (which is otherwise taken from the state, with the same results: the tests
  // compare the two).
  bool sample_rows = false;
};

class SweepPlan {
 public:
  // Checks every grid value and every metric against the base scenario (each with the
  // sweep file's line). Throws ScenarioError.
  explicit SweepPlan(SweepSpec spec);
  static SweepPlan load(const std::string& path) { return SweepPlan(load_sweep_file(path)); }
  // The whole plan as one text (the sweep file and the base scenario's text), to build
  // the same plan where the files are not (a Dask worker).
  std::string blob() const;
  static SweepPlan from_blob(const std::string& blob);

  const SweepSpec& spec() const { return spec_; }
  const std::string& hash() const { return hash_; }
  std::size_t size() const { return grid_points_ * spec_.samples; }
  std::size_t grid_points() const { return grid_points_; }
  std::size_t vehicles() const { return n_; }
  // case, seed, the varied keys (a random vehicles.*.KEY as one column per vehicle),
  // status, the metrics.
  const std::vector<std::string>& columns() const { return columns_; }
  std::string header() const;
  // Past case and seed, before status, outcome, outcome_t and the metrics.
  std::size_t axis_columns() const { return columns_.size() - 5 - spec_.metrics.size(); }
  // sweep.json's "axes" and "metrics" entries (JSON arrays).
  std::string axes_json() const;
  std::string metrics_json() const;

  std::uint64_t case_seed(std::size_t i) const;
  // The validated scenario of case i and its cells. Throws ScenarioError (a drawn value
  // the scenario rejects) with the sweep file and the case named.
  Scenario scenario(std::size_t i, std::vector<std::string>* cells = nullptr) const;
  // Case i resolved (every default filled in) as JSON, which `multilift run` reads.
  std::string scenario_json(std::size_t i) const;
  // Runs case i; never throws for a failing case (its status says why).
  CaseResult run(std::size_t i, const CaseOptions& options = {}) const;

  // The files the cases read (force profiles), as they are named to the loader: those of
  // the base scenario with `set`, and of each grid value and choice (a continuous draw
  // names no file). Sorted, each once. A resumed journal holds their SHA-256.
  const std::vector<std::string>& files() const { return files_; }
  // "PATH" -> its SHA-256 now (or "missing" when it cannot be read), in files() order.
  std::vector<std::pair<std::string, std::string>> file_hashes() const;

 private:
  struct Draws;
  ScenarioDocument document(std::size_t i, std::vector<std::string>* cells) const;

  SweepSpec spec_;
  std::string hash_;
  std::size_t grid_points_ = 1, n_ = 0;
  std::vector<std::string> columns_;
  std::vector<std::string> files_;
  std::vector<std::string> metric_units_;  // per metric of the log's channels; "" for none
  // The hashes the blob carried (a Dask worker's plan): checked against its own files.
  std::vector<std::pair<std::string, std::string>> blob_hashes_;
  std::unique_ptr<ScenarioDocument> base_;  // after `set`
  std::unique_ptr<std::mutex> base_mutex_;  // copying the base tree is not thread-safe
};

}  // namespace multilift

#pragma once
// The metrics of one case, from the rows of its log and the per-step diagnostics of its
// Simulator (docs/sweeps.md).
#include <span>
#include <string>
#include <vector>

#include "multilift/sim/simulator.hpp"
#include "multilift/sweep/sweep_spec.hpp"

namespace multilift::sweep {

// The columns a metric "final_X", "peak_X" or "rms_X" reads: channel X (Python's name)
// or column X. Empty when the log has no such channel or column.
struct Series {
  std::vector<std::size_t> first;  // per vehicle logged: its first column
  std::size_t size = 0;            // components per vehicle
};
Series series_named(const LogSchema& schema, const std::string& name);
// What the metric reads ("e_y" for final_e_y); "" for a metric of the diagnostics.
std::string metric_channel(const std::string& metric);

class CaseMetrics final : public SampleSink {
 public:
  CaseMetrics(const LogSchema& schema, const SweepSpec& spec, std::size_t rows);
  void write(std::span<const double> row) override;
  // Whether a metric reads the log beyond |e_y|; if not, rows need not be sampled and
  // record() takes |e_y| from the state alone, exactly as write() would from its row.
  bool needs_rows() const { return tracked_.size() > 1; }
  void record(const Simulator& sim);
  void drop_last();
  bool has_row_at(double t) const { return !t_.empty() && t_.back() == t; }
  // In spec.metrics order; NaN where there is no value. `ok`: the run finished.
  std::vector<double> values(const Simulator& sim, bool ok, double wall) const;

 private:
  struct Tracked {
    std::string channel;
    Series series;
    std::vector<double> v;  // per row: the largest norm over the vehicles logged
  };
  double reduce(const Series& s, std::span<const double> row) const;
  // t and |y - y_d|, the same operations whether from a row or from the state.
  void add_e_y(double t, const double* y, const double* y_d);
  const SweepSpec& spec_;
  std::size_t y_ = 0, yd_ = 0;
  std::vector<double> t_;
  std::vector<Tracked> tracked_;  // tracked_[0] is e_y
};

}  // namespace multilift::sweep

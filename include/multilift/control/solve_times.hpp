#pragma once
// The wall times of a run's allocation solves (docs/model.md §19, "Logged"), one per
// control update, kept as a histogram of logarithmic bins so that recording one allocates
// nothing and costs two clock readings: the quantiles are those of the bins, within a
// factor 10^(1/40) (6 %) of the exact ones. The times are the machine's, so they differ
// from run to run, as summary.json's wall_seconds do; the trajectory never depends on them.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>

namespace multilift {

class SolveTimes {
 public:
  // Bins of 1/40 decade from 1 ns to 10 s; a time outside falls in the first or the last.
  static constexpr int per_decade = 40, decades = 10;
  static constexpr double lowest = 1e-9;  // s

  void add(double seconds) {
    ++count_;
    total_ += seconds;
    max_ = std::max(max_, seconds);
    const double at = seconds > lowest ? std::log10(seconds / lowest) * per_decade : 0.0;
    const int bin = std::clamp(static_cast<int>(at), 0, bins - 1);
    ++histogram_[static_cast<std::size_t>(bin)];
  }

  // A solve that had to be softened (docs/model.md (19.6)), with its wrench residual.
  void soften(double residual) {
    ++softened_;
    max_residual_ = std::max(max_residual_, residual);
  }

  std::uint64_t count() const { return count_; }
  std::uint64_t softened() const { return softened_; }
  double max_residual() const { return max_residual_; }
  double mean() const { return count_ ? total_ / static_cast<double>(count_) : 0.0; }
  double max() const { return max_; }
  // The p-quantile (0 < p ≤ 1) of the times recorded: the geometric centre of the bin
  // that holds it, never above max(); 0 with none.
  double quantile(double p) const {
    if (count_ == 0) return 0.0;
    const double rank = std::ceil(p * static_cast<double>(count_));
    std::uint64_t below = 0;
    for (int b = 0; b < bins; ++b) {
      below += histogram_[static_cast<std::size_t>(b)];
      if (static_cast<double>(below) >= rank)
        return std::min(max_, lowest * std::pow(10.0, (b + 0.5) / per_decade));
    }
    return max_;
  }

  // Adds the time from its making to its end (a solve that throws included).
  class Timer {
   public:
    explicit Timer(SolveTimes& times) : times_(times), start_(Clock::now()) {}
    ~Timer() { times_.add(std::chrono::duration<double>(Clock::now() - start_).count()); }
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;

   private:
    using Clock = std::chrono::steady_clock;
    SolveTimes& times_;
    Clock::time_point start_;
  };

 private:
  static constexpr int bins = per_decade * decades;
  std::uint64_t count_ = 0, softened_ = 0;
  double total_ = 0.0, max_ = 0.0, max_residual_ = 0.0;
  std::array<std::uint32_t, bins> histogram_{};
};

}  // namespace multilift

#pragma once
// The wall times of a run's allocation solves (docs/model.md §19, "Logged"), one per
// control update, kept as a histogram of logarithmic bins so that recording one allocates
// nothing and costs two clock readings: the quantiles are those of the bins, within a
// factor 10^(1/40) (6 %) of the exact ones. The times are the machine's, so they differ
// from run to run, as summary.json's wall_seconds do; the trajectory never depends on them.
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

namespace multilift {

// The kinds of bound of the allocation (docs/model.md (19.2)–(19.5), (19.21)), one bit each
// in a mask: those that were active where a solve had to be softened are what kept the
// link forces off the wrench.
enum class AllocationBound : std::uint8_t {
  tension_min,
  tension_max,
  thrust,
  max_angle,
  separation
};

// The keys of the bounds in `mask`, e.g. "controller.allocation.tension.min and
// controller.allocation.max_angle"; "its bounds" for none.
inline std::string allocation_bound_keys(std::uint32_t mask) {
  static constexpr const char* keys[] = {
      "controller.allocation.tension.min", "controller.allocation.tension.max",
      "the rotors' thrust (vehicles.<i>.rotors.thrust_max, (19.4))",
      "controller.allocation.max_angle", "controller.allocation.separation"};
  std::string out;
  int left = std::popcount(mask);
  for (int k = 0; k < 5; ++k) {
    if (!(mask & (1u << k))) continue;
    out += keys[k];
    --left;
    out += left > 1 ? ", " : left == 1 ? " and " : "";
  }
  return out.empty() ? "its bounds" : out;
}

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

  // A solve that had to be softened (docs/model.md (19.6)), with its wrench residual and
  // the bounds active at its solution (a mask of AllocationBound bits).
  void soften(double residual, std::uint32_t bounds = 0) {
    ++softened_;
    max_residual_ = std::max(max_residual_, residual);
    softened_bounds_ |= bounds;
  }

  std::uint64_t count() const { return count_; }
  std::uint64_t softened() const { return softened_; }
  double max_residual() const { return max_residual_; }
  // The bounds active at any softened solve (AllocationBound bits).
  std::uint32_t softened_bounds() const { return softened_bounds_; }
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
  std::uint32_t softened_bounds_ = 0;
  double total_ = 0.0, max_ = 0.0, max_residual_ = 0.0;
  std::array<std::uint32_t, bins> histogram_{};
};

}  // namespace multilift

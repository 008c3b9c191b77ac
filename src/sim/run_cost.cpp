#include "multilift/sim/run_cost.hpp"

#include <cmath>
#include <cstdio>

#include "multilift/spec/archive.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

namespace {

std::string count_text(double v) {
  char buf[32];
  if (v < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string bytes_text(double b) {
  char buf[32];
  if (b < 1e3)
    std::snprintf(buf, sizeof buf, "%.0f bytes", b);
  else if (b < 1e6)
    std::snprintf(buf, sizeof buf, "%.1f kB", b / 1e3);
  else if (b < 1e9)
    std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
  return buf;
}

// As the option may be given: "1e+09" reads back, "1e9" is what a user types.
std::string limit_text(double v) { return shortest(v); }

}  // namespace

RunCost run_cost(const Scenario& s, const LogSchema& schema) {
  RunCost c = run_cost(s);
  c.columns = static_cast<double>(schema.width());
  double header = 0.0;
  for (const std::string& name : schema.columns()) header += static_cast<double>(name.size()) + 1;
  c.csv_bytes = header + c.rows * c.columns * csv_bytes_per_value;
  return c;
}

RunCost run_cost(const Scenario& s) {
  RunCost c;
  const double h = s.integrator.step, T = s.duration;
  // As step_count (simulator.cpp): at least one step for any duration > 0.
  c.steps = T > 0.0 ? std::max(1.0, std::ceil(T / h - 1e-9)) : 0.0;
  // Simulator::run logs k = 0, every stride-th step and the last one.
  const double stride = static_cast<double>(log_stride(s));
  c.rows = 1.0 + std::ceil(c.steps / stride);
  if (s.has_environment && s.environment.has_wind && s.environment.wind.has_turbulence) {
    // DrydenTurbulence::at(t) needs the grid points from the one before t = 0 to
    // floor(t / Δ) + 2, at most floor(T / Δ) + 4, and its recursion computes each one.
    c.turbulence_points = std::floor(T / s.environment.wind.turbulence.grid_step) + 4.0;
  }
  return c;
}

void check_run_cost(const RunCost& c, const CostLimits& limits) {
  if (c.steps > limits.steps)
    throw SpecError("integrator.step",
                    "duration / integrator.step = " + count_text(c.steps) +
                        " steps, more than the limit of " + limit_text(limits.steps) +
                        " (a larger step or a shorter duration; --max-steps raises the limit)");
  if (c.turbulence_points > limits.steps)
    throw SpecError("environment.wind.turbulence.grid_step",
                    "duration / grid_step = " + count_text(c.turbulence_points) +
                        " grid points of the turbulence, each computed like a step, more than "
                        "the limit of " +
                        limit_text(limits.steps) +
                        " (a larger grid_step; --max-steps raises the limit)");
  if (c.csv_bytes > limits.output)
    throw SpecError("log.every",
                    "trajectory.csv would take up to " + bytes_text(c.csv_bytes) + " (" +
                        count_text(c.rows) + " rows of " + count_text(c.columns) +
                        " values, at most 25 bytes each), more than the limit of " +
                        limit_text(limits.output) +
                        " bytes (log less often, a larger log.every; --max-output raises the "
                        "limit)");
}

std::string cost_text(const RunCost& c) {
  return count_text(c.steps) + " steps, " + count_text(c.rows) + " rows of " +
         count_text(c.columns) + " columns (at most " + bytes_text(c.csv_bytes) +
         " of trajectory.csv), " +
         (c.turbulence_points > 0.0 ? count_text(c.turbulence_points) + " turbulence grid points"
                                    : std::string("no turbulence grid"));
}

}  // namespace multilift

#pragma once
// How a flight ends (docs/scenarios.md, "termination"; docs/architecture.md, "Outcome").
// A run completes, or the flight is lost (a termination criterion is violated: the load
// or a vehicle too far from where it should be, a link pushing harder than allowed, a
// vehicle spinning faster than allowed), or it crashes (the load or a vehicle reaches
// the ground, environment.ground, located as an event by the hybrid step), or it fails
// (the law or the integrator stopped, as the Simulator's status says). The run, the
// sweeps, Env and VectorEnv read the same section.
#include <limits>
#include <string>
#include <vector>

#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

// `termination`: each criterion is off when absent (NaN here).
struct TerminationSpec {
  static constexpr double off = std::numeric_limits<double>::quiet_NaN();
  double load_error = off;       // |y - y_d| above it: lost [m]
  double vehicle_error = off;    // | |x_i - y_d| - l_i | above it: lost [m]
  double max_compression = off;  // a link's tension below -max_compression: lost [N]
  double max_body_rate = off;    // |Omega_i| above it: lost [rad/s]
  // false: the first violation (or ground contact) is recorded and the run goes on.
  bool stop = true;
  void describe(Archive& a);
};

// `environment.ground`: the plane z = z (e3 down: positive z is below the origin).
struct GroundSpec {
  double z = 0.0;  // [m]
  void describe(Archive& a);
};

enum class FlightResult { completed, lost, crashed, failed };
// "completed", "lost", "crashed", "failed".
const char* flight_result_name(FlightResult r);

// The outcome of a flight: its result, why (empty when completed) and when (the first
// violation's time; the end of the run when completed or failed).
struct FlightOutcome {
  FlightResult result = FlightResult::completed;
  std::string reason;
  double t = 0.0;
};

// Why a flight crashed: body 0 (the load) or i (vehicle i, from 1) reached the ground
// z = z_ground at t.
std::string ground_reason(std::size_t body, double z_ground, double t);

// The criteria of a TerminationSpec other than the ground, checked after every step.
class TerminationCheck {
 public:
  TerminationCheck() = default;
  TerminationCheck(const TerminationSpec& spec, const Model& model);
  bool any() const { return any_; }
  // At the end of a step (t, x), with the tensions of the step's first evaluation at
  // t_start: why the flight is lost ("" when it is not), and when into `when` (t, or
  // t_start for a compression).
  std::string check(double t, const State& x, const Reference& reference, double t_start,
                    const std::vector<double>& tensions, double& when) const;

 private:
  TerminationSpec spec_;
  const Model* model_ = nullptr;
  bool any_ = false;
};

}  // namespace multilift

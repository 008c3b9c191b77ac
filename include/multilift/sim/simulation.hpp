#pragma once
// The simulation loop: steps an integrator from t = 0 to the duration, samples the
// run every `log_stride` steps (and at the final time), hands each sample to a sink,
// and stops with a message if the state stops being finite.
#include <atomic>
#include <span>
#include <string>
#include <vector>

#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/reference.hpp"

namespace multilift {

// Everything known about the system at a logged instant. References stay valid only
// during the SampleSink::write call.
struct Sample {
  double t;
  const State& x;
  const Inputs& u;         // the inputs acting at t
  const Accelerations& a;  // accelerations and link tensions at t
  const Vec3& y_d;         // desired load position
  Energy E;
  double internal_kinetic;        // kinetic energy about the centre of mass
  double power;                   // Σ u_i·ẋ_i + M_i·Ω_i + external forces' power
  std::span<const double> extra;  // values of the Channels given to simulate(), if any
};

// Further named quantities logged with every sample, e.g. a controller's errors.
class Channels {
 public:
  virtual ~Channels() = default;
  virtual const std::vector<std::string>& names() const = 0;
  // Writes names().size() values for (t, x); may throw like an InputSource.
  virtual void evaluate(double t, const State& x, double* out) = 0;
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void write(const Sample& s) = 0;
};

struct SimulationConfig {
  double duration = 0.0;        // [s]
  double step = 1e-3;           // h [s]; the last step is shortened to end at duration
  std::size_t log_stride = 10;  // steps between samples
  std::string method = "rkmk4";
};

struct SimulationOutcome {
  bool ok = true;
  std::string error;  // set when !ok: what went wrong, and when
  std::size_t steps = 0;
  double t_final = 0.0;
  State final_state;
  double wall_seconds = 0.0;  // stepping and sampling, without set-up
};

// Number of steps of a run: the duration divided by h, rounded up, with a tolerance
// of 1e-9 steps so that 2.0 / 1e-3 gives 2000 and not 2001.
std::size_t step_count(double duration, double h);

// Runs the loop. `progress`, when given, is set to the fraction done (for a progress
// line drawn by another thread); `stop`, when given and set (by a signal handler, say),
// ends the run after the current step as a failed run, "interrupted at t = ...", with
// everything logged so far. Never throws for a failing run: see outcome.ok.
SimulationOutcome simulate(const Model& model, const State& x0, InputSource& inputs,
                           const Reference& reference, const SimulationConfig& config,
                           SampleSink& sink, std::atomic<double>* progress = nullptr,
                           Channels* channels = nullptr, const std::atomic<bool>* stop = nullptr);

}  // namespace multilift

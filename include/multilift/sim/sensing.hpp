#pragma once
// What the controller sees: the state, delayed by whole integrator steps and with
// noise on every part (docs/model.md §11). The plant evolves with the true state; the
// Sensor stands between the zero-order hold and the law, so the noise is drawn once per
// control update k (t_k = k/rate), from draws that depend only on (seed, part, vehicle,
// axis, k): the same seed gives the same run whatever else is on, each vehicle's noise
// is its own, and evaluating an update twice gives the same numbers.
//
//   ŷ = y + σ_y n,  ẏ̂ = ẏ + σ_ẏ n,  Ω̂_i = Ω_i + σ_Ω n,  R̂_i = R_i exp(σ_R n̂)  (body frame)
//   R̂_0 = R_0 exp(σ_R0 n̂),  Ω̂_0 = Ω_0 + σ_Ω0 n   (a rigid-body load, body frame)
//   q̂_i = exp(σ_q (n - (n·q_i) q_i)^) q_i   (turned about an axis normal to q_i)
//   ω̂_i = P(q̂_i) (ω_i + σ_ω n)   (projected normal to q̂_i, as a link rate must be)
//
// with n independent standard normal vectors.
#include <cstdint>
#include <memory>
#include <vector>

#include "multilift/control/input_source.hpp"
#include "multilift/model/model.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

struct SensingSpec {
  struct Noise {
    double y = 0.0, y_dot = 0.0;  // [m], [m/s]
    double q = 0.0, omega = 0.0;  // [rad], [rad/s]
    double R = 0.0, Omega = 0.0;  // [rad], [rad/s]
    double R0 = 0.0, Omega0 = 0.0;  // a rigid-body load's [rad], [rad/s]
    bool any() const {
      return y > 0 || y_dot > 0 || q > 0 || omega > 0 || R > 0 || Omega > 0 || R0 > 0 ||
             Omega0 > 0;
    }
  };
  Noise noise;
  double delay = 0.0;  // [s], a whole number of integrator steps
  std::uint64_t seed = 0;
  // `step` is integrator.step, `rate` controller.rate (0: none, which noise and delay
  // need).
  void describe(Archive& a, double step, double rate);
};

// The states at the ends of the last steps, for a delayed measurement: the Simulator
// records each, and the Sensor reads the one `delay` before now.
class StateHistory {
 public:
  // Room for the states of `steps` + 1 instants.
  StateHistory(std::size_t steps, const State& x0);
  // Forgets the states kept; x is the state at t.
  void clear(double t, const State& x);
  void push(double t, const State& x);
  // The state at t (to within 1e-6 of the step h), or the oldest kept if t is before
  // it (before t = 0: the initial state).
  const State& at(double t, double h) const;

 private:
  std::vector<State> states_;
  std::vector<double> times_;
  std::size_t next_ = 0, size_ = 0;
};

class Sensor final : public InputSource {
 public:
  // `history` (null without delay) is owned by the Simulator.
  Sensor(std::unique_ptr<InputSource> law, const SensingSpec& spec, double rate, double step,
         const StateHistory* history);
  void evaluate(double t, const State& x, Inputs& u) override;
  const SolveTimes* allocation_times() const override { return law_->allocation_times(); }
  bool constrain(State& x) override { return law_->constrain(x); }
  // The state the law saw at its last evaluation.
  const State& measured() const { return measured_; }

 private:
  std::unique_ptr<InputSource> law_;
  SensingSpec spec_;
  double rate_, step_;
  const StateHistory* history_;
  State measured_;
};

}  // namespace multilift

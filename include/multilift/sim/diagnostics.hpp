#pragma once
// What a run did that a real vehicle could not, followed at every step (not only at the
// logged rows) from the first evaluation of each step: per vehicle the largest |M_i|
// applied and commanded and |Ω_i|, the range of f_i and of the tension, the time spent
// with the link in compression and with a rotor at a limit. summary.json records them,
// and the warnings are printed at the end of a run (docs/model.md §12).
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

// The body rate above which a warning is given: 2000 °/s, the largest full-scale range
// of common MEMS gyroscopes (MPU-6000, BMI088, ICM-42688), so a rate an ordinary
// flight controller cannot even measure.
inline constexpr double body_rate_warning_deg = 2000.0;  // °/s
inline constexpr double body_rate_warning = body_rate_warning_deg * std::numbers::pi / 180.0;

// The share of the run with a rotor at a limit above which a warning is given. A
// recoverable start saturates briefly while the initial attitude errors are taken out
// (scenarios/rotors-relative-n4.yaml: 0.27 s of 10 s, 2.7 %); a run whose rotors cannot
// do what the law asks stays there (paper-relative-n4-rotors: the whole run).
inline constexpr double saturation_warning_share = 0.05;

class RunDiagnostics {
 public:
  struct Vehicle {
    double peak_M = 0.0, peak_W = 0.0;  // |M_i| applied [N m], |Ω_i| [rad/s]
    double peak_M_command = 0.0;        // |M_i| commanded [N m]
    double min_f = 0.0, max_f = 0.0;    // f_i applied [N]
    double min_tension = 0.0;           // [N]
    double compression_time = 0.0;      // time with tension < 0 [s]
    double saturation_time = 0.0;       // time with a rotor at a limit [s]
  };

  explicit RunDiagnostics(std::size_t n = 0) : vehicles_(n) {}
  void clear();
  // The instant x at the start of a step of length h, with what acted there and the
  // |M_i| commanded (ClosedLoop::Record).
  void add(double h, const State& x, const std::vector<double>& f, const std::vector<double>& M,
           const std::vector<double>& tension, const std::vector<char>& saturated,
           const std::vector<double>& M_command);
  // The state a step reached: its |Ω_i| count in peak_W as those of the steps' starts do,
  // so that the run's last state (a flight lost or ended there) is not left out.
  void reach(const State& x);
  // A step of length h, ending at t, after which the controller put an integral
  // estimate back onto its bound (InputSource::constrain, docs/model.md (17.4)).
  void add_bounded(double t, double h) {
    if (bounded_time_ == 0.0) first_bounded_ = t;
    bounded_time_ += h;
  }
  double bounded_time() const { return bounded_time_; }
  bool empty() const { return steps_ == 0; }
  // The run's duration so far: the sum of the step lengths.
  double duration() const { return duration_; }
  const std::vector<Vehicle>& vehicles() const { return vehicles_; }
  // peak_M1, peak_M_command1, peak_W1, min_f1, max_f1, min_tension1, compression_time1,
  // saturation_time1, then vehicle 2, ...; nothing before the first step.
  std::vector<std::pair<std::string, double>> figures() const;

  // One line per physically impossible thing seen: thrust below zero on a vehicle
  // without rotors, a link in compression that the controller does not mean to invert
  // (`inverted`: one flag per vehicle, or empty for none), |Ω_i| above
  // body_rate_warning; on a vehicle with rotors, a rotor at a limit for more than
  // saturation_warning_share of the run, and a commanded |M_i| above the largest the
  // rotors can make (Rotors::largest_moment); and the time an integral estimate of the
  // controller was held at its bound (17.4), where the disturbance beyond it acts
  // uncompensated.
  std::vector<std::string> warnings(const Model& model, const std::vector<bool>& inverted) const;

 private:
  std::vector<Vehicle> vehicles_;
  std::size_t steps_ = 0;
  double duration_ = 0.0;
  double bounded_time_ = 0.0, first_bounded_ = 0.0;
};

}  // namespace multilift

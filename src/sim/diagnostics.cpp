#include "multilift/sim/diagnostics.hpp"

#include <algorithm>
#include <cstdio>
#include <numbers>

namespace multilift {

void RunDiagnostics::clear() {
  for (Vehicle& v : vehicles_) v = Vehicle{};
  steps_ = 0;
  duration_ = 0.0;
  bounded_time_ = first_bounded_ = 0.0;
}

void RunDiagnostics::add(double h, const State& x, const std::vector<double>& f,
                         const std::vector<double>& M, const std::vector<double>& tension,
                         const std::vector<char>& saturated, const std::vector<double>& M_command) {
  const bool first = steps_ == 0;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    Vehicle& v = vehicles_[i];
    const double W = x.Omega(i).norm();
    if (first) {
      v.min_f = v.max_f = f[i];
      v.min_tension = tension[i];
    }
    v.peak_M = std::max(v.peak_M, M[i]);
    v.peak_M_command = std::max(v.peak_M_command, M_command[i]);
    v.peak_W = std::max(v.peak_W, W);
    v.min_f = std::min(v.min_f, f[i]);
    v.max_f = std::max(v.max_f, f[i]);
    v.min_tension = std::min(v.min_tension, tension[i]);
    if (tension[i] < 0.0) v.compression_time += h;
    if (saturated[i]) v.saturation_time += h;
  }
  ++steps_;
  duration_ += h;
}

void RunDiagnostics::reach(const State& x) {
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    vehicles_[i].peak_W = std::max(vehicles_[i].peak_W, x.Omega(i).norm());
}

std::vector<std::pair<std::string, double>> RunDiagnostics::figures() const {
  std::vector<std::pair<std::string, double>> out;
  if (empty()) return out;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const Vehicle& v = vehicles_[i];
    const std::string k = std::to_string(i + 1);
    out.emplace_back("peak_M" + k, v.peak_M);
    out.emplace_back("peak_M_command" + k, v.peak_M_command);
    out.emplace_back("peak_W" + k, v.peak_W);
    out.emplace_back("min_f" + k, v.min_f);
    out.emplace_back("max_f" + k, v.max_f);
    out.emplace_back("min_tension" + k, v.min_tension);
    out.emplace_back("compression_time" + k, v.compression_time);
    out.emplace_back("saturation_time" + k, v.saturation_time);
  }
  // The least of every link at every step: the sweep metric of the same name, so that
  // summary.json's one minimum over all links is the one min_tension<i> are part of.
  if (!vehicles_.empty()) {
    double least = vehicles_.front().min_tension;
    for (const Vehicle& v : vehicles_) least = std::min(least, v.min_tension);
    out.emplace_back("min_tension", least);
  }
  return out;
}

std::vector<std::string> RunDiagnostics::warnings(const Model& model,
                                                  const std::vector<bool>& inverted) const {
  std::vector<std::string> out;
  if (empty()) return out;
  char buf[256];
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const Vehicle& v = vehicles_[i];
    if (v.min_f < 0.0 && !model.rotors(i)) {
      std::snprintf(
          buf, sizeof buf,
          "vehicle %zu: thrust down to f = %.4g N; rotors cannot push (this vehicle has no "
          "rotors section; vehicles.%zu.rotors would set their limits)",
          i + 1, v.min_f, i + 1);
      out.emplace_back(buf);
    }
    const bool meant = i < inverted.size() && inverted[i];
    if (v.min_tension < 0.0 && !meant) {
      std::snprintf(buf, sizeof buf,
                    "vehicle %zu: link in compression for %.4g s (tension down to %.4g N); a "
                    "cable cannot push",
                    i + 1, v.compression_time, v.min_tension);
      out.emplace_back(buf);
    }
    if (v.peak_W > body_rate_warning) {
      // Whole degrees, but not the 48 digits of a diverged run's 1e45 rad/s.
      const double deg = v.peak_W * 180.0 / std::numbers::pi;
      std::snprintf(buf, sizeof buf,
                    deg < 1e9 ? "vehicle %zu: body rate up to |Omega| = %.4g rad/s (%.0f deg/s), "
                                "above the %.0f deg/s a flight controller's gyroscope measures"
                              : "vehicle %zu: body rate up to |Omega| = %.4g rad/s (%.4g deg/s), "
                                "above the %.0f deg/s a flight controller's gyroscope measures",
                    i + 1, v.peak_W, deg, body_rate_warning_deg);
      out.emplace_back(buf);
    }
    const Rotors* rotors = model.rotors(i);
    if (!rotors) continue;
    if (v.saturation_time > saturation_warning_share * duration_) {
      std::snprintf(buf, sizeof buf,
                    "vehicle %zu: a rotor at its limit for %.4g s of %.4g s (%.1f %%)", i + 1,
                    v.saturation_time, duration_, 100.0 * v.saturation_time / duration_);
      out.emplace_back(buf);
    }
    // Compared with the norm: no rotor thrusts make a moment longer than
    // largest_moment() in any direction, so a command above it is out of reach whatever
    // its direction (one below may still be, in a direction the rotors are weaker in).
    const double can = rotors->largest_moment();
    if (v.peak_M_command > can) {
      std::snprintf(buf, sizeof buf,
                    "vehicle %zu: moment commanded up to |M| = %.4g N m, above the %.4g N m "
                    "its rotors make at most (largest |M| with every rotor within its limits)",
                    i + 1, v.peak_M_command, can);
      out.emplace_back(buf);
    }
  }
  if (bounded_time_ > 0.0) {
    std::snprintf(buf, sizeof buf,
                  "an integral estimate of the controller was held at its bound "
                  "(controller.integral.limit, or limit_R0) for %.4g s of %.4g s, from t = "
                  "%.4g s: the disturbance beyond the bound acts uncompensated there "
                  "(docs/model.md (17.4))",
                  bounded_time_, duration_, first_bounded_);
    out.emplace_back(buf);
  }
  return out;
}

}  // namespace multilift

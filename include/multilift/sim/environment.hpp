#pragma once
// `environment:` in a scenario: the wind (a mean, Dryden turbulence, discrete gusts),
// the drag through which it acts on the load and the vehicles, and measured force
// profiles read from CSV files (docs/model.md §9). Each is off when absent; the
// disturbance registry (disturbance.hpp) makes them from these specs.
#include <cstdint>
#include <string>
#include <vector>

#include "multilift/geometry/types.hpp"
#include "multilift/sim/termination.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

struct TurbulenceSpec {
  enum class Intensity { light, moderate, severe };
  std::string model_name = "dryden";
  Intensity intensity = Intensity::moderate;
  double altitude = 10.0;            // h [m] above ground, for intensity and lengths
  Vec3 sigma = Vec3::Zero();         // σ_u, σ_v, σ_w [m/s]; zero: from the intensity
  Vec3 scale_length = Vec3::Zero();  // L_u, L_v, L_w [m]; zero: from the altitude
  double airspeed = 0.0;             // V [m/s]; 0: |wind.mean|
  double grid_step = 0.01;           // Δ [s] of the turbulence's own time grid
  void describe(Archive& a);
};

struct GustSpec {
  double start = 0.0, duration = 1.0;  // [s]
  Vec3 peak = Vec3::Zero();            // [m/s], inertial frame
  void describe(Archive& a);
  // (1 - cos(2π (t - start)/duration))/2 · peak within the gust, zero outside.
  Vec3 at(double t) const;
};

struct WindSpec {
  Vec3 mean = Vec3::Zero();  // [m/s], inertial frame
  bool has_turbulence = false;
  TurbulenceSpec turbulence;
  std::vector<GustSpec> gusts;
  void describe(Archive& a);
};

struct DragCoefficients {
  double linear = 0.0;     // c_1 [N/(m/s)]
  double quadratic = 0.0;  // c_2 [N/(m/s)²]
  void describe(Archive& a, const char* body);
  bool any() const { return linear > 0.0 || quadratic > 0.0; }
  // -c_1 v - c_2 |v| v for the air velocity v relative to the body.
  Vec3 force(const Vec3& v) const { return -(linear + quadratic * v.norm()) * v; }
};

struct DragSpec {
  DragCoefficients payload, vehicles;
  void describe(Archive& a);
};

struct ForceProfileSpec {
  enum class Body { payload, vehicle };
  std::string file;  // t, F_x, F_y, F_z rows; relative to the scenario file
  Body on = Body::payload;
  double vehicle = 1.0;  // the vehicle (from 1) when on: vehicle
  void describe(Archive& a, std::size_t n);
};

struct EnvironmentSpec {
  bool has_wind = false, has_drag = false;
  WindSpec wind;
  DragSpec drag;
  std::vector<ForceProfileSpec> forces;
  std::uint64_t seed = 0;  // of the turbulence
  bool has_ground = false;  // absent: no ground
  GroundSpec ground;
};

}  // namespace multilift

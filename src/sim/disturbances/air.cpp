// The wind and the drag through which it acts (docs/model.md §9): the air velocity is
// the same at the load and at the vehicles, whose separation (~1 m) is small against
// the turbulence's scale lengths (≥ 10 m at any altitude), and
//
//   w(t) = w̄ + T (u, v, w)(t) + Σ gusts(t),   F = -c_1 v_rel - c_2 |v_rel| v_rel,
//   v_rel = (body velocity) - w(t),
//
// with T turning the turbulence's axes (along the horizontal mean wind, across it,
// along e3) into the inertial frame.
#include <cmath>
#include <optional>

#include "dryden.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {
namespace {

const std::vector<ChannelGroup>& wind_groups() {
  static const std::vector<ChannelGroup> groups{
      {false,
       {{"wind", "wind", 3, 1, "m/s",
         "air velocity at the load: mean, turbulence and gusts, inertial frame"}}}};
  return groups;
}

class Air final : public Disturbance, public ChannelSource {
 public:
  Air(const EnvironmentSpec& e, const Model& model) : model_(model), spec_(e) {
    const WindSpec& w = e.wind;
    if (e.has_wind && w.has_turbulence) {
      const TurbulenceSpec& t = w.turbulence;
      DrydenParameters p;
      Vec3 sigma, length;
      try {
        dryden_low_altitude(static_cast<TurbulenceIntensity>(t.intensity), t.altitude, sigma,
                            length);
      } catch (const std::invalid_argument& err) {
        throw SpecError("environment.wind.turbulence.altitude", err.what());
      }
      p.sigma = t.sigma.isZero(0.0) ? sigma : t.sigma;
      p.scale_length = t.scale_length.isZero(0.0) ? length : t.scale_length;
      const Vec3 horizontal(w.mean.x(), w.mean.y(), 0.0);
      p.airspeed = t.airspeed > 0.0 ? t.airspeed : w.mean.norm();
      if (!(p.airspeed > 0.0))
        throw SpecError("environment.wind.turbulence.airspeed",
                        "the frozen turbulence needs a speed at which it passes: set "
                        "wind.mean or turbulence.airspeed > 0");
      p.grid_step = t.grid_step;
      p.seed = e.seed;
      turbulence_.emplace(p);
      // u along the horizontal mean wind (e1 if it has none), v across it, w along e3.
      const Vec3 u = horizontal.norm() > 0.0 ? Vec3(horizontal.normalized()) : e1;
      axes_.col(0) = u;
      axes_.col(1) = e3.cross(u);
      axes_.col(2) = e3;
    }
  }

  Vec3 wind(double t) {
    if (!spec_.has_wind) return Vec3::Zero();
    Vec3 w = spec_.wind.mean;
    if (turbulence_) w += axes_ * turbulence_->at(t);
    for (const GustSpec& g : spec_.wind.gusts) w += g.at(t);
    return w;
  }

  void add(double t, const State& x, ExternalForces& F) override {
    if (!spec_.has_drag) return;
    const Vec3 w = wind(t);
    const DragSpec& d = spec_.drag;
    if (d.payload.any()) F.load += d.payload.force(x.y_dot() - w);
    if (d.vehicles.any())
      for (std::size_t i = 0; i < model_.n(); ++i)
        F.vehicles[i] += d.vehicles.force(vehicle_velocity(model_, x, i) - w);
  }

  ChannelSource* channels() override { return spec_.has_wind ? this : nullptr; }
  const std::vector<ChannelGroup>& groups() const override { return wind_groups(); }
  void evaluate(double t, const State&, double* out) override {
    const Vec3 w = wind(t);
    out[0] = w.x();
    out[1] = w.y();
    out[2] = w.z();
  }

 private:
  const Model& model_;
  EnvironmentSpec spec_;
  std::optional<DrydenTurbulence> turbulence_;
  Mat3 axes_ = Mat3::Identity();
};

}  // namespace

std::unique_ptr<Disturbance> make_air(const Scenario& s, const Model& model) {
  const EnvironmentSpec& e = s.environment;
  if (!s.has_environment || (!e.has_wind && !e.has_drag)) return nullptr;
  return std::make_unique<Air>(e, model);
}

void describe_air(Scenario& s, Archive& a) {
  EnvironmentSpec& e = s.environment;
  a.optional_section({.key = "wind",
                      .doc = "the air's velocity: a mean, Dryden turbulence and gusts; it acts "
                             "through environment.drag",
                      .default_doc = "still air"},
                     e.has_wind, [&](Archive& w) { e.wind.describe(w); });
  a.optional_section({.key = "drag",
                      .doc = "aerodynamic drag on the load and the vehicles, against the air's "
                             "velocity",
                      .default_doc = "none"},
                     e.has_drag, [&](Archive& d) { e.drag.describe(d); });
  seed_field(
      a, {.key = "seed", .doc = "the seed of the turbulence: the same seed gives the same wind"},
      e.seed);
  a.check([&] {
    if (e.has_wind && !e.has_drag)
      throw SpecError("wind",
                      "acts only through drag: add environment.drag (payload and/or "
                      "vehicles coefficients)");
  });
}

std::vector<ChannelGroup> air_channel_groups() {
  return wind_groups();
}

}  // namespace multilift

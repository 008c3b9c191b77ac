// The keys of `environment:` (docs/scenarios.md is generated from them).
#include "multilift/sim/environment.hpp"

#include <cmath>
#include <numbers>

#include "multilift/spec/format.hpp"

namespace multilift {

void TurbulenceSpec::describe(Archive& a) {
  a.choice({.key = "model", .doc = "the turbulence model: dryden (MIL-F-8785C)"}, model_name,
           {"dryden"}, "turbulence model");
  a.enumeration({.key = "intensity",
                 .doc = "MIL-F-8785C low-altitude intensity, giving σ at `altitude`: light, "
                        "moderate or severe (wind at 20 ft of 15, 30, 45 knots)"},
                intensity,
                {{"light", Intensity::light},
                 {"moderate", Intensity::moderate},
                 {"severe", Intensity::severe}},
                "turbulence intensity");
  a.number({.key = "altitude",
            .doc = "the height above ground of the standard's σ and L, at most 304.8 (1000 ft; "
                   "below 3.048 taken as 3.048)",
            .unit = "m"},
           altitude, Bound::non_negative);
  a.check([&] {
    if (altitude > 304.8)
      throw SpecError("altitude", "the low-altitude model applies up to 304.8 m (1000 ft), found " +
                                      number_text(altitude));
  });
  a.vector({.key = "sigma",
            .doc = "σ_u, σ_v, σ_w along the mean wind, across it and along e3; [0, 0, 0]: from "
                   "`intensity`",
            .unit = "m/s",
            .default_doc = "from intensity"},
           sigma);
  a.vector({.key = "scale_length",
            .doc = "L_u, L_v, L_w; [0, 0, 0]: from `altitude`",
            .unit = "m",
            .default_doc = "from altitude"},
           scale_length);
  a.check([&] {
    if ((sigma.array() < 0.0).any())
      throw SpecError("sigma", "must be >= 0, found " + vector_text(sigma));
    if (!scale_length.isZero(0.0) && !(scale_length.array() > 0.0).all())
      throw SpecError("scale_length", "must be positive (or all 0: from altitude), found " +
                                          vector_text(scale_length));
  });
  a.number({.key = "airspeed",
            .doc = "V, the speed at which the frozen turbulence passes the vehicles; 0: |mean|",
            .unit = "m/s",
            .default_doc = "|wind.mean|"},
           airspeed, Bound::non_negative);
  a.number({.key = "grid_step",
            .doc = "Δ of the turbulence's own time grid (cubic between its points), independent "
                   "of integrator.step",
            .unit = "s"},
           grid_step, Bound::positive);
}

void GustSpec::describe(Archive& a) {
  a.number({.key = "start", .doc = "when the gust begins", .unit = "s", .required = true}, start,
           Bound::non_negative);
  a.number({.key = "duration", .doc = "how long it lasts", .unit = "s", .required = true}, duration,
           Bound::positive);
  a.vector({.key = "peak",
            .doc = "its largest wind, at mid-gust, inertial frame",
            .unit = "m/s",
            .required = true},
           peak);
  std::string shape = "one-minus-cosine";
  a.choice({.key = "shape", .doc = "one-minus-cosine: (1 - cos(2π (t - start)/duration))/2 · peak"},
           shape, {"one-minus-cosine"}, "gust shape");
}

Vec3 GustSpec::at(double t) const {
  const double s = (t - start) / duration;
  if (!(s > 0.0 && s < 1.0)) return Vec3::Zero();
  return 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * s)) * peak;
}

void WindSpec::describe(Archive& a) {
  a.vector({.key = "mean", .doc = "the steady wind, inertial frame", .unit = "m/s"}, mean);
  a.optional_section({.key = "turbulence",
                      .doc = "Dryden turbulence on top of the mean (docs/model.md §9)",
                      .default_doc = "none"},
                     has_turbulence, [&](Archive& t) { turbulence.describe(t); });
  SectionList list = section_list(gusts, [](GustSpec& g, Archive& e) { g.describe(e); });
  list.entries = "of gusts (entries starting with '-')";
  list.entry_doc = "a map with a gust's start, duration, peak and shape";
  a.sections({.key = "gusts", .doc = "discrete gusts added to the wind", .default_doc = "none"},
             list);
  // Frozen turbulence is carried past the vehicles by the mean wind or by airspeed.
  a.check([&] {
    // Each component finite, |mean|² may still overflow (1e308 m/s): the turbulence
    // then failed unnamed, or the drag at the first step.
    if (!std::isfinite(mean.squaredNorm()))
      throw SpecError("mean", "too large to compute with: |mean|² overflows a double (" +
                                  number_text(mean.x()) + ", " + number_text(mean.y()) + ", " +
                                  number_text(mean.z()) + " m/s)");
    if (has_turbulence && !(turbulence.airspeed > 0.0) && !(mean.norm() > 0.0))
      throw SpecError("turbulence",
                      "the frozen turbulence needs a speed at which it passes: set "
                      "environment.wind.mean or environment.wind.turbulence.airspeed > 0");
  });
}

void DragCoefficients::describe(Archive& a, const char* body) {
  const std::string linear_doc = std::string("c_1 of F = -c_1 v - c_2 |v| v on ") + body +
                                 ", v its velocity relative to the air";
  a.number({.key = "linear", .doc = linear_doc.c_str(), .unit = "N s/m"}, linear,
           Bound::non_negative);
  const std::string quadratic_doc = std::string("c_2 of the same law on ") + body;
  a.number({.key = "quadratic", .doc = quadratic_doc.c_str(), .unit = "N s²/m²"}, quadratic,
           Bound::non_negative);
}

void DragSpec::describe(Archive& a) {
  a.section({.key = "payload", .doc = "the drag of the load"},
            [&](Archive& s) { payload.describe(s, "the load"); });
  a.section({.key = "vehicles",
             .doc = "the drag of each vehicle, the same for all, in the inertial frame "
                    "(isotropic, whatever the attitude)"},
            [&](Archive& s) { vehicles.describe(s, "each vehicle"); });
}

void ForceProfileSpec::describe(Archive& a, std::size_t n) {
  a.text({.key = "file",
          .doc = "a CSV file of rows t, F_x, F_y, F_z (s, N, inertial frame; times increasing; "
                 "a header row is allowed), relative to the scenario file; linearly "
                 "interpolated, held at the first and last rows outside them",
          .required = true},
         file);
  a.enumeration({.key = "on", .doc = "the body it acts on: payload or vehicle"}, on,
                {{"payload", Body::payload}, {"vehicle", Body::vehicle}}, "body");
  a.number({.key = "vehicle", .doc = "the vehicle it acts on (from 1) when on: vehicle"}, vehicle,
           Bound::positive);
  a.check([&] {
    if (vehicle != std::floor(vehicle) || (n > 0 && vehicle > static_cast<double>(n)))
      throw SpecError("vehicle", "must be a vehicle number from 1 to " + std::to_string(n) +
                                     ", found " + number_text(vehicle));
  });
}

}  // namespace multilift

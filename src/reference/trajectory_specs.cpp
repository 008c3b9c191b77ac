// The keys of the transfer, waypoints, circle, lemniscate and helix references
// (docs/scenarios.md is generated from them; docs/references.md explains them).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "multilift/reference/reference_spec.hpp"
#include "multilift/reference/trajectories.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

void TransferSpec::describe(Archive& a, const SpecContext&) {
  a.vector({.key = "start",
            .doc = "where the transfer starts",
            .unit = "m",
            .default_doc = "payload.position"},
           start);
  a.vector({.key = "to", .doc = "where it ends", .unit = "m", .required = true}, to);
  a.number({.key = "start_time", .doc = "when it starts; at rest at start before", .unit = "s"},
           start_time, Bound::non_negative);
  a.number({.key = "duration", .doc = "how long it takes, T > 0", .unit = "s", .required = true},
           duration, Bound::positive);
  a.boolean({.key = "back", .doc = "after `hold` seconds at `to`, back to start in T"}, back);
  a.number({.key = "hold", .doc = "the time at `to` before going back", .unit = "s"}, hold,
           Bound::non_negative);
  attitude.describe(a);
}

std::unique_ptr<Reference> TransferSpec::make() const {
  return std::make_unique<TransferReference>(start, to, start_time, duration, back, hold);
}

void WaypointsSpec::describe(Archive& a, const SpecContext&) {
  a.vectors({.key = "points",
             .doc = "the points P_0, P_1, ... y_d passes, at least two",
             .unit = "m",
             .required = true},
            points);
  a.numbers({.key = "times",
             .doc = "the time of each point, increasing from 0 (or give speed)",
             .unit = "s"},
            times, {.empty_is_absent = true});
  a.number({.key = "speed",
            .doc = "instead of times: the largest speed |ẏ_d| along the path (times in "
                   "proportion to the legs' lengths, then scaled so that max |ẏ_d| is this)",
            .unit = "m/s"},
           speed, Bound::non_negative);
  a.vectors({.key = "velocities",
             .doc = "optional, with order7 only: ẏ_d at each point, zero at the first and "
                    "last (at rest)",
             .unit = "m/s"},
            velocities, {.empty_is_absent = true});
  a.enumeration({.key = "minimize",
                 .doc = "snap: minimum snap, ∫|y_d^(4)|², degree 7, C⁶ at the knots, flown "
                        "on a time law that brings it to rest to order 6 at the ends; order7: "
                        "∫|y_d^(7)|², degree 13, C¹² at the knots, at rest to order 6 at the "
                        "ends (docs/references.md)"},
                minimize, {{"snap", Minimize::snap}, {"order7", Minimize::order7}},
                "waypoint spline");
  a.numbers({.key = "yaw",
             .doc = "optional: a rigid-body load's desired yaw psi at each point, one per "
                    "point, joined by the points' spline (same times, at rest at both ends): "
                    "R_0d(t) = Rz(psi(t)) R, R of attitude (type fixed) or I",
             .unit = "rad"},
            yaw, {.empty_is_absent = true});
  attitude.describe(a);
  a.check([&] {
    if (points.size() < 2)
      throw SpecError("points",
                      "needs at least two points, found " + std::to_string(points.size()));
    if (!times.empty() && speed > 0.0) throw SpecError("speed", "give times or speed, not both");
    if (times.empty() && !(speed > 0.0))
      throw SpecError("times", "give times (one per point, the first 0) or a speed > 0");
    if (!times.empty()) {
      if (times.size() != points.size())
        throw SpecError("times", "needs one time per point: " + std::to_string(points.size()) +
                                     " points, found " + std::to_string(times.size()) + " times");
      if (times[0] != 0.0)
        throw SpecError("times", "the first time must be 0, found " + number_text(times[0]));
      for (std::size_t i = 1; i < times.size(); ++i)
        if (!(times[i] > times[i - 1]))
          throw SpecError("times", "must increase: entry " + std::to_string(i + 1) + " (" +
                                       number_text(times[i]) + ") is not after entry " +
                                       std::to_string(i) + " (" + number_text(times[i - 1]) + ")");
      // A leg's spline coefficients grow as a power of 1/(its time) up to the degree (7 or
      // 13): [0, 1, 1 + 2.2e-16] put y_d at 4e76 m. Far below any leg a vehicle can fly.
      for (std::size_t i = 1; i < times.size(); ++i)
        if (times[i] - times[i - 1] < 1e-9 * times.back())
          throw SpecError("times", "entry " + std::to_string(i + 1) + " is only " +
                                       number_text(times[i] - times[i - 1]) + " s after entry " +
                                       std::to_string(i) +
                                       ": each leg needs at least 1e-9 of the " +
                                       number_text(times.back()) + " s the points span");
    } else {
      for (std::size_t i = 1; i < points.size(); ++i)
        if ((points[i] - points[i - 1]).norm() == 0.0)
          throw SpecError("points",
                          "points " + std::to_string(i) + " and " + std::to_string(i + 1) +
                              " coincide: at a speed, each leg needs a length (give times)");
    }
    if (!velocities.empty()) {
      if (velocities.size() != points.size())
        throw SpecError("velocities",
                        "needs one velocity per point: " + std::to_string(points.size()) +
                            " points, found " + std::to_string(velocities.size()));
      if (!velocities.front().isZero(0.0) || !velocities.back().isZero(0.0))
        throw SpecError("velocities",
                        "the first and last must be [0, 0, 0]: y_d starts and ends at rest");
      if (minimize == Minimize::snap)
        throw SpecError("velocities",
                        "need minimize: order7 (the minimum-snap spline's 6th derivative "
                        "would jump where a velocity is fixed)");
    }
    if (!yaw.empty()) {
      if (yaw.size() != points.size())
        throw SpecError("yaw", "needs one yaw per point: " + std::to_string(points.size()) +
                                   " points, found " + std::to_string(yaw.size()) + " yaws");
      for (std::size_t i = 0; i < yaw.size(); ++i)
        if (!std::isfinite(yaw[i]))
          throw SpecError("yaw", "entry " + std::to_string(i + 1) + " is not finite");
      // Two sources of ψ(t): the yaws would be ignored or the rate.
      if (attitude.given && attitude.type == AttitudeSpec::Type::heading)
        throw SpecError("yaw", "cannot be combined with attitude: {type: heading}, which sets "
                               "psi(t) = yaw_rate t itself; give the yaws with attitude: "
                               "{type: fixed, R} (or no attitude), or drop yaw");
    }
    // The spline itself, at its key's line: one that cannot be computed (a singular
    // system) was found only when the run was built, and said without a key.
    try {
      (void)make();
    } catch (const std::invalid_argument& e) {
      throw SpecError(times.empty() ? "points" : "times", e.what());
    }
  });
}

std::vector<double> WaypointsSpec::knot_times() const {
  if (!times.empty()) return times;
  // Each leg's time in proportion to its length, the allocation of a steady cruise: y_d
  // does not stop at the interior knots. The square root of the length suits legs flown
  // from rest to rest; it keeps the example of docs/references.md farther from its box.
  std::vector<double> t{0.0};
  for (std::size_t i = 1; i < points.size(); ++i)
    t.push_back(t.back() + (points[i] - points[i - 1]).norm() / speed);
  // speed: the largest |ẏ_d|. Times scaled by c turn y_d(t) into y_d(t/c), every k-th
  // derivative scaled by c^-k, and the spline of the scaled times is that curve (its
  // optimality conditions scale alike), flown on the time law (W3) of the scaled times,
  // whose ramps are end legs and scale with them. So c = max |ẏ_d| / speed at the first
  // times, |ẏ_d| that of y_d = p(σ), the time law included.
  const double c = WaypointReference(minimize, points, t).max_speed().value / speed;
  for (double& v : t) v *= c;
  return t;
}

std::unique_ptr<Reference> WaypointsSpec::make() const {
  return std::make_unique<WaypointReference>(minimize, points, knot_times(), velocities);
}

LoadAttitude WaypointsSpec::load_attitude() const {
  if (yaw.empty()) return attitude.make();
  // ψ(t) as the first component of the points' spline through (ψ_j, 0, 0): the same
  // knots and minimize, hence the same smoothness and rest at both ends, and its exact
  // derivatives to Reference::max_order.
  std::vector<Vec3> psi;
  for (double v : yaw) psi.emplace_back(v, 0.0, 0.0);
  return LoadAttitude(attitude.R,
                      std::make_shared<WaypointReference>(minimize, std::move(psi), knot_times()));
}

std::string WaypointsSpec::warning() const {
  const WaypointReference r(minimize, points, knot_times(), velocities);
  double longest = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i)
    longest = std::max(longest, (points[i] - points[i - 1]).norm());
  const WaypointReference::Excursion e = r.box_excursion();
  if (!(e.distance > 0.1 * longest)) return "";
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "reference: y_d leaves the waypoints' bounding box by %.3g m (more than 10 %% "
                "of the longest leg, %.3g m) at t = %.3g s, at [%.3g, %.3g, %.3g] m%s",
                e.distance, longest, e.t, e.at.x(), e.at.y(), e.at.z(),
                minimize == Minimize::order7 ? "; minimize: snap keeps closer to the legs" : "");
  return buf;
}

void CurveSpec::describe_curve(Archive& a, CurveReference::Shape shape) {
  const bool eight = shape == CurveReference::Shape::lemniscate;
  a.vector({.key = "start",
            .doc = "where the curve starts (from rest)",
            .unit = "m",
            .default_doc = "payload.position"},
           start);
  a.vector({.key = "normal", .doc = "the normal of the curve's plane (e3: horizontal)"}, normal,
           rule::unit_vector("normal"));
  a.number({.key = eight ? "size" : "radius",
            .doc = eight ? "a, half the length of the figure-eight along u" : "the radius r",
            .unit = "m"},
           size, Bound::positive);
  a.number({.key = "angular_rate",
            .doc = "ω, the phase rate at full speed (its sign: the direction)",
            .unit = "rad/s"},
           angular_rate);
  a.number({.key = "ramp", .doc = "the time the phase rate takes from 0 to ω", .unit = "s"}, ramp,
           Bound::positive);
  if (shape == CurveReference::Shape::helix)
    a.number({.key = "climb_rate",
              .doc = "the speed along -normal at full phase rate (ramped with it)",
              .unit = "m/s"},
             climb_rate);
  attitude.describe(a);
}

std::unique_ptr<Reference> CurveSpec::make_curve(CurveReference::Shape shape) const {
  return std::make_unique<CurveReference>(shape, start, normal, size, angular_rate, ramp,
                                          climb_rate);
}

}  // namespace multilift

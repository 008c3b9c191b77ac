// The termination criteria and the ground's keys (termination.hpp).
#include "multilift/sim/termination.hpp"

#include <cmath>
#include <cstdio>

#include "multilift/model/dynamics.hpp"

namespace multilift {

namespace {

// A criterion's bound: off (NaN) when absent, else > 0, or >= 0 for max_compression.
NumberRule bound(bool zero_ok) {
  return {Bound::any, [zero_ok](double& v) {
            if (std::isnan(v)) return;
            if (!(zero_ok ? v >= 0.0 : v > 0.0) || std::isinf(v))
              throw SpecError("", zero_ok ? "must be a finite number >= 0" : "must be a finite number > 0");
          }};
}

std::string at(const char* format, double a, double b, double t) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, t);
  return buf;
}

}  // namespace

void TerminationSpec::describe(Archive& a) {
  a.number({.key = "load_error",
            .doc = "the flight is lost when the load is farther than this from y_d",
            .unit = "m",
            .default_doc = "off"},
           load_error, bound(false));
  a.number({.key = "vehicle_error",
            .doc = "the flight is lost when a vehicle is farther than this from the sphere of "
                   "radius l_i about y_d (where its link would hold it if the load were at y_d)",
            .unit = "m",
            .default_doc = "off"},
           vehicle_error, bound(false));
  a.number({.key = "max_compression",
            .doc = "the flight is lost when a link's tension falls below -max_compression (0: "
                   "any compression), checked at the start of every step",
            .unit = "N",
            .default_doc = "off"},
           max_compression, bound(true));
  a.number({.key = "max_body_rate",
            .doc = "the flight is lost when a vehicle's |Omega_i| exceeds this",
            .unit = "rad/s",
            .default_doc = "off"},
           max_body_rate, bound(false));
  a.boolean({.key = "stop",
             .doc = "the run ends at the first violation or ground contact; false: it is "
                    "recorded as the outcome and the run goes on"},
            stop);
}

void GroundSpec::describe(Archive& a) {
  a.number({.key = "z",
            .doc = "the ground plane z = value (e3 down: positive is below the origin); the "
                   "load or a vehicle reaching it crashes, located to 1e-13 s",
            .unit = "m",
            .required = true},
           z, {Bound::any, [](double& v) {
                 if (!std::isfinite(v)) throw SpecError("", "must be a finite number");
               }});
}

const char* flight_result_name(FlightResult r) {
  switch (r) {
    case FlightResult::completed:
      return "completed";
    case FlightResult::lost:
      return "lost";
    case FlightResult::crashed:
      return "crashed";
    case FlightResult::failed:
      return "failed";
  }
  return "failed";
}

std::string ground_reason(std::size_t body, double z_ground, double t) {
  const std::string who = body == 0 ? std::string("the load") : "vehicle " + std::to_string(body);
  char buf[160];
  std::snprintf(buf, sizeof buf, " reached the ground (environment.ground.z = %g m) at t = %.10g s",
                z_ground, t);
  return who + buf;
}

TerminationCheck::TerminationCheck(const TerminationSpec& spec, const Model& model)
    : spec_(spec),
      model_(&model),
      any_(!std::isnan(spec.load_error) || !std::isnan(spec.vehicle_error) ||
           !std::isnan(spec.max_compression) || !std::isnan(spec.max_body_rate)) {}

std::string TerminationCheck::check(double t, const State& x, const Reference& reference,
                                    double t_start, const std::vector<double>& tensions,
                                    double& when) const {
  when = t;
  if (!any_) return {};
  const Model& m = *model_;
  const bool errors = !std::isnan(spec_.load_error) || !std::isnan(spec_.vehicle_error);
  const Vec3 y_d = errors ? reference.position(t) : Vec3::Zero();
  if (!std::isnan(spec_.load_error)) {
    const double e = (x.y() - y_d).norm();
    if (!(e <= spec_.load_error))  // a NaN is lost too
      return at("the load %.6g m from y_d (termination.load_error = %g m) at t = %.10g s", e,
                spec_.load_error, t);
  }
  // Each criterion over every vehicle or link at once, in the order of the keys: the
  // reason names the one farthest beyond its bound (a NaN first), not the first in
  // index order.
  const auto worst = [&](auto&& beyond) {  // the index of the largest excess, if any
    std::size_t worst_i = m.n();
    double most = 0.0;
    for (std::size_t i = 0; i < m.n(); ++i) {
      const double b = beyond(i);
      if (std::isnan(b)) return i;
      if (b > most) most = b, worst_i = i;
    }
    return worst_i;
  };
  char who[96];
  if (!std::isnan(spec_.vehicle_error)) {
    // The sphere about where the link's end would be with the load at y_d: y_d itself
    // for a point load, y_d + R_0 ρ_i for a rigid body (at its attitude now, so that
    // with rigid links the distance stays at most |e_y|, as for the point).
    const auto off = [&](std::size_t i) {
      const Vec3 centre = y_d + (attachment_position(m, x, i) - x.y());
      return std::abs((vehicle_position(m, x, i) - centre).norm() - m.l(i));
    };
    if (const std::size_t i = worst([&](std::size_t i) { return off(i) - spec_.vehicle_error; });
        i < m.n()) {
      std::snprintf(who, sizeof who, "vehicle %zu ", i + 1);
      return who + at(m.rigid_body() ? "%.6g m off the sphere of radius l_i about y_d + R_0 rho_i "
                                       "(termination.vehicle_error = %g m) at t = %.10g s"
                                     : "%.6g m off the sphere of radius l_i about y_d "
                                       "(termination.vehicle_error = %g m) at t = %.10g s",
                      off(i), spec_.vehicle_error, t);
    }
  }
  if (!std::isnan(spec_.max_compression))
    if (const std::size_t i = worst([&](std::size_t i) {
          // a NaN tension is no compression (the state's own checks stop such a run)
          return i < tensions.size() && tensions[i] < -spec_.max_compression
                     ? -tensions[i] - spec_.max_compression
                     : 0.0;
        });
        i < m.n()) {
      std::snprintf(who, sizeof who, "link %zu ", i + 1);
      when = t_start;
      return who + at("in compression: tension %.4g N, below -%g N (termination.max_compression) "
                      "at t = %.10g s",
                      tensions[i], spec_.max_compression, t_start);
    }
  if (!std::isnan(spec_.max_body_rate))
    if (const std::size_t i =
            worst([&](std::size_t i) { return x.Omega(i).norm() - spec_.max_body_rate; });
        i < m.n()) {
      std::snprintf(who, sizeof who, "vehicle %zu ", i + 1);
      return who + at("at |Omega| = %.4g rad/s, above %g rad/s (termination.max_body_rate) at "
                      "t = %.10g s",
                      x.Omega(i).norm(), spec_.max_body_rate, t);
    }
  return {};
}

}  // namespace multilift

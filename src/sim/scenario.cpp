// The fields of a scenario, listed once (docs/scenarios.md is generated from them).
#include "multilift/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/format.hpp"
#include "multilift/spec/typed_variant.hpp"

namespace multilift {
namespace {

// Unit vectors and rotations are accepted within this, then normalised exactly.
constexpr double unit_tolerance = 1e-9;

const auto num = number_text;
const auto sci = sci_text;

void check_name(const std::string& name) {
  // A C0 character falls to the check below: a file name without control characters.
  if (const auto c = hidden_character(name); c && *c > 0x1f)
    throw SpecError("", "names the output folder results/<name>/, so it must not hold " +
                            code_point_text(*c) +
                            ", a control character or one that turns the direction of text "
                            "(the folder's name would read otherwise than it is)");
  if (name.empty() || name == "." || name == ".." ||
      name.find_first_of("/\\") != std::string::npos ||
      std::any_of(name.begin(), name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
    throw SpecError("",
                    "names the output folder results/<name>/, so it must be a non-empty "
                    "file name without '/' or '\\', found '" +
                        name + "'");
  // NAME_MAX of Linux file systems: a longer name could be validated but never written.
  if (name.size() > 255)
    throw SpecError("",
                    "names the output folder results/<name>/, so it must be at most 255 "
                    "bytes long (a file name's limit), found " +
                        std::to_string(name.size()));
}

}  // namespace

std::optional<char32_t> hidden_character(const std::string& name) {
  const auto* b = reinterpret_cast<const unsigned char*>(name.data());
  const std::size_t n = name.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (b[i] < 0x20 || b[i] == 0x7f) return b[i];
    if (b[i] == 0xc2 && i + 1 < n && b[i + 1] >= 0x80 && b[i + 1] <= 0x9f)
      return b[i + 1];  // C1: U+0080 to U+009F
    if (b[i] == 0xd8 && i + 1 < n && b[i + 1] == 0x9c) return 0x061c;
    if (b[i] == 0xe2 && i + 2 < n) {
      const char32_t c = 0x2000u + ((b[i + 1] & 0x3fu) << 6) + (b[i + 2] & 0x3fu);
      if (c == 0x200e || c == 0x200f || (c >= 0x202a && c <= 0x202e) ||
          (c >= 0x2066 && c <= 0x2069))
        return c;
    }
  }
  return std::nullopt;
}

std::string code_point_text(char32_t c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(c));
  return buf;
}

void VehicleSpec::describe(Archive& a) {
  a.number({.key = "mass",
            .doc = "the vehicle mass m_i, from 1e-9 to 1e9 kg",
            .unit = "kg",
            .required = true},
           mass, rule::mass());
  a.matrix({.key = "inertia",
            .doc = "the inertia J_i: its diagonal, or 3 rows of 3; symmetric positive-definite, "
                   "its eigenvalues from 1e-15 to 1e15 kg m², none above the sum of the other "
                   "two (as of any body)",
            .unit = "kg m²",
            .required = true},
           inertia, rule::inertia());
  a.number({.key = "link_length",
            .doc = "the link length l_i, from 1e-9 to 1e9 m",
            .unit = "m",
            .required = true},
           link_length, rule::length());
  a.vector({.key = "link_direction",
            .doc = "q_i(0), the unit vector from the vehicle to the load, within 1e-9 "
                   "(then normalised), or {theta: DEG, phi: DEG} for (cos θ sin φ, sin θ sin "
                   "φ, cos φ) as in the paper",
            .default_doc = "e3"},
           link_direction, rule::direction("q"));
  a.vector({.key = "link_rate",
            .doc = "ω_i(0), orthogonal to q_i(0) within 1e-9·max(1, |ω|) (then projected)",
            .unit = "rad/s"},
           link_rate);
  a.check([&] {
    const Vec3& q = link_direction;
    const double along = q.dot(link_rate);
    if (!(std::abs(along) <= unit_tolerance * std::max(1.0, link_rate.norm())))
      throw SpecError("link_rate",
                      "must be orthogonal to link_direction q = " + vector_text(q) +
                          " (a link turns about axes normal to itself), but q·ω = " + sci(along));
    link_rate = link_rate - along * q;
  });
  a.matrix({.key = "attitude",
            .doc = "R_i(0) as 3 rows, a rotation within 1e-9 (then re-orthonormalised)",
            .default_doc = "identity"},
           attitude, rule::rotation());
  a.vector({.key = "body_rate", .doc = "Ω_i(0), body frame", .unit = "rad/s"}, body_rate);
  a.vector({.key = "external_force",
            .doc = "a constant force on the vehicle, inertial frame",
            .unit = "N"},
           external_force);
  a.optional_section({.key = "rotors",
                      .doc = "four rotors with thrust limits and motor lag, mixed from f_i and "
                             "M_i (docs/model.md §8)",
                      .default_doc = "none: f_i and M_i act as commanded"},
                     has_rotors, [&](Archive& r) { rotors.describe(r); });
  a.optional_section({.key = "link",
                      .doc = "what joins the vehicle to the load: a rigid link (the paper's), "
                             "a cable that goes slack (docs/model.md §13) or an elastic cable "
                             "(§14)",
                      .default_doc = "rigid"},
                     has_link, [&](Archive& l) { link.describe(l, link_length); });
  a.vector({.key = "attachment",
            .doc = "ρ_i, where the link is attached to a rigid-body load, in its body frame "
                   "from its centre of mass (docs/model.md §15)",
            .unit = "m",
            .default_doc = "[0, 0, 0], the centre"},
           attachment, rule::place());
  a.optional_section({.key = "gains",
                      .doc = "this vehicle's own attitude gains (a team of unlike vehicles): "
                             "k_R and k_Omega, or attitude: {natural_frequency, damping}; the "
                             "keys not given come from controller.gains (docs/model.md, "
                             "\"Attitude gains sized to the vehicle\")",
                      .default_doc = "none: controller.gains"},
                     has_gains, [&](Archive& g) { gains.describe(g); });
}

void LinkSpec::describe(Archive& a, double link_length) {
  static const std::string types = [] {
    std::string doc;
    for (const LinkKind& k : link_kinds())
      doc += (doc.empty() ? "" : "; ") + std::string(k.type) + ": " + k.doc;
    return doc;
  }();
  LinkParameters& p = parameters;
  a.choice({.key = "type", .doc = types.c_str(), .default_doc = "rigid"}, p.type, link_type_names(),
           "link type");
  for (const LinkKind& k : link_kinds()) k.describe(a, p, p.type == k.type);
  a.defaults([&] { distance = link_length; });
  a.number({.key = "distance",
            .doc = "|x_i(0) - y(0)|, the link's initial span: below link_length a cable starts "
                   "slack; an elastic cable may start at any span (the vehicle at y(0) - "
                   "distance q_i(0))",
            .unit = "m",
            .default_doc = "link_length (taut)"},
           distance, Bound::positive);
  a.number({.key = "distance_rate",
            .doc = "the rate of that span at t = 0 for a cable that starts slack or an elastic "
                   "cable (> 0: lengthening)",
            .unit = "m/s",
            .default_doc = "0"},
           distance_rate);
  a.check([&] {
    if (const auto check = link_kind(p.type).check_start)
      check(distance, distance_rate, link_length);
  });
}

Mat3 shape_inertia(const PayloadShape& shape, double m) {
  if (!shape.box.isZero(0.0)) {
    const Vec3 s2 = shape.box.cwiseProduct(shape.box);
    return Vec3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()).asDiagonal() * (m / 12.0);
  }
  if (shape.triangle != 0.0) {
    // A uniform equilateral lamina of side s about its centroid: m s²/24 about each
    // in-plane axis, m s²/12 about its normal.
    const double s2 = shape.triangle * shape.triangle;
    return Vec3(s2 / 24.0, s2 / 24.0, s2 / 12.0).asDiagonal() * m;
  }
  throw SpecError("inertia",
                  shape.bar != 0.0
                      ? "is required for a bar: a thin bar's inertia about its own axis is 0, "
                        "so give the inertia of the real object"
                      : "is required for type: rigid-body without a shape (box or triangle)");
}

namespace {
// An inertia as a vehicle's, or zero: not given (a point load's, written back by the
// resolved scenario; a rigid body's then comes from its shape).
MatrixRule payload_inertia_rule() {
  MatrixRule r = rule::inertia();
  const auto check = r.check;
  r.check = [check](Mat3& J) {
    if (!J.isZero(0.0)) check(J);
  };
  return r;
}
}  // namespace

void PayloadSpec::describe(Archive& a) {
  a.choice({.key = "type",
            .doc = "point: the paper's point mass; rigid-body: a body with attitude R_0 and "
                   "inertia J_0, its links attached at vehicles[i].attachment (docs/model.md "
                   "§15)",
            .default_doc = "point"},
           type, {"point", "rigid-body"}, "payload type");
  a.number({.key = "mass",
            .doc = "the load mass m_y (m_0 of a rigid body), from 1e-9 to 1e9 kg",
            .unit = "kg",
            .required = true},
           mass, rule::mass());
  a.matrix({.key = "inertia",
            .doc = "J_0 of a rigid body about its centre of mass, body frame: its diagonal, or "
                   "3 rows of 3; symmetric positive-definite, its eigenvalues from 1e-15 to "
                   "1e15 kg m², none above the sum of the other two (as of any body)",
            .unit = "kg m²",
            .default_doc = "a uniform body of the shape (box, triangle); 0 means the same"},
           inertia, payload_inertia_rule());
  a.vector({.key = "position", .doc = "y(0) (x_0(0), the centre of mass)", .unit = "m"}, position,
           rule::place());
  a.vector({.key = "velocity", .doc = "ẏ(0)", .unit = "m/s"}, velocity);
  a.matrix({.key = "attitude",
            .doc = "R_0(0) of a rigid body as 3 rows, a rotation within 1e-9 (then "
                   "re-orthonormalised)",
            .default_doc = "identity"},
           attitude, rule::rotation());
  a.vector({.key = "body_rate", .doc = "Ω_0(0) of a rigid body, body frame", .unit = "rad/s"},
           body_rate);
  a.optional_section(
      {.key = "shape",
       .doc = "a rigid body's shape, centred at its centre of mass: {box: [a, b, c]} along the "
              "body axes, {bar: length} along body x, or {triangle: side}, an equilateral "
              "plate in the body x-y plane with a vertex on +x; drawn by the replay page, and "
              "the default inertia (uniform)",
       .default_doc = "none"},
      has_shape, [&](Archive& s) {
        // A writer gives the one that is set; a reader, the key list and the schema all
        // three (the check below takes exactly one).
        const bool all = !shape.any();
        if (all || !shape.box.isZero(0.0))
          s.vector({.key = "box", .doc = "a × b × c along body x, y, z", .unit = "m"}, shape.box);
        if (all || shape.bar != 0.0)
          s.number({.key = "bar", .doc = "a bar's length, along body x", .unit = "m"}, shape.bar,
                   Bound::positive);
        if (all || shape.triangle != 0.0)
          s.number({.key = "triangle", .doc = "an equilateral plate's side", .unit = "m"},
                   shape.triangle, Bound::positive);
        s.check([&] {
          const int given =
              !shape.box.isZero(0.0) + (shape.bar != 0.0) + (shape.triangle != 0.0);
          if (given != 1)
            throw SpecError("", "expected exactly one of box: [a, b, c], bar: length or "
                                "triangle: side, found " +
                                    std::to_string(given));
          if (!shape.box.isZero(0.0) && !(shape.box.minCoeff() > 0.0))
            throw SpecError("box", "needs three sides > 0 m, found " + vector_text(shape.box));
        });
      });
  a.vector(
      {.key = "external_force", .doc = "a constant force on the load, inertial frame", .unit = "N"},
      external_force);
  a.vector({.key = "external_moment",
            .doc = "a constant moment on a rigid-body load about its centre of mass, body frame",
            .unit = "N m"},
           external_moment);
  a.check([&] {
    if (!rigid_body()) {
      const char* key = !inertia.isZero(0.0)             ? "inertia"
                        : !attitude.isIdentity(0.0)      ? "attitude"
                        : !body_rate.isZero(0.0)         ? "body_rate"
                        : has_shape                      ? "shape"
                        : !external_moment.isZero(0.0)   ? "external_moment"
                                                         : nullptr;
      if (key)
        throw SpecError(key, "applies to a rigid-body load only (payload.type: rigid-body); a "
                             "point load has no attitude");
      return;
    }
    if (inertia.isZero(0.0)) {
      // The shape's inertia is held to the range of a given one (a box of 1e-200 m
      // would make J_0 subnormal).
      inertia = shape_inertia(shape, mass);
      try {
        rule::inertia().check(inertia);
      } catch (const SpecError& e) {
        throw SpecError("shape", "gives an inertia J_0 = diag " +
                                     vector_text(inertia.diagonal()) + " kg m² that " +
                                     e.message());
      }
    }
  });
}

void LogSpec::describe(Archive& a, double step) {
  a.number({.key = "every",
            .doc = "the time between rows of trajectory.csv, >= integrator.step; rounded to a "
                   "whole number of steps (with a warning)",
            .unit = "s",
            .default_doc = "0.01, or integrator.step if that is longer"},
           every, Bound::positive);
  a.check([&] {
    if (every < step)
      throw SpecError("every", "must be at least integrator.step = " + num(step) +
                                   " s (one row per step at most), found " + num(every));
  });
}

void Scenario::describe(Archive& a) {
  a.text({.key = "name",
          .doc = "names the output folder results/<name>/",
          .default_doc = "the file name without its extension"},
         name);
  a.check([&] {
    try {
      check_name(name);
    } catch (const SpecError& e) {
      throw SpecError("name", e.message());
    }
  });
  a.number(
      {.key = "gravity", .doc = "g, along +e3 (down), at most 1e6 m/s² in size", .unit = "m/s²"},
      gravity, rule::gravity());
  a.number({.key = "duration", .doc = "the simulated time", .unit = "s", .required = true},
           duration, Bound::positive);
  a.section({.key = "integrator", .doc = "how the equations of motion are integrated"},
            [&](Archive& s) { integrator.describe(s); });
  // The Simulator's limit on the step count, named where the file gives the duration.
  a.check([&] {
    // A step longer than the run would be cut to the duration: one step of another
    // length than the file says, not what was asked.
    // A file without integrator.step meets this through the default step, which it
    // never wrote: the message says so and gives both ways out.
    if (integrator.step > duration)
      throw SpecError("integrator.step",
                      "must be at most duration = " + number_text(duration) + " s, found " +
                          number_text(integrator.step) + " s" +
                          (integrator.step == IntegratorSpec{}.step
                               ? " (the step when integrator.step is not given)"
                               : "") +
                          "; give a shorter integrator.step or a longer duration");
    try {
      (void)step_count(duration, integrator.step);
    } catch (const std::invalid_argument& e) {
      throw SpecError("duration", e.what());
    }
  });
  // A long step with no log section logs every step rather than failing on a key the
  // user never wrote.
  a.defaults([&] { log.every = std::max(log.every, integrator.step); });
  a.section({.key = "log", .doc = "what trajectory.csv records"},
            [&](Archive& s) { log.describe(s, integrator.step); });
  a.section(
      {.key = "payload", .doc = "a map with the load's mass and initial state", .required = true},
      [&](Archive& s) { payload.describe(s); });
  SectionList list = section_list(vehicles, [](VehicleSpec& v, Archive& s) { v.describe(s); });
  list.min_size = 1;
  list.entries = "of vehicles (entries starting with '-')";
  list.entry_doc = "a map describing one vehicle";
  list.too_few = "needs at least one vehicle, found an empty list";
  a.sections({.key = "vehicles",
              .doc = "a list of vehicles, at least one, numbered from 1",
              .required = true},
             list);
  a.check([&] {
    if (payload.rigid_body()) return;
    for (std::size_t i = 0; i < vehicles.size(); ++i)
      if (!vehicles[i].attachment.isZero(0.0))
        throw SpecError("vehicles." + std::to_string(i + 1) + ".attachment",
                        "applies to a rigid-body load only (payload.type: rigid-body): a point "
                        "load's links all end at y");
  });
  TypedVariant<ReferenceSpec> reference_types(reference);
  a.typed_section({.key = "reference",
                   .doc = "the desired load trajectory y_d(t)",
                   .default_doc = "hover at payload.position"},
                  reference_types, context(), "reference type");
  TypedVariant<ControllerSpec> controller_types(controller);
  a.typed_section({.key = "controller",
                   .doc = "a map with the controller's type and settings",
                   .required = true},
                  controller_types, context(), "controller type");
  // The load's desired attitude (reference.attitude, waypoints' yaw) is the rigid-body
  // controller's alone: a point load has none, and no other law reads it.
  a.check([&] {
    const std::string key = attitude_key(reference);
    if (key.empty()) return;
    if (!payload.rigid_body())
      throw SpecError("reference." + key,
                      "sets the load's desired attitude, which a point load does not have "
                      "(payload.type: rigid-body with controller.type: rigid-body tracks it)");
    if (!std::holds_alternative<RigidBodySpec>(controller))
      throw SpecError("reference." + key,
                      "sets the load's desired attitude, which only controller.type: "
                      "rigid-body tracks; controller.type " +
                          type_name_of(controller) + " would ignore it");
  });
  // The rigid-body controller's needs (docs/model.md §16): a load with an attitude, and
  // attachments from which the links can give any force and moment.
  a.check([&] {
    if (!std::holds_alternative<RigidBodySpec>(controller)) return;
    if (!payload.rigid_body())
      throw SpecError("controller.type",
                      "rigid-body needs payload.type: rigid-body (a point load has no attitude "
                      "to control); use relative or inertial");
    std::vector<Vec3> rho;
    for (const VehicleSpec& v : vehicles) rho.push_back(v.attachment);
    check_attachments(rho);
  });
  // The disturbance observer's model is (5), links taut or slack (docs/model.md §18): the
  // pull of a link that stretches (an elastic cable, any kind whose pulls() says so)
  // would be read as a disturbance. Asked of the kind, not its name, so that a new kind
  // is judged by what it does.
  a.check([&] {
    const ControllerConfig* g = geometric_config(controller);
    if (!g || !g->has_observer) return;
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      if (!vehicles[i].has_link) continue;
      const LinkParameters& p = vehicles[i].link.parameters;
      if (link_kind(p.type).make(p, vehicles[i].link_length)->pulls())
        throw SpecError("controller.disturbance_observer",
                        "vehicle " + std::to_string(i + 1) + " hangs on a link of type " + p.type +
                            ", whose pull the observer's model (5) would read as a "
                            "disturbance (docs/model.md §18): rigid links or cables only");
    }
  });
  // Without a hold the observer's error equation ė = −K e (18.2) is integrated with the
  // plant by the classical four-stage step (rkmk4, rk4), whose stability interval on the
  // real axis ends at K h = 2.785: beyond it the estimate diverges (K = 5000 at h = 1 ms
  // overflowed at 0.012 s). Under a hold, K T < 2 is the controller's own check.
  a.check([&] {
    const ControllerConfig* g = geometric_config(controller);
    if (!g || !g->has_observer || controller_rate(controller) > 0.0) return;
    const double Kh = g->observer.bandwidth * integrator.step;
    if (!(Kh < 2.78))
      throw SpecError("controller.disturbance_observer.bandwidth",
                      "K h = " + number_text(Kh) +
                          " with integrator.step = " + number_text(integrator.step) +
                          " s: the integrator's four-stage step keeps the observer's error "
                          "(18.2) from growing only for K h < 2.78; give a bandwidth below " +
                          number_text(2.78 / integrator.step) + " rad/s or a shorter step");
  });
  // An inverted vehicle (Remark 2) is below the load, held there by its link pushing:
  // a cable cannot push, so it would fall (before, such a run diverged without a word).
  a.check([&] {
    const ControllerConfig* g = geometric_config(controller);
    if (!g) return;
    for (std::size_t i = 0; i < vehicles.size() && i < g->inverted.size(); ++i)
      if (g->inverted[i] && vehicles[i].has_link && vehicles[i].link.parameters.type != "rigid")
        throw SpecError("controller.inverted",
                        "vehicle " + std::to_string(i + 1) +
                            " is inverted (below the load, its "
                            "link in compression, Remark 2) but hangs on a " +
                            vehicles[i].link.parameters.type +
                            " link, which cannot push: give it link.type: rigid");
  });
  // vehicles[i].gains reach the controller, which sizes each vehicle's attitude gains;
  // `auto` needs the vehicle's rotors.
  a.check([&] {
    ControllerConfig* g = geometric_config(controller);
    std::size_t given = 0;
    for (const VehicleSpec& v : vehicles) given += v.has_gains;
    const auto first_given = [&] {
      std::size_t i = 0;
      while (!vehicles[i].has_gains) ++i;
      return "vehicles." + std::to_string(i + 1) + ".gains";
    };
    if (!g) {
      if (given)
        throw SpecError(first_given(), "sets attitude gains of a geometric controller "
                                       "(controller.type relative, inertial or rigid-body)");
      return;
    }
    if (g->model == AttitudeModel::simplified && (given || g->gains.has_attitude))
      throw SpecError(given ? first_given() : "controller.gains.attitude",
                      "sets attitude gains, but controller.model: simplified controls no "
                      "attitude (u_i is applied as the thrust); use model: full");
    g->vehicle_gains.clear();
    if (given)
      for (const VehicleSpec& v : vehicles)
        g->vehicle_gains.push_back(v.has_gains ? v.gains : VehicleGains{});
    // With the masses and inertias the law believes, as it sizes them: refuses `auto`
    // without rotors that hold the hover.
    (void)vehicle_attitude_gains(controller, model_parameters(*this));
  });
  a.check([&] {
    const ControllerConfig* g = geometric_config(controller);
    if (!g || g->model != AttitudeModel::simplified) return;
    for (std::size_t i = 0; i < vehicles.size(); ++i)
      if (vehicles[i].has_rotors && vehicles[i].rotors.time_constant > 0.0)
        throw SpecError("vehicles." + std::to_string(i + 1) + ".rotors.time_constant",
                        "must be 0 with controller.model: simplified, whose thrust u_i is "
                        "applied directly: there are no rotors to lag (only |u_i| is limited)");
  });
  a.optional_section({.key = "sensing",
                      .doc = "what the controller sees: the state with noise and a delay; needs "
                             "controller.rate > 0",
                      .default_doc = "none: the true state"},
                     has_sensing, [&](Archive& s) {
                       sensing.describe(s, integrator.step, controller_rate(controller));
                     });
  a.check([&] {
    if (has_sensing && !payload.rigid_body()) {
      const char* key = sensing.noise.R0 > 0.0       ? "sensing.noise.R0"
                        : sensing.noise.Omega0 > 0.0 ? "sensing.noise.Omega0"
                                                     : nullptr;
      if (key) throw SpecError(key, "applies to a rigid-body load only (payload.type: rigid-body)");
    }
  });
  // The keys of the disturbance models that have their own, once there is one.
  bool environment = false;
  for (const DisturbanceType& t : disturbance_types()) environment |= t.describe != nullptr;
  if (environment)
    a.optional_section({.key = "environment",
                        .doc = "the disturbance models: wind, drag, forces",
                        .default_doc = "none"},
                       has_environment, [&](Archive& e) {
                         for (const DisturbanceType& t : disturbance_types())
                           if (t.describe) t.describe(*this, e);
                         e.optional_section(
                             {.key = "ground",
                              .doc = "a ground plane: the load or a vehicle reaching it crashes",
                              .default_doc = "none"},
                             this->environment.has_ground,
                             [&](Archive& g) { this->environment.ground.describe(g); });
                       });
  a.optional_section({.key = "termination",
                      .doc = "when the flight is lost: bounds on the errors, the compression and "
                             "the body rates (docs/scenarios.md, \"Outcome\")",
                      .default_doc = "none: a flight is never lost, only failed"},
                     has_termination, [&](Archive& t) { termination.describe(t); });
}

SpecContext Scenario::context() const {
  SpecContext c{vehicles.size(), integrator.step, payload.position, payload.mass, {}, {}, {}};
  for (const VehicleSpec& v : vehicles) {
    c.masses.push_back(v.mass);
    c.link_lengths.push_back(v.link_length);
    c.inertias.push_back(v.inertia);
  }
  return c;
}

std::vector<Vec3> payload_points(const Scenario& s) {
  std::vector<Vec3> points;
  if (!s.payload.rigid_body()) return points;
  const PayloadShape& shape = s.payload.shape;
  if (!shape.box.isZero(0.0)) {
    const Vec3 h = 0.5 * shape.box;
    for (int k = 0; k < 8; ++k)
      points.emplace_back(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z());
  } else if (shape.bar != 0.0) {
    points.emplace_back(0.5 * shape.bar, 0.0, 0.0);
    points.emplace_back(-0.5 * shape.bar, 0.0, 0.0);
  } else if (shape.triangle != 0.0) {
    const double r = shape.triangle / std::sqrt(3.0);  // the vertices' distance from the centroid
    for (int k = 0; k < 3; ++k) {
      const double a = 2.0 * M_PI * k / 3.0;
      points.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
    }
  }
  for (const VehicleSpec& v : s.vehicles) points.push_back(v.attachment);
  return points;
}

ModelParameters model_parameters(const Scenario& s) {
  ModelParameters p;
  p.m_y = s.payload.mass;
  p.g = s.gravity;
  p.rigid_body = s.payload.rigid_body();
  if (p.rigid_body) p.J_0 = s.payload.inertia;
  p.vehicles.reserve(s.vehicles.size());
  for (const VehicleSpec& v : s.vehicles) {
    p.vehicles.push_back({v.mass, v.inertia, v.link_length, {}, {}, v.attachment});
    if (v.has_rotors) p.vehicles.back().rotors = v.rotors;
    if (v.has_link) p.vehicles.back().link = v.link.parameters;
  }
  // The controller's own states (its integral terms) are integrated with the plant.
  if (const ControllerConfig* c = geometric_config(s.controller))
    p.controller_blocks = controller_blocks(*c, s.vehicles.size());
  return p;
}

State initial_state(const Scenario& s) {
  // The rotor thrusts of lagged vehicles are set by the Simulator from the first command.
  State x(state_space(model_parameters(s)));
  x.y() = s.payload.position;
  x.y_dot() = s.payload.velocity;
  if (s.payload.rigid_body()) {
    x.R0() = s.payload.attitude;
    x.Omega0() = s.payload.body_rate;
  }
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleSpec& v = s.vehicles[i];
    x.q(i) = v.link_direction;
    x.omega(i) = v.link_rate;
    x.R(i) = v.attitude;
    x.Omega(i) = v.body_rate;
  }
  // Links whose vehicle can fly free start at their span: a cable given shorter than its
  // length starts slack, one at its length taut (the Simulator lets go those whose
  // tension is negative at t = 0); an elastic cable starts free, in the mode of its span.
  const Model model(model_parameters(s));
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    if (!model.free_flight(i)) continue;
    const VehicleSpec& v = s.vehicles[i];
    const double d = v.has_link ? v.link.distance : v.link_length;
    const double d_dot = v.has_link ? v.link.distance_rate : 0.0;
    const std::uint8_t mode = model.link(i).initial_mode(d, d_dot);
    x.set_mode(model.link_mode(i), mode);
    if (mode == held_mode) continue;  // taut: the block is unused
    // Free: r = d q, ṙ = ḋ q + d ω × q; the direction is held in (q, 0).
    double* c = x.data() + model.link_x(i);
    const Vec3 q = v.link_direction, w = v.link_rate;
    Eigen::Map<Vec3>{c} = d * q;
    Eigen::Map<Vec3>{c + 3} = d_dot * q + d * w.cross(q);
    x.omega(i).setZero();
  }
  start_controller_states(s.controller, model, x);  // the observer's p̂ (§18)
  return x;
}

std::size_t log_stride(const Scenario& s, std::string* warning) {
  const double ratio = s.log.every / s.integrator.step;
  const double stride = std::max(1.0, std::round(ratio));
  if (warning) {
    warning->clear();
    if (std::abs(ratio - stride) > 1e-9 * ratio) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "log.every = %g s is not a multiple of integrator.step = %g s; logging every "
                    "%.0f steps, i.e. every %g s",
                    s.log.every, s.integrator.step, stride, stride * s.integrator.step);
      *warning = buf;
    }
  }
  // A stride beyond any run's steps (at most 1e12) logs its first and last rows only;
  // capped so that the conversion is defined for any log.every.
  return static_cast<std::size_t>(std::min(stride, 1e15));
}

}  // namespace multilift

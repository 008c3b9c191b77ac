// The `reference:` and `controller:` sections: the desired load trajectory, and the
// open-loop inputs or the settings of the paper's geometric controllers (Section III).
#include "scenario_controller.hpp"

#include <cmath>
#include <stdexcept>

#include "multilift/control/controller_config.hpp"

namespace multilift::detail {

namespace {

// The thresholds of validate() (controller_config.cpp), checked here first so that a
// violation names the list entry at fault.
constexpr double normal_tolerance = 1e-6;  // (11): |r_id·e3| below this counts as 0
constexpr double plane_tolerance = 1e-9;   // (10): |r_1d·e2| and |Σr_id/|Σr_id| - e3|

const std::vector<TypeKeys>& reference_types() {
  static const std::vector<TypeKeys> types = {
      {"hover", {"type", "point"}},
      {"paper", {"type"}},
      {"sinusoids", {"type", "offset", "velocity", "x", "y", "z"}}};
  return types;
}

const std::vector<TypeKeys>& controller_types() {
  static const std::vector<TypeKeys> types = {
      {"open-loop", {"type", "thrust", "moment"}},
      {"relative",
       {"type", "model", "feedforward", "rate", "gains", "formation", "heading", "inverted", "b1",
        "b1_rate"}},
      {"inertial",
       {"type", "model", "feedforward", "rate", "gains", "formation", "formation_rate", "inverted",
        "b1", "b1_rate"}}};
  return types;
}

std::vector<std::string> type_names(const std::vector<TypeKeys>& types) {
  std::vector<std::string> names;
  for (const TypeKeys& t : types) names.push_back(t.type);
  return names;
}

// ---- reference ---------------------------------------------------------------------

SinusoidTerm read_term(const Reader& r, const YAML::Node& n, const std::string& key) {
  r.check_map(n, key, {"amplitude", "angular_frequency", "phase"},
              "a map {amplitude: M, angular_frequency: RAD_PER_S, phase: RAD}");
  SinusoidTerm t;
  t.amplitude = r.number(r.require(n, key, "amplitude", "a in m"), child_path(key, "amplitude"));
  t.angular_frequency = r.non_negative(r.require(n, key, "angular_frequency", "ω in rad/s, >= 0"),
                                       child_path(key, "angular_frequency"), "rad/s");
  t.phase = r.number(r.require(n, key, "phase", "φ in rad"), child_path(key, "phase"));
  return t;
}

std::vector<SinusoidTerm> read_terms(const Reader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence())
    r.fail(n, key,
           "expected a list (possibly empty) of terms {amplitude, angular_frequency, phase}, "
           "found " +
               describe(n));
  std::vector<SinusoidTerm> terms;
  for (std::size_t k = 0; k < n.size(); ++k)
    terms.push_back(read_term(r, n[k], entry_path(key, k)));
  return terms;
}

// ---- controller: open loop -----------------------------------------------------------

void read_open_loop(const Reader& r, const YAML::Node& n, Scenario& s) {
  const std::size_t count = s.vehicles.size();
  OpenLoopSpec& ol = s.controller.open_loop;
  const YAML::Node f = r.require(n, "controller", "thrust", "f_i in N, one per vehicle");
  r.check_per_vehicle(f, "controller.thrust", count, "thrusts f_i in N");
  for (std::size_t i = 0; i < count; ++i)
    ol.thrust.push_back(r.number(f[i], entry_path("controller.thrust", i)));

  ol.moment.assign(count, Vec3::Zero());
  if (const YAML::Node m = Reader::get(n, "moment"); m.IsDefined()) {
    r.check_per_vehicle(m, "controller.moment", count, "moments [x, y, z] in N m");
    for (std::size_t i = 0; i < count; ++i)
      ol.moment[i] = r.vec3(m[i], entry_path("controller.moment", i), "[x, y, z] in N m");
  }
}

// ---- controller: geometric -----------------------------------------------------------

Gains read_gains(const Reader& r, const YAML::Node& n) {
  Gains g;
  const std::pair<const char*, double Gains::*> fields[] = {
      {"k_y", &Gains::k_y},         {"k_ydot", &Gains::k_ydot}, {"k_q", &Gains::k_q},
      {"k_omega", &Gains::k_omega}, {"k_R", &Gains::k_R},       {"k_Omega", &Gains::k_Omega},
      {"epsilon", &Gains::epsilon}};
  std::vector<std::string> names;
  for (const auto& [name, field] : fields) names.emplace_back(name);
  r.check_map(n, "controller.gains", names, "a map of gains");
  for (const auto& [name, field] : fields) {
    const YAML::Node v = Reader::get(n, name);
    if (!v.IsDefined()) continue;
    const std::string key = child_path("controller.gains", name);
    g.*field = r.number(v, key);
    if (!(g.*field > 0.0)) r.fail(v, key, "a gain must be positive, found " + v.Scalar());
  }
  return g;
}

// A sampled controller holds its output for a whole number of integrator steps.
double read_rate(const Reader& r, const YAML::Node& n, double step) {
  const double rate = r.non_negative(n, "controller.rate", "Hz; 0: at every integrator stage");
  if (rate == 0.0) return rate;
  const double period = 1.0 / rate;
  const double steps = period / step;
  const double whole = std::round(steps);
  if (whole < 1.0 || std::abs(steps - whole) > 1e-9 * steps)
    r.fail(n, "controller.rate",
           "the control period 1/rate = " + num(period) +
               " s must be a whole multiple of integrator.step = " + num(step) +
               " s (the output is held between steps), but it is " + num(steps) + " steps");
  return rate;
}

// r_id (relative) or q_id(0) (inertial), one per vehicle.
std::vector<Vec3> read_formation(const Reader& r, const YAML::Node& n, std::size_t count,
                                 const std::string& symbol) {
  const std::string key = "controller.formation";
  r.check_per_vehicle(n, key, count,
                      "unit vectors " + symbol + " or {theta: DEG, phi: DEG} (see link_direction)");
  std::vector<Vec3> v;
  for (std::size_t i = 0; i < count; ++i)
    v.push_back(r.direction(n[i], entry_path(key, i), symbol, "(a unit vector)"));
  return v;
}

// (10) and (11), naming the entry at fault where there is one.
void check_relative_formation(const Reader& r, const YAML::Node& n, const std::vector<Vec3>& r_d) {
  const std::string key = "controller.formation";
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < r_d.size(); ++i) {
    const double down = r_d[i].dot(e3);
    if (!(std::abs(down) >= normal_tolerance))
      r.fail(n[i], entry_path(key, i),
             "violates (11): r_id·e3 must not be 0 (a link normal to the formation axis "
             "carries none of the load), found r_id·e3 = " +
                 sci(down) + " for " + vec_text(r_d[i]));
    sum += r_d[i];
  }
  const double side = r_d[0].dot(e2);
  if (!(std::abs(side) <= plane_tolerance))
    r.fail(n[0], entry_path(key, 0),
           "violates (10): r_1d·e2 must be 0 (link 1 lies in the plane of e1 and e3 of the "
           "formation frame), found r_1d·e2 = " +
               num(side) + " for " + vec_text(r_d[0]));
  if (!(sum.norm() >= 1e-9) || !((sum.normalized() - e3).norm() <= plane_tolerance))
    r.fail(n, key,
           "violates (10): Σ r_id must point along +e3 (down), but Σ r_id = " + vec_text(sum));
}

std::vector<bool> read_inverted(const Reader& r, const YAML::Node& n, std::size_t count) {
  const std::string key = "controller.inverted";
  std::vector<bool> flags(count, false);
  if (!n.IsDefined()) return flags;
  r.check_per_vehicle(n, key, count, "true or false (vehicle below the load)");
  for (std::size_t i = 0; i < count; ++i) flags[i] = r.boolean(n[i], entry_path(key, i));
  return flags;
}

// One b_1i(0) for all vehicles, or a list with one per vehicle.
std::vector<Vec3> read_b1(const Reader& r, const YAML::Node& n, std::size_t count) {
  const std::string key = "controller.b1";
  if (!n.IsDefined()) return std::vector<Vec3>(count, e1);
  const std::string what = "(the desired first body axis b_1i)";
  if (!n.IsSequence())
    r.fail(n, key,
           "expected a unit vector [x, y, z] for all vehicles, or a list of them, one per "
           "vehicle, found " +
               describe(n));
  if (n.size() > 0 && !n[0].IsSequence())
    return std::vector<Vec3>(count, r.unit_vec3(n, key, "b_1", what));
  r.check_per_vehicle(n, key, count, "unit vectors b_1i [x, y, z]");
  std::vector<Vec3> b1;
  for (std::size_t i = 0; i < count; ++i)
    b1.push_back(r.unit_vec3(n[i], entry_path(key, i), "b_1", what));
  return b1;
}

// The node a `controller.…` key names, or its deepest existing ancestor.
YAML::Node node_at(const YAML::Node& controller, const std::string& key) {
  YAML::Node cur = controller;
  std::size_t start = key.find('.');
  while (start != std::string::npos) {
    const std::size_t dot = key.find('.', start + 1);
    const std::string part =
        key.substr(start + 1, dot == std::string::npos ? dot : dot - start - 1);
    YAML::Node next;
    if (cur.IsSequence() && part.find_first_not_of("0123456789") == std::string::npos) {
      const std::size_t k = std::stoul(part);
      if (k < 1 || k > cur.size()) break;
      next = cur[k - 1];
    } else if (cur.IsMap()) {
      next = Reader::get(cur, part);
    }
    if (!next.IsDefined()) break;
    cur.reset(next);
    start = dot;
  }
  return cur;
}

// The key a message of validate() is about.
std::string key_for(const std::string& message) {
  const auto has = [&](const char* s) { return message.find(s) != std::string::npos; };
  std::string key = "controller.formation";
  if (message.rfind("gain ", 0) == 0) {
    const std::size_t end = message.find(' ', 5);
    return "controller.gains." + message.substr(5, end - 5);
  }
  if (has("at least 3 vehicles")) return "controller.type";
  if (has("heading")) return "controller.heading";
  if (has("inverted")) key = "controller.inverted";
  if (has("b1")) key = "controller.b1";
  if (has("rotation rates")) return "controller";
  // "... of vehicle K ...": that entry of the list.
  if (const std::size_t at = message.find("vehicle "); at != std::string::npos) {
    const std::size_t digits = at + 8;
    const std::size_t end = message.find_first_not_of("0123456789", digits);
    if (end != digits) key += "." + message.substr(digits, end - digits);
  }
  return key;
}

// validate() has the last word; its complaints become ScenarioErrors at the key concerned.
void check_config(const Reader& r, const YAML::Node& n, const ControllerConfig& c,
                  std::size_t count) {
  try {
    validate(c, count);
  } catch (const std::invalid_argument& e) {
    const std::string key = key_for(e.what());
    r.fail(node_at(n, key), key, e.what());
  }
}

void read_geometric(const Reader& r, const YAML::Node& n, Scenario& s) {
  const std::size_t count = s.vehicles.size();
  const bool relative = s.controller.type == "relative";
  ControllerConfig& c = s.controller.geometric;
  c = ControllerConfig{};
  c.formation = relative ? Formation::relative : Formation::inertial;
  if (!relative && count < 3)
    r.fail(Reader::get(n, "type"), "controller.type",
           "the inertial formation needs at least 3 vehicles, so that three independent "
           "links can produce any force (Section III-A); there are " +
               count_text(count, "vehicle"));

  if (const YAML::Node m = Reader::get(n, "model"); m.IsDefined())
    c.model = r.choice(m, "controller.model", {"full", "simplified"}, "attitude model") == "full"
                  ? AttitudeModel::full
                  : AttitudeModel::simplified;
  if (const YAML::Node f = Reader::get(n, "feedforward"); f.IsDefined())
    c.feedforward =
        r.choice(f, "controller.feedforward", {"exact", "none"}, "feedforward") == "exact"
            ? Feedforward::exact
            : Feedforward::none;
  if (const YAML::Node h = Reader::get(n, "rate"); h.IsDefined())
    s.controller.rate = read_rate(r, h, s.integrator.step);
  if (const YAML::Node g = Reader::get(n, "gains"); g.IsDefined()) c.gains = read_gains(r, g);

  if (relative) {
    const YAML::Node f =
        count == 1 ? Reader::get(n, "formation")
                   : r.require(n, "controller", "formation",
                               "r_id, one unit vector per vehicle; required for 2 or more "
                               "vehicles");
    if (f.IsDefined()) {
      c.r_d = read_formation(r, f, count, "r_id");
      check_relative_formation(r, f, c.r_d);
    } else {
      c.r_d = {e3};  // one vehicle straight above the load
    }
    c.s_d = e1;
    if (const YAML::Node h = Reader::get(n, "heading"); h.IsDefined())
      c.s_d = r.unit_vec3(h, "controller.heading", "s_d", "(the heading s_d, a unit vector)");
  } else {
    const YAML::Node q = r.require(n, "controller", "formation",
                                   "q_id(0), one unit vector per vehicle, at least three "
                                   "linearly independent");
    c.q_d = read_formation(r, q, count, "q_id");
    if (const YAML::Node w = Reader::get(n, "formation_rate"); w.IsDefined())
      c.q_d_rate = r.number(w, "controller.formation_rate");
  }
  c.inverted = read_inverted(r, Reader::get(n, "inverted"), count);
  c.b1 = read_b1(r, Reader::get(n, "b1"), count);
  if (const YAML::Node w = Reader::get(n, "b1_rate"); w.IsDefined())
    c.b1_rate = r.number(w, "controller.b1_rate");
  check_config(r, n, c, count);
}

}  // namespace

void read_reference(const Reader& r, const YAML::Node& root, Scenario& s) {
  ReferenceSpec& ref = s.reference;
  ref = ReferenceSpec{};
  ref.point = s.payload.position;
  const YAML::Node n = Reader::get(root, "reference");
  if (!n.IsDefined()) return;
  const std::vector<std::string> names = type_names(reference_types());
  if (!n.IsMap())
    r.fail(n, "reference",
           "expected a map with a 'type' key (" + join_names(names) + "), found " + describe(n));
  if (const YAML::Node t = Reader::get(n, "type"); t.IsDefined())
    ref.type = r.choice(t, "reference.type", names, "reference type");
  r.check_typed_map(n, "reference", "reference", ref.type, reference_types());

  if (ref.type == "hover") {
    if (const YAML::Node p = Reader::get(n, "point"); p.IsDefined())
      ref.point = r.vec3(p, "reference.point", "[x, y, z] in m");
    return;
  }
  ref.point = Vec3::Zero();
  if (ref.type != "sinusoids") return;
  if (const YAML::Node v = Reader::get(n, "offset"); v.IsDefined())
    ref.offset = r.vec3(v, "reference.offset", "[x, y, z] in m");
  if (const YAML::Node v = Reader::get(n, "velocity"); v.IsDefined())
    ref.velocity = r.vec3(v, "reference.velocity", "[x, y, z] in m/s");
  const char* const axes[] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a)
    if (const YAML::Node t = Reader::get(n, axes[a]); t.IsDefined())
      ref.terms[a] = read_terms(r, t, child_path("reference", axes[a]));
}

void read_controller(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node n =
      r.require(root, "", "controller", "a map with the controller's type and settings");
  const std::vector<std::string> names = type_names(controller_types());
  if (!n.IsMap())
    r.fail(n, "controller",
           "expected a map with a 'type' key (" + join_names(names) + "), found " + describe(n));
  const YAML::Node t = r.require(n, "controller", "type", "one of: " + join_names(names));
  s.controller.type = r.choice(t, "controller.type", names, "controller type");
  r.check_typed_map(n, "controller", "controller", s.controller.type, controller_types());
  if (s.controller.type == "open-loop")
    read_open_loop(r, n, s);
  else
    read_geometric(r, n, s);
}

}  // namespace multilift::detail

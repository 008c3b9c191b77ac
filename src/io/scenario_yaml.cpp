// Scenario files. Every key, its default and its check:
//
//   name: free-fall-check        # default: the file name without extension; used as the
//                                #   output folder name, so no '/' and not "." or ".."
//   gravity: 9.81                # g [m/s²] along +e3 (down), finite; default 9.81
//   duration: 2.0                # [s], required, > 0
//   integrator:
//     method: rkmk4              # one of integrator_names(); default rkmk4
//     step: 1.0e-3               # h [s], > 0; default 1e-3
//   log:
//     every: 0.01                # [s] between rows of trajectory.csv, >= step; default
//                                #   0.01, or the step if that is longer
//   payload:
//     mass: 0.4                  # m_y [kg], required, > 0
//     position: [1, 0, 0]        # y(0) [m], default 0
//     velocity: [0, 0, 0]        # ẏ(0) [m/s], default 0
//     external_force: [0, 0, 0]  # constant, inertial frame [N], default 0
//   vehicles:                    # list of n >= 1 quadrotors, numbered from 1
//     - mass: 0.755              # m_i [kg], required, > 0
//       inertia: [0.0820, 0.0845, 0.1377]  # J_i [kg m²], required: 3 numbers (diagonal)
//                                #   or 3 rows of 3; symmetric positive-definite
//       link_length: 0.6         # l_i [m], required, > 0
//       link_direction: [0.6, 0, 0.8]      # q_i(0), unit within 1e-9, then normalised;
//                                #   or {theta: DEG, phi: DEG} for
//                                #   (cos θ sin φ, sin θ sin φ, cos φ); default e3
//       link_rate: [0, 0, 0]     # ω_i(0) [rad/s], orthogonal to q_i(0) within
//                                #   1e-9·max(1, |ω|), then projected; default 0
//       attitude: [[1,0,0],[0,1,0],[0,0,1]]  # R_i(0) rows, a rotation within 1e-9
//                                #   (‖RᵀR − I‖_F, det > 0), then re-orthonormalised; default I
//       body_rate: [0, 0, 0]     # Ω_i(0) [rad/s], body frame, default 0
//       external_force: [0, 0, 0]  # constant, inertial frame [N], default 0
//   controller:                  # required
//     type: open-loop            # required; the only type so far
//     thrust: [7.4]              # f_i [N], required, one per vehicle
//     moment: [[0, 0, 0]]        # M_i [N m], body frame, one per vehicle; default 0
#include "multilift/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "did_you_mean.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/integrate/integrator.hpp"
#include "overrides.hpp"

namespace multilift {

namespace {

using detail::closest_match;
using detail::join_names;
using detail::SetPaths;

constexpr double unit_tolerance = 1e-9;
constexpr double symmetry_tolerance = 1e-12;

std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string entry_path(const std::string& path, std::size_t index0) {
  return path + "." + std::to_string(index0 + 1);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", v);
  return buf;
}

std::string vec_text(const Vec3& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

// How a value looks to the user, for "expected X, found Y".
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      if (n.Tag() == "!") return "the quoted string \"" + n.Scalar() + "\"";
      return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(n.size()) + (n.size() == 1 ? " entry" : " entries");
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

class Reader {
 public:
  Reader(std::string file, const SetPaths& origins) : file_(std::move(file)), origins_(origins) {}

  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& key,
                         std::string message) const {
    int line = mark.line >= 0 ? mark.line + 1 : 0;
    if (origins_.covers(key)) {
      line = 0;
      message += " (from --set)";
    }
    throw ScenarioError(file_, line, key, std::move(message));
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, std::string message) const {
    // yaml-cpp places an empty value ("gravity:") at the next token, often lines later;
    // its key is where the user looks.
    if (n.IsNull()) {
      const auto at = key_marks_.find(key);
      if (at != key_marks_.end()) fail(at->second, key, std::move(message));
    }
    fail(n.Mark(), key, std::move(message));
  }

  // Rejects a non-map, duplicate keys and unknown keys (suggesting the closest known).
  void check_map(const YAML::Node& map, const std::string& path,
                 const std::vector<std::string>& known, const std::string& what) const {
    if (!map.IsMap())
      fail(map, path,
           "expected " + what + " (keys: " + join_names(known) + "), found " + describe(map));
    std::vector<std::string> seen;
    for (const auto& entry : map) {
      const YAML::Node k = entry.first;
      if (!k.IsScalar()) fail(k, path, "keys must be plain names, found " + describe(k));
      const std::string name = k.Scalar();
      const std::string key = child_path(path, name);
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        std::string msg = "unknown key '" + name + "'";
        const std::string guess = closest_match(name, known);
        if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
        msg += " (known keys here: " + join_names(known) + ")";
        fail(k, key, msg);
      }
      if (std::find(seen.begin(), seen.end(), name) != seen.end())
        fail(k, key, "key '" + name + "' appears twice");
      seen.push_back(name);
      key_marks_.emplace(key, k.Mark());
    }
  }

  // The value of `key` in `map`, or an undefined node if absent (never null: an entry
  // written without a value is returned, so that "found nothing" can be reported).
  static YAML::Node get(const YAML::Node& map, const std::string& key) { return map[key]; }

  YAML::Node require(const YAML::Node& map, const std::string& path, const std::string& key,
                     const std::string& what) const {
    YAML::Node n = get(map, key);
    if (!n.IsDefined())
      fail(map, child_path(path, key), "missing required key '" + key + "' (" + what + ")");
    return n;
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(n, key, "expected a number, found " + describe(n));
    const std::string& s = n.Scalar();
    std::string_view v = s;
    if (!v.empty() && v.front() == '+') v.remove_prefix(1);
    static const char* const yaml_special[] = {".inf",  ".Inf", ".INF", "-.inf", "-.Inf",
                                               "-.INF", ".nan", ".NaN", ".NAN"};
    for (const char* sp : yaml_special)
      if (v == sp) fail(n, key, "expected a finite number, found " + s);
    double x = 0.0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (v.empty() || ptr != v.data() + v.size() || ec == std::errc::invalid_argument)
      fail(n, key, "expected a number, found " + describe(n));
    if (ec == std::errc::result_out_of_range || !std::isfinite(x))
      fail(n, key, "expected a finite number, found " + s);
    return x;
  }

  double positive(const YAML::Node& n, const std::string& key, const std::string& unit) const {
    const double x = number(n, key);
    if (!(x > 0.0)) fail(n, key, "must be positive [" + unit + "], found " + n.Scalar());
    return x;
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a name, found " + describe(n));
    return n.Scalar();
  }

  void check_list(const YAML::Node& n, const std::string& key, std::size_t size,
                  const std::string& what) const {
    if (!n.IsSequence() || n.size() != size)
      fail(n, key, "expected " + what + ", found " + describe(n));
  }

  Vec3 vec3(const YAML::Node& n, const std::string& key, const std::string& what) const {
    check_list(n, key, 3, "a list of 3 numbers " + what);
    Vec3 v;
    for (std::size_t k = 0; k < 3; ++k) v[k] = number(n[k], entry_path(key, k));
    return v;
  }

  Mat3 rows3x3(const YAML::Node& n, const std::string& key) const {
    const std::string what = "3 rows of 3 numbers, such as [[1, 0, 0], [0, 1, 0], [0, 0, 1]]";
    check_list(n, key, 3, what);
    Mat3 M;
    for (std::size_t r = 0; r < 3; ++r) {
      const YAML::Node row = n[r];
      const std::string row_key = entry_path(key, r);
      check_list(row, row_key, 3, "a row of 3 numbers");
      for (std::size_t c = 0; c < 3; ++c) M(r, c) = number(row[c], entry_path(row_key, c));
    }
    return M;
  }

 private:
  std::string file_;
  const SetPaths& origins_;
  mutable std::map<std::string, YAML::Mark> key_marks_;  // filled by check_map
};

void read_name(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node n = Reader::get(root, "name");
  if (!n.IsDefined()) return;
  const std::string name = r.text(n, "name");
  if (name.empty() || name == "." || name == ".." ||
      name.find_first_of("/\\") != std::string::npos ||
      std::any_of(name.begin(), name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
    r.fail(n, "name",
           "names the output folder results/<name>/, so it must be a non-empty file name "
           "without '/' or '\\', found '" +
               name + "'");
  s.name = name;
}

void read_integrator(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node n = Reader::get(root, "integrator");
  if (!n.IsDefined()) return;
  r.check_map(n, "integrator", {"method", "step"}, "a map");
  if (const YAML::Node m = Reader::get(n, "method"); m.IsDefined()) {
    const std::string method = r.text(m, "integrator.method");
    const std::vector<std::string>& names = integrator_names();
    if (std::find(names.begin(), names.end(), method) == names.end()) {
      std::string msg = "unknown method '" + method + "'";
      const std::string guess = closest_match(method, names);
      if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
      r.fail(m, "integrator.method", msg + " (known methods: " + join_names(names) + ")");
    }
    s.integrator.method = method;
  }
  if (const YAML::Node h = Reader::get(n, "step"); h.IsDefined())
    s.integrator.step = r.positive(h, "integrator.step", "s");
}

void read_log(const Reader& r, const YAML::Node& root, Scenario& s) {
  // A long step with no log section logs every step rather than failing on a key the
  // user never wrote.
  s.log.every = std::max(s.log.every, s.integrator.step);
  const YAML::Node n = Reader::get(root, "log");
  if (!n.IsDefined()) return;
  r.check_map(n, "log", {"every"}, "a map");
  const YAML::Node every = Reader::get(n, "every");
  if (!every.IsDefined()) return;
  s.log.every = r.positive(every, "log.every", "s");
  if (s.log.every < s.integrator.step)
    r.fail(every, "log.every",
           "must be at least integrator.step = " + num(s.integrator.step) +
               " s (one row per step at most), found " + every.Scalar());
}

void read_payload(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node n =
      r.require(root, "", "payload", "a map with the load's mass and initial state");
  r.check_map(n, "payload", {"mass", "position", "velocity", "external_force"}, "a map");
  PayloadSpec& p = s.payload;
  p.mass =
      r.positive(r.require(n, "payload", "mass", "the load mass m_y in kg"), "payload.mass", "kg");
  if (const YAML::Node v = Reader::get(n, "position"); v.IsDefined())
    p.position = r.vec3(v, "payload.position", "[x, y, z] in m");
  if (const YAML::Node v = Reader::get(n, "velocity"); v.IsDefined())
    p.velocity = r.vec3(v, "payload.velocity", "[x, y, z] in m/s");
  if (const YAML::Node v = Reader::get(n, "external_force"); v.IsDefined())
    p.external_force = r.vec3(v, "payload.external_force", "[x, y, z] in N");
}

Mat3 read_inertia(const Reader& r, const YAML::Node& n, const std::string& key) {
  Mat3 J;
  if (n.IsSequence() && n.size() == 3 && !n[0].IsSequence()) {
    J = Vec3(r.number(n[0], entry_path(key, 0)), r.number(n[1], entry_path(key, 1)),
             r.number(n[2], entry_path(key, 2)))
            .asDiagonal();
  } else if (n.IsSequence() && n.size() == 3) {
    J = r.rows3x3(n, key);
  } else {
    r.fail(
        n, key,
        "expected 3 numbers (the diagonal, in kg m²) or 3 rows of 3 numbers, found " + describe(n));
  }
  const double scale = J.cwiseAbs().maxCoeff();
  const double asym = (J - J.transpose()).cwiseAbs().maxCoeff();
  if (asym > symmetry_tolerance * scale) {
    int ri = 0, ci = 0;
    (J - J.transpose()).cwiseAbs().maxCoeff(&ri, &ci);
    r.fail(n, key,
           "must be symmetric, but entry (" + std::to_string(ri + 1) + "," +
               std::to_string(ci + 1) + ") = " + num(J(ri, ci)) + " differs from (" +
               std::to_string(ci + 1) + "," + std::to_string(ri + 1) + ") = " + num(J(ci, ri)));
  }
  J = 0.5 * (J + J.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(J, Eigen::EigenvaluesOnly);
  const double lambda_min = eig.eigenvalues()(0);
  if (!(lambda_min > 0.0))
    r.fail(n, key,
           "must be positive-definite, but its smallest eigenvalue is " + num(lambda_min) +
               " kg m² (eigenvalues " + vec_text(eig.eigenvalues()) + ")");
  return J;
}

Vec3 read_link_direction(const Reader& r, const YAML::Node& n, const std::string& key) {
  Vec3 q;
  if (n.IsMap()) {
    // Spherical angles as in the paper's Section IV (its ψ is φ): φ from e3 (down).
    r.check_map(n, key, {"theta", "phi"}, "a map {theta: DEG, phi: DEG}");
    const double theta =
        r.number(r.require(n, key, "theta", "azimuth θ in degrees"), child_path(key, "theta")) *
        std::numbers::pi / 180.0;
    const double phi =
        r.number(r.require(n, key, "phi", "angle φ from e3 in degrees"), child_path(key, "phi")) *
        std::numbers::pi / 180.0;
    return Vec3(std::cos(theta) * std::sin(phi), std::sin(theta) * std::sin(phi), std::cos(phi));
  }
  if (!n.IsSequence())
    r.fail(
        n, key,
        "expected a unit vector [x, y, z] or a map {theta: DEG, phi: DEG}, found " + describe(n));
  q = r.vec3(n, key, "(a unit vector from the vehicle to the load)");
  const double deviation = q.norm() - 1.0;
  if (!(std::abs(deviation) <= unit_tolerance))
    r.fail(n, key,
           "must be a unit vector (within 1e-9), but |q| - 1 = " + sci(deviation) + " for " +
               vec_text(q));
  return q.normalized();
}

Mat3 read_attitude(const Reader& r, const YAML::Node& n, const std::string& key) {
  const Mat3 R = r.rows3x3(n, key);
  const double orth = orthogonality_error(R);
  if (!(orth <= unit_tolerance))
    r.fail(
        n, key,
        "must be a rotation matrix, but its rows are not orthonormal: ||RᵀR - I|| = " + sci(orth));
  if (!(R.determinant() > 0.0))
    r.fail(n, key,
           "must be a rotation matrix, but det R = " + num(R.determinant()) +
               " (a reflection, not a rotation)");
  return reorthonormalize(R);
}

VehicleSpec read_vehicle(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.check_map(n, path,
              {"mass", "inertia", "link_length", "link_direction", "link_rate", "attitude",
               "body_rate", "external_force"},
              "a map describing one vehicle");
  VehicleSpec v;
  v.mass = r.positive(r.require(n, path, "mass", "the vehicle mass m_i in kg"),
                      child_path(path, "mass"), "kg");
  v.inertia = read_inertia(r, r.require(n, path, "inertia", "the inertia J_i in kg m²"),
                           child_path(path, "inertia"));
  v.link_length = r.positive(r.require(n, path, "link_length", "the link length l_i in m"),
                             child_path(path, "link_length"), "m");
  if (const YAML::Node q = Reader::get(n, "link_direction"); q.IsDefined())
    v.link_direction = read_link_direction(r, q, child_path(path, "link_direction"));
  if (const YAML::Node w = Reader::get(n, "link_rate"); w.IsDefined()) {
    const std::string key = child_path(path, "link_rate");
    const Vec3 omega = r.vec3(w, key, "in rad/s");
    const Vec3& q = v.link_direction;
    const double along = q.dot(omega);
    if (!(std::abs(along) <= unit_tolerance * std::max(1.0, omega.norm())))
      r.fail(w, key,
             "must be orthogonal to link_direction q = " + vec_text(q) +
                 " (a link turns about axes normal to itself), but q·ω = " + sci(along));
    v.link_rate = omega - along * q;
  }
  if (const YAML::Node a = Reader::get(n, "attitude"); a.IsDefined())
    v.attitude = read_attitude(r, a, child_path(path, "attitude"));
  if (const YAML::Node w = Reader::get(n, "body_rate"); w.IsDefined())
    v.body_rate = r.vec3(w, child_path(path, "body_rate"), "in rad/s, body frame");
  if (const YAML::Node f = Reader::get(n, "external_force"); f.IsDefined())
    v.external_force = r.vec3(f, child_path(path, "external_force"), "in N, inertial frame");
  return v;
}

void read_vehicles(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node n = r.require(root, "", "vehicles", "a list of vehicles, at least one");
  if (!n.IsSequence())
    r.fail(n, "vehicles",
           "expected a list of vehicles (entries starting with '-'), found " + describe(n));
  if (n.size() == 0) r.fail(n, "vehicles", "needs at least one vehicle, found an empty list");
  for (std::size_t i = 0; i < n.size(); ++i)
    s.vehicles.push_back(read_vehicle(r, n[i], entry_path("vehicles", i)));
}

void read_controller(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node n =
      r.require(root, "", "controller", "a map with the controller's type and settings");
  if (!n.IsMap()) r.fail(n, "controller", "expected a map with a 'type' key, found " + describe(n));
  const YAML::Node t = r.require(n, "controller", "type", "one of: open-loop");
  const std::string type = r.text(t, "controller.type");
  const std::vector<std::string> types = {"open-loop"};
  if (std::find(types.begin(), types.end(), type) == types.end()) {
    std::string msg = "unknown controller type '" + type + "'";
    const std::string guess = closest_match(type, types);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    r.fail(t, "controller.type", msg + " (known types: " + join_names(types) + ")");
  }
  s.controller.type = type;
  r.check_map(n, "controller", {"type", "thrust", "moment"}, "a map");

  const std::size_t count = s.vehicles.size();
  const std::string count_text = std::to_string(count) + (count == 1 ? " vehicle" : " vehicles");
  OpenLoopSpec& ol = s.controller.open_loop;
  const YAML::Node f = r.require(n, "controller", "thrust", "f_i in N, one per vehicle");
  if (!f.IsSequence())
    r.fail(f, "controller.thrust",
           "expected a list of thrusts f_i in N, one per vehicle, found " + describe(f));
  if (f.size() != count)
    r.fail(f, "controller.thrust",
           "needs one thrust per vehicle: there are " + count_text + ", found " + describe(f));
  for (std::size_t i = 0; i < count; ++i)
    ol.thrust.push_back(r.number(f[i], entry_path("controller.thrust", i)));

  ol.moment.assign(count, Vec3::Zero());
  if (const YAML::Node m = Reader::get(n, "moment"); m.IsDefined()) {
    if (!m.IsSequence())
      r.fail(m, "controller.moment",
             "expected a list of moments [x, y, z] in N m, one per vehicle, found " + describe(m));
    if (m.size() != count)
      r.fail(m, "controller.moment",
             "needs one moment per vehicle: there are " + count_text + ", found " + describe(m));
    for (std::size_t i = 0; i < count; ++i)
      ol.moment[i] = r.vec3(m[i], entry_path("controller.moment", i), "[x, y, z] in N m");
  }
}

Scenario read_scenario(const Reader& r, const YAML::Node& root, const std::string& source) {
  if (!root.IsDefined() || root.IsNull())
    throw ScenarioError(source, 0, "", "the scenario is empty");
  r.check_map(
      root, "",
      {"name", "gravity", "duration", "integrator", "log", "payload", "vehicles", "controller"},
      "a map of scenario keys");
  Scenario s;
  s.source = source;
  s.name = std::filesystem::path(source).stem().string();
  if (s.name.empty()) s.name = "scenario";
  read_name(r, root, s);
  if (const YAML::Node g = Reader::get(root, "gravity"); g.IsDefined())
    s.gravity = r.number(g, "gravity");
  s.duration =
      r.positive(r.require(root, "", "duration", "the simulated time in s"), "duration", "s");
  read_integrator(r, root, s);
  read_log(r, root, s);
  read_payload(r, root, s);
  read_vehicles(r, root, s);
  read_controller(r, root, s);
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml, const std::string& source,
                        const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ScenarioError(source, line, "", "YAML syntax error: " + e.msg);
  }
  SetPaths origins;
  try {
    for (const std::string& o : overrides) detail::apply_override(root, o, source, origins);
    const Reader reader(source, origins);
    return read_scenario(reader, root, source);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw ScenarioError(source, line, "", "cannot read the scenario: " + e.msg);
  } catch (const std::exception& e) {
    throw ScenarioError(source, 0, "", std::string("cannot read the scenario: ") + e.what());
  }
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(path, 0, "", "is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(path, 0, "", std::string("cannot open the file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw ScenarioError(path, 0, "", std::string("cannot read the file: ") + std::strerror(errno));
  return parse_scenario(text.str(), path, overrides);
}

}  // namespace multilift

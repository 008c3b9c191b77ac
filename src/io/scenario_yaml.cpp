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
//   reference:                   # y_d(t), the desired load position; optional,
//                                #   default: hover at payload.position
//     type: hover                # hover | paper | sinusoids; default hover. Keys of
//                                #   another type are rejected.
//     point: [1, 0, 0]           # hover: y_d [m]; default payload.position
//                                # paper: y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) [m]
//                                #   (Section IV); no other keys
//     offset: [0, 0, 0]          # sinusoids: y_d = offset + velocity t
//     velocity: [0, 0, 0]        #   + Σ a sin(ω t + φ) on each axis [m, m/s]; default 0
//     x: [{amplitude: 0.8, angular_frequency: 2.0, phase: 0.0}]
//     y: []                      # terms per axis x, y, z, each a list (may be empty,
//     z: []                      #   the default); a term needs all three keys:
//                                #   amplitude a [m] and phase φ [rad] finite,
//                                #   angular_frequency ω [rad/s] finite, >= 0
//   controller:                  # required; the keys allowed depend on the type
//     type: open-loop            # required: open-loop | relative | inertial
//     # open-loop: constant inputs
//     thrust: [7.4]              # f_i [N], required, one per vehicle
//     moment: [[0, 0, 0]]        # M_i [N m], body frame, one per vehicle; default 0
//     # relative, inertial: the geometric controllers of Section III
//     model: full                # full (attitude controlled, (27)-(30)) | simplified
//                                #   (u_i (26) applied as the thrust vector); default full
//     feedforward: exact         # exact | none (ω̇_id, Ω_ci, Ω̇_ci dropped); default exact
//     rate: 0                    # [Hz], >= 0; 0 (default): evaluated at every integrator
//                                #   stage; > 0: held for 1/rate, which must be a whole
//                                #   number of integrator.step (within 1e-9 relative)
//     gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
//                                # each optional, > 0; defaults those of multilift::Gains
//                                #   (controller_config.hpp), as shown
//     formation:                 # one direction per vehicle, each a unit vector (within
//       - {theta: 0, phi: 30}    #   1e-9, then normalised) or {theta: DEG, phi: DEG} as
//                                #   for link_direction.
//                                #   relative: r_id, with r_1d·e2 = 0 and Σ r_id along +e3
//                                #   (10), r_id·e3 ≠ 0 (11); required for n >= 2,
//                                #   default [e3] for n = 1.
//                                #   inertial: q_id(0), at least three linearly
//                                #   independent (so n >= 3); required.
//     heading: [1, 0, 0]         # relative only: s_d, unit; default e1
//     formation_rate: 0          # inertial only: q_id(t) turns about e3 at this rate
//                                #   [rad/s], finite; default 0
//     inverted: [false, false]   # one true/false per vehicle: the vehicle flies below
//                                #   the load, q_id -> -q_id (Remark 2); default all false
//     b1: [1, 0, 0]              # b_1i(0), the desired first body axis: one unit vector
//                                #   for all vehicles or a list of them, one per vehicle;
//                                #   default e1 for all
//     b1_rate: 0                 # b_1i(t) turns about e3 at this rate [rad/s]; default 0
//   Then validate() (controller_config.hpp) checks the whole controller; what it rejects
//   is reported at the key concerned.
#include "multilift/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "multilift/geometry/so3.hpp"
#include "multilift/integrate/integrator.hpp"
#include "overrides.hpp"
#include "scenario_controller.hpp"
#include "yaml_reader.hpp"

namespace multilift {

namespace {

using detail::child_path;
using detail::describe;
using detail::entry_path;
using detail::num;
using detail::Reader;
using detail::sci;
using detail::SetPaths;
using detail::unit_tolerance;
using detail::vec_text;

constexpr double symmetry_tolerance = 1e-12;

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
  if (const YAML::Node m = Reader::get(n, "method"); m.IsDefined())
    s.integrator.method = r.choice(m, "integrator.method", integrator_names(), "method");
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
    v.link_direction = r.direction(q, child_path(path, "link_direction"), "q",
                                   "(a unit vector from the vehicle to the load)");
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

Scenario read_scenario(const Reader& r, const YAML::Node& root, const std::string& source) {
  if (!root.IsDefined() || root.IsNull())
    throw ScenarioError(source, 0, "", "the scenario is empty");
  r.check_map(root, "",
              {"name", "gravity", "duration", "integrator", "log", "payload", "vehicles",
               "reference", "controller"},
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
  detail::read_reference(r, root, s);
  detail::read_controller(r, root, s);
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

#pragma once
// A scenario: everything one run needs (see docs/scenarios.md for every key). Plain data
// with defaults, whose fields are listed once, by describe(); the YAML reader, the JSON
// writer, the JSON Schema, --set and Python's scenario objects are all derived from
// that list (io/). The Simulator runs it.
#include <optional>
#include <string>
#include <vector>

#include "multilift/control/controllers.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "multilift/sim/environment.hpp"
#include "multilift/sim/sensing.hpp"
#include "multilift/sim/termination.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

// What joins a vehicle to the load: a link kind of the registry (model/link.hpp): the
// paper's rigid link, a cable that goes slack (docs/model.md §13), an elastic cable (§14).
struct LinkSpec {
  LinkParameters parameters;   // its type and each kind's parameters
  double distance = 0.0;       // |x_i(0) - y(0)|; below link_length: the cable starts slack
  double distance_rate = 0.0;  // its rate at t = 0, when slack
  void describe(Archive& a, double link_length);
};

struct VehicleSpec {
  double mass = 0.0;
  Mat3 inertia = Mat3::Zero();
  double link_length = 0.0;
  Vec3 link_direction = e3;            // q_i(0), unit (normalised exactly after checking)
  Vec3 link_rate = Vec3::Zero();       // ω_i(0), orthogonal to q_i(0)
  Mat3 attitude = Mat3::Identity();    // R_i(0)
  Vec3 body_rate = Vec3::Zero();       // Ω_i(0)
  Vec3 external_force = Vec3::Zero();  // constant, inertial frame
  bool has_rotors = false;             // absent: f_i and M_i act as commanded
  RotorParameters rotors;
  bool has_link = false;  // absent: a rigid link
  LinkSpec link;
  Vec3 attachment = Vec3::Zero();  // ρ_i, the link's end on a rigid-body load, load frame
  bool has_gains = false;          // absent: the attitude gains controller.gains gives it
  VehicleGains gains;              // copied into the controller's vehicle_gains when read
  void describe(Archive& a);
};

// What a rigid-body load looks like: drawn by the replay page, and its inertia when
// payload.inertia is not given (docs/model.md §15). Exactly one of them, or none.
struct PayloadShape {
  Vec3 box = Vec3::Zero();  // a × b × c along the body axes [m]
  double bar = 0.0;         // a thin bar along body x [m]
  double triangle = 0.0;    // an equilateral plate in the body x-y plane, one vertex on +x [m]
  bool any() const { return !box.isZero(0.0) || bar != 0.0 || triangle != 0.0; }
};

struct PayloadSpec {
  std::string type = "point";  // or "rigid-body" (docs/model.md §15)
  double mass = 0.0;
  Mat3 inertia = Mat3::Zero();  // J_0 of a rigid body; zero: from the shape
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Mat3 attitude = Mat3::Identity();  // R_0(0)
  Vec3 body_rate = Vec3::Zero();     // Ω_0(0), body frame
  bool has_shape = false;
  PayloadShape shape;
  Vec3 external_force = Vec3::Zero();
  Vec3 external_moment = Vec3::Zero();  // constant, body frame, on a rigid body only
  bool rigid_body() const { return type == "rigid-body"; }
  void describe(Archive& a);
};

// The inertia of a uniform body of mass m and this shape about its centre (a box, an
// equilateral plate); throws SpecError on `inertia` for a bar, whose inertia about its
// axis a shape alone does not give.
Mat3 shape_inertia(const PayloadShape& shape, double m);

struct LogSpec {
  double every = 0.01;  // seconds between rows of trajectory.csv
  void describe(Archive& a, double step);
};

struct Scenario {
  std::string name;
  std::string source;  // the file the scenario came from ("" if built in code)
  double gravity = 9.81;
  double duration = 0.0;
  IntegratorSpec integrator;
  LogSpec log;
  PayloadSpec payload;
  std::vector<VehicleSpec> vehicles;
  ReferenceSpec reference;
  ControllerSpec controller;
  bool has_sensing = false;  // absent: the controller sees the true state
  SensingSpec sensing;
  bool has_environment = false;  // absent: still air, no measured forces
  EnvironmentSpec environment;
  bool has_termination = false;  // absent: the flight is never lost, only failed
  TerminationSpec termination;

  void describe(Archive& a);
  // What the reference and controller sections depend on.
  SpecContext context() const;
};

// The points of a rigid-body load, in its body frame, that can touch the ground: the
// shape's corners (a box's 8, a bar's 2 ends, a triangle's 3) and the attachment points
// (the centre is checked as for a point load); empty for a point load.
std::vector<Vec3> payload_points(const Scenario& s);

// Physical parameters and initial state of a validated scenario.
ModelParameters model_parameters(const Scenario& s);
State initial_state(const Scenario& s);

// log.every as a whole number of steps, at least 1, and the warning to print when
// log.every is not a multiple of the step ("" otherwise).
std::size_t log_stride(const Scenario& s, std::string* warning = nullptr);

// The first character of `name` (UTF-8) that a folder's name must not hold besides '/':
// a control character (C0, DEL, C1) or one that turns the direction of text (U+061C,
// U+200E, U+200F, U+202A to U+202E, U+2066 to U+2069), with which a name reads otherwise
// than it is; none when there is none.
std::optional<char32_t> hidden_character(const std::string& name);
// A character as its code point is written in messages, U+XXXX.
std::string code_point_text(char32_t c);

}  // namespace multilift

#pragma once
// A scenario: everything one run needs, as read from a YAML file (see README for the
// keys). Plain data with defaults; the loader validates it, the rest of the library
// turns it into a Model, an initial State and an InputSource.
#include <stdexcept>
#include <string>
#include <vector>

#include <array>

#include "multilift/control/controller_config.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/sim/reference.hpp"

namespace multilift {

struct VehicleSpec {
  double mass = 0.0;
  Mat3 inertia = Mat3::Zero();
  double link_length = 0.0;
  Vec3 link_direction = e3;           // q_i(0), unit (normalised exactly after checking)
  Vec3 link_rate = Vec3::Zero();      // ω_i(0), orthogonal to q_i(0)
  Mat3 attitude = Mat3::Identity();   // R_i(0)
  Vec3 body_rate = Vec3::Zero();      // Ω_i(0)
  Vec3 external_force = Vec3::Zero(); // constant, inertial frame
};

struct PayloadSpec {
  double mass = 0.0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 external_force = Vec3::Zero();
};

struct IntegratorSpec {
  std::string method = "rkmk4";
  double step = 1e-3;
};

struct LogSpec {
  double every = 0.01;  // seconds between rows of trajectory.csv
};

struct OpenLoopSpec {
  std::vector<double> thrust;  // f_i, one per vehicle
  std::vector<Vec3> moment;    // M_i, one per vehicle
};

struct ControllerSpec {
  std::string type = "open-loop";  // open-loop, relative or inertial
  OpenLoopSpec open_loop;          // type open-loop
  ControllerConfig geometric;      // types relative and inertial
  double rate = 0.0;               // [Hz] zero-order hold; 0: evaluated at every stage
};

// The desired load trajectory y_d(t).
struct ReferenceSpec {
  std::string type = "hover";      // hover, paper or sinusoids
  Vec3 point = Vec3::Zero();       // hover; defaults to payload.position
  Vec3 offset = Vec3::Zero();      // sinusoids: y_d = offset + velocity t + Σ terms
  Vec3 velocity = Vec3::Zero();
  std::array<std::vector<SinusoidTerm>, 3> terms;  // per axis x, y, z
};

struct Scenario {
  std::string name;
  std::string source;  // file the scenario came from ("" if built in code)
  double gravity = 9.81;
  double duration = 0.0;
  IntegratorSpec integrator;
  LogSpec log;
  PayloadSpec payload;
  std::vector<VehicleSpec> vehicles;
  ReferenceSpec reference;
  ControllerSpec controller;
};

// A rejected scenario. what() reads "FILE:LINE: KEY: MESSAGE" (line omitted when
// unknown, e.g. for a value given by --set), with vehicles and list entries numbered
// from 1 in KEY, as everywhere a user sees them.
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, std::string key, std::string message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based, 0 if unknown
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, key_, message_;
  int line_;
};

// Physical parameters and initial state of a validated scenario.
ModelParameters model_parameters(const Scenario& s);
State initial_state(const Scenario& s);

}  // namespace multilift

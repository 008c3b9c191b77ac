#pragma once
// `controller:` in a scenario. One type per alternative of ControllerSpec
// (typed_variant.hpp): its fields (describe), its defaults, an example for the tests
// that run over every type, and its factory, which makes the inputs it applies and the
// channels it logs. The list of alternatives is the controller registry: a new
// controller is its law (a header and a source file) and its type added here.
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "multilift/control/controller_config.hpp"
#include "multilift/control/input_source.hpp"
#include "multilift/model/model.hpp"
#include "multilift/reference/reference.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

// Constant inputs, for checks and drop tests.
struct OpenLoopSpec {
  static constexpr const char* type_name = "open-loop";
  static constexpr const char* type_doc = "constant inputs: thrust f_i and moment M_i";
  std::vector<double> thrust;  // f_i [N], one per vehicle
  std::vector<Vec3> moment;    // M_i [N m], body frame, one per vehicle
  static OpenLoopSpec defaults(const SpecContext& c);
  // A valid, non-trivial setting for n vehicles, for the tests that run over every type.
  static OpenLoopSpec example(std::size_t n);
  void describe(Archive& a, const SpecContext& c);
  ControllerParts make(const Model& model, std::shared_ptr<const Reference> reference,
                       bool hold = true) const;
};

// `controller.estimates`: the parameters the controller believes, where the plant keeps
// the true ones (docs/model.md §10). Read from a scenario, every field holds a value
// (the true one where the file gives none); built in code, 0 (or an empty list) stands
// for the true value.
struct EstimatesSpec {
  struct Vehicle {
    double mass = 0.0;            // m̂_i [kg]
    Mat3 inertia = Mat3::Zero();  // Ĵ_i [kg m²]
    double link_length = 0.0;     // l̂_i [m]
  };
  double payload_mass = 0.0;  // m̂_y [kg]
  std::vector<Vehicle> vehicles;
  void describe(Archive& a, const SpecContext& c);
  // The parameters of `truth` with these estimates in place of m_y, m_i, J_i, l_i.
  ModelParameters believed(const ModelParameters& truth) const;
};

// The fields the two geometric controllers share.
struct GeometricSpec {
  ControllerConfig config;
  double rate = 0.0;           // [Hz] zero-order hold; 0: the law is evaluated at every stage
  bool has_estimates = false;  // absent: the controller uses the true parameters
  EstimatesSpec estimates;
  ControllerParts make(const Model& model, std::shared_ptr<const Reference> reference,
                       bool hold = true) const;

 protected:
  void describe_law(Archive& a, const SpecContext& c);
  void describe_attitude(Archive& a, const SpecContext& c);
};

// The relative formation, (17)–(19): r_id fixed in a frame that follows F_d.
struct RelativeSpec : GeometricSpec {
  static constexpr const char* type_name = "relative";
  static constexpr const char* type_doc =
      "the geometric controller with the formation r_id relative to F_d, (17)-(19), any n";
  static RelativeSpec defaults(const SpecContext& c);
  static RelativeSpec example(std::size_t n);
  void describe(Archive& a, const SpecContext& c);
};

// The inertial formation, (20)–(22): q_id given in the inertial frame, n ≥ 3.
struct InertialSpec : GeometricSpec {
  static constexpr const char* type_name = "inertial";
  static constexpr const char* type_doc =
      "the geometric controller with the desired links q_id in the inertial frame, (20)-(22), "
      "n >= 3";
  static InertialSpec defaults(const SpecContext& c);
  static InertialSpec example(std::size_t n);  // n >= 3
  void describe(Archive& a, const SpecContext& c);
};

// The full-pose law of a rigid-body load (docs/model.md §16): its position and attitude
// tracked, the links' directions q_id set by the minimum-norm distribution of the
// desired force and moment over the attachment points. Needs payload.type: rigid-body
// and at least three attachments not on a line.
struct RigidBodySpec : GeometricSpec {
  static constexpr const char* type_name = "rigid-body";
  static constexpr const char* type_doc =
      "the geometric controller of a rigid-body load: its position and attitude R_0d(t), "
      "with the link directions from the minimum-norm distribution of the desired force and "
      "moment, (16.1)-(16.6); needs payload.type rigid-body, n >= 3";
  static RigidBodySpec defaults(const SpecContext& c);
  static RigidBodySpec example(std::size_t n);
  void describe(Archive& a, const SpecContext& c);
};

using ControllerSpec = std::variant<OpenLoopSpec, RelativeSpec, InertialSpec, RigidBodySpec>;

// The inputs and channels of `spec` for `model`; throws SpecError if the settings do
// not validate for model.n() vehicles. Without `hold`, the law alone, evaluated at
// every call whatever its rate.
ControllerParts make_controller(const ControllerSpec& spec, const Model& model,
                                std::shared_ptr<const Reference> reference, bool hold = true);

// The settings of a geometric controller, or null for another type.
const ControllerConfig* geometric_config(const ControllerSpec& spec);
ControllerConfig* geometric_config(ControllerSpec& spec);
// A geometric controller's `estimates`, or null where it believes the true parameters.
const EstimatesSpec* controller_estimates(const ControllerSpec& spec);
// The attitude gains each vehicle of `model` flies with under a geometric controller of
// the full model (from the inertias its estimates believe, if any); empty for another.
std::vector<AttitudeGains> vehicle_attitude_gains(const ControllerSpec& spec, const Model& model);
// The same from the true parameters (a scenario being read, before any Model): throws
// SpecError where `auto` finds rotors that cannot hold the believed hover.
std::vector<AttitudeGains> vehicle_attitude_gains(const ControllerSpec& spec,
                                                  const ModelParameters& truth);
// The attitude loops sized by `attitude: {natural_frequency, damping}` that the rotors'
// motor lag τ (vehicles[i].rotors.time_constant) cannot follow: one warning per vehicle
// whose ω_n > 2 ζ/τ, where the lagged loop J s² (τ s + 1) + (k_Ω/ε) s + k_R/ε² is no
// longer stable (Routh; docs/model.md, "Attitude gains sized to the vehicle"). None for
// vehicles without rotors, or without lag. With controller.model: simplified, one
// warning naming the k_R, k_Omega, epsilon given other than their defaults: that model
// has no attitude loop, so they change nothing.
std::vector<std::string> attitude_gain_warnings(const ControllerSpec& spec, const Model& model);
// Its zero-order hold rate [Hz], 0 for none (and for open loop).
double controller_rate(const ControllerSpec& spec);
// Sets the controller's states in x that start from the plant's state: the disturbance
// observer's p̂ = p(x) (docs/model.md (18.5)), with the masses the law believes, so that
// its estimate starts at 0. The integral terms are left as they are.
void start_controller_states(const ControllerSpec& spec, const Model& model, State& x);

// Every channel a controller of the registry can log (for readers that ask for one a
// run did not log).
std::vector<ChannelGroup> controller_channel_groups();

}  // namespace multilift

#pragma once
// `reference:` in a scenario, the desired load trajectory y_d(t). One type per
// alternative of ReferenceSpec (typed_variant.hpp): its fields, its factory and an
// example for the tests that run over every type. The list of alternatives is the
// reference registry: a new reference is a type here and its Reference class.
#include <array>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "multilift/reference/reference.hpp"
#include "multilift/reference/trajectories.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

// `reference.attitude`, in every reference type: the desired attitude of a rigid-body
// load, R_0d(t) = Rz(ψ(t)) R (docs/model.md §16, (16.8)), with ψ = 0 (type fixed) or
// ψ = yaw_rate t (type heading); the yaw of each waypoint gives ψ(t) instead
// (WaypointsSpec::yaw), about R of type fixed.
struct AttitudeSpec {
  enum class Type { fixed, heading };
  bool given = false;  // absent: R_0d = I (about which the waypoints' yaw turns)
  Type type = Type::fixed;
  Mat3 R = Mat3::Identity();
  double yaw_rate = 0.0;  // [rad/s], heading only
  void describe(Archive& a);
  LoadAttitude make() const { return LoadAttitude(R, type == Type::heading ? yaw_rate : 0.0); }
};

struct HoverSpec {
  static constexpr const char* type_name = "hover";
  static constexpr const char* type_doc = "y_d = point, at rest";
  Vec3 point = Vec3::Zero();  // defaults to payload.position
  AttitudeSpec attitude;
  static HoverSpec defaults(const SpecContext& c) { return {c.payload_position, {}}; }
  static HoverSpec example() { return {Vec3(1, -2, 0.5), {}}; }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

struct PaperSpec {
  static constexpr const char* type_name = "paper";
  static constexpr const char* type_doc =
      "the paper's Section IV trajectory, y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) m";
  AttitudeSpec attitude;
  static PaperSpec example() { return {}; }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

struct SinusoidsSpec {
  static constexpr const char* type_name = "sinusoids";
  static constexpr const char* type_doc =
      "y_d = offset + velocity t + a sum of a sin(w t + phi) terms on each axis";
  Vec3 offset = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  std::array<std::vector<SinusoidTerm>, 3> terms;  // per axis x, y, z
  AttitudeSpec attitude;
  static SinusoidsSpec example() {
    return {Vec3(1, -2, 0.5),
            Vec3(0.1, 0.2, -0.3),
            {{{{0.3, 1.5, 0.2}}, {{0.5, 0.7, 2.0}}, {}}},
            {}};
  }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

struct TransferSpec {
  static constexpr const char* type_name = "transfer";
  static constexpr const char* type_doc =
      "from start to a point along the rest-to-rest law of degree 13 (derivatives 1..6 zero "
      "at both ends), then at rest there, or back after a hold";
  Vec3 start = Vec3::Zero();  // defaults to payload.position
  Vec3 to = Vec3::Zero();
  double start_time = 0.0, duration = 0.0;
  bool back = false;
  double hold = 0.0;
  AttitudeSpec attitude;
  static TransferSpec defaults(const SpecContext& c) {
    TransferSpec s;
    s.start = c.payload_position;
    return s;
  }
  static TransferSpec example() {
    return {Vec3(1, -2, 0.5), Vec3(3, 0, 0), 0.5, 2.0, true, 1.0, {}};
  }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

struct WaypointsSpec {
  static constexpr const char* type_name = "waypoints";
  static constexpr const char* type_doc =
      "through points at given times (or at a largest speed), by the spline that minimises "
      "the integral of |y_d^(4)|^2 (minimum snap, degree 7) or of |y_d^(7)|^2 (degree 13), at "
      "rest at both ends";
  using Minimize = WaypointReference::Minimize;
  std::vector<Vec3> points, velocities;
  std::vector<double> times;
  double speed = 0.0;  // 0: times are given
  Minimize minimize = Minimize::snap;
  // ψ_j [rad], one per point, or empty: the load's desired yaw at each point, joined by
  // the spline of the points (the same times and minimize, at rest at both ends), so
  // that R_0d(t) = Rz(ψ(t)) R with R of attitude (type fixed) or I (docs/model.md §16).
  std::vector<double> yaw;
  AttitudeSpec attitude;
  static WaypointsSpec example() {
    WaypointsSpec s;
    s.points = {Vec3(0, 0, 0), Vec3(1, 0, -0.5), Vec3(1, 1, -0.5)};
    s.times = {0.0, 2.0, 3.5};
    return s;
  }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
  // The knot times: `times`; or from `speed`, with order7 the legs' lengths over it, with
  // snap times in proportion to the lengths scaled so that max |ẏ_d| = speed.
  std::vector<double> knot_times() const;
  // The warning to print when y_d leaves the points' bounding box by more than 10 % of
  // the longest leg ("" otherwise).
  std::string warning() const;
  // R_0d(t): Rz(ψ(t)) R through the yaws, or attitude's without them.
  LoadAttitude load_attitude() const;
};

// The closed curves reached from rest (circle, lemniscate, helix): their fields, read
// and made by shape; each type below adds its name, documentation and example.
struct CurveSpec {
  Vec3 start = Vec3::Zero();  // defaults to payload.position
  Vec3 normal = Vec3::UnitZ();
  double size = 1.0, angular_rate = 1.0, ramp = 2.0;
  double climb_rate = 0.0;  // the helix's
  AttitudeSpec attitude;
  void describe_curve(Archive& a, CurveReference::Shape shape);
  std::unique_ptr<Reference> make_curve(CurveReference::Shape shape) const;
};

template <class Self, CurveReference::Shape shape>
struct CurveType : CurveSpec {
  static Self defaults(const SpecContext& c) {
    Self s;
    s.start = c.payload_position;
    return s;
  }
  static Self example() {
    Self s;
    s.start = Vec3(1, 0, -1), s.size = 0.5, s.angular_rate = 1.2, s.ramp = 1.5;
    s.climb_rate = shape == CurveReference::Shape::helix ? 0.2 : 0.0;
    return s;
  }
  void describe(Archive& a, const SpecContext&) { describe_curve(a, shape); }
  std::unique_ptr<Reference> make() const { return make_curve(shape); }
};

struct CircleSpec : CurveType<CircleSpec, CurveReference::Shape::circle> {
  static constexpr const char* type_name = "circle";
  static constexpr const char* type_doc =
      "a circle through start in the plane normal to `normal`, the phase rate ramped up from "
      "rest";
};

struct LemniscateSpec : CurveType<LemniscateSpec, CurveReference::Shape::lemniscate> {
  static constexpr const char* type_name = "lemniscate";
  static constexpr const char* type_doc =
      "a figure-eight (Gerono's lemniscate) crossing itself at start, the phase rate ramped up "
      "from rest";
};

struct HelixSpec : CurveType<HelixSpec, CurveReference::Shape::helix> {
  static constexpr const char* type_name = "helix";
  static constexpr const char* type_doc =
      "the circle, climbing along -normal (up, for the default normal e3) at climb_rate at "
      "full speed";
};

using ReferenceSpec = std::variant<HoverSpec, PaperSpec, SinusoidsSpec, TransferSpec, WaypointsSpec,
                                   CircleSpec, LemniscateSpec, HelixSpec>;

// The reference with its load attitude (Reference::attitude) set.
std::unique_ptr<Reference> make_reference(const ReferenceSpec& spec);
// That load attitude alone: R_0d(t) of reference.attitude or of the waypoints' yaw.
LoadAttitude load_attitude(const ReferenceSpec& spec);

// The key under `reference` that sets the load's attitude ("attitude", or "yaw" of
// waypoints), or "" when none does: a point load has no attitude to give.
std::string attitude_key(const ReferenceSpec& spec);

// What is implausible about the reference, to print before a run ("" if nothing): a
// waypoint spline far outside its points' bounding box.
std::string reference_warning(const ReferenceSpec& spec);

}  // namespace multilift

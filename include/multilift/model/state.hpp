#pragma once
// A point of the state space (state_space.hpp), what the vehicles command, and the
// forces of their environment.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "multilift/geometry/types.hpp"
#include "multilift/model/state_space.hpp"

namespace multilift {

// The coordinates of a point of a StateSpace, with named views of the paper's parts:
// y, ẏ (load), q_i, ω_i (link i), R_i (attitude), Ω_i (body rate), vehicles numbered
// from 0 here.
class State {
 public:
  using Vec = Eigen::Map<Vec3>;
  using ConstVec = Eigen::Map<const Vec3>;
  using Mat = Eigen::Map<Mat3>;
  using ConstMat = Eigen::Map<const Mat3>;

  State() : State(std::size_t{0}) {}
  // The paper's space for n vehicles, at its default point (at rest, q_i = e3, R_i = I).
  explicit State(std::size_t n);
  explicit State(std::shared_ptr<const StateSpace> space);
  State(const State&) = default;
  State(State&&) noexcept = default;
  // Copies the coordinates; allocates nothing when both have the same space.
  State& operator=(const State& other);
  State& operator=(State&&) noexcept = default;

  std::size_t n() const { return n_; }
  const StateSpace& space() const { return *space_; }
  const std::shared_ptr<const StateSpace>& space_ptr() const { return space_; }

  Vec y() { return Vec(x_.data()); }
  ConstVec y() const { return ConstVec(x_.data()); }
  Vec y_dot() { return Vec(x_.data() + 3); }
  ConstVec y_dot() const { return ConstVec(x_.data() + 3); }
  Vec q(std::size_t i) { return Vec(vehicle(i)); }
  ConstVec q(std::size_t i) const { return ConstVec(vehicle(i)); }
  Vec omega(std::size_t i) { return Vec(vehicle(i) + 3); }
  ConstVec omega(std::size_t i) const { return ConstVec(vehicle(i) + 3); }
  Mat R(std::size_t i) { return Mat(vehicle(i) + 6); }
  ConstMat R(std::size_t i) const { return ConstMat(vehicle(i) + 6); }
  Vec Omega(std::size_t i) { return Vec(vehicle(i) + 15); }
  ConstVec Omega(std::size_t i) const { return ConstVec(vehicle(i) + 15); }

  // A rigid-body load's attitude R_0 and body rate Ω_0 (docs/model.md §15); only for a
  // space with space().rigid_body().
  Mat R0() { return Mat(x_.data() + space_->payload_x()); }
  ConstMat R0() const { return ConstMat(x_.data() + space_->payload_x()); }
  Vec Omega0() { return Vec(x_.data() + space_->payload_x() + 9); }
  ConstVec Omega0() const { return ConstVec(x_.data() + space_->payload_x() + 9); }

  double* data() { return x_.data(); }
  const double* data() const { return x_.data(); }
  std::size_t size() const { return x_.size(); }

  // The discrete modes (space().modes() of them, FactorBlock::modes): copied and
  // restored with the coordinates, never integrated. An integrator's stage states take
  // the modes of the state the step starts from (copy_modes).
  std::uint8_t mode(std::size_t k) const { return modes_[k]; }
  void set_mode(std::size_t k, std::uint8_t v) { modes_[k] = v; }
  const std::vector<std::uint8_t>& modes() const { return modes_; }
  void copy_modes(const State& from) { modes_ = from.modes_; }

  // Every factor's finiteness check.
  bool finite() const;

 private:
  double* vehicle(std::size_t i) {
    return x_.data() + StateSpace::vehicles_x + StateSpace::vehicle_x_stride * i;
  }
  const double* vehicle(std::size_t i) const {
    return x_.data() + StateSpace::vehicles_x + StateSpace::vehicle_x_stride * i;
  }
  std::shared_ptr<const StateSpace> space_;
  std::size_t n_ = 0;
  std::vector<double> x_;
  std::vector<std::uint8_t> modes_;
};

// What vehicle i commands: the thrust f_i (force u_i = -f_i R_i e3) and the body
// moment M_i; or, in the simplified model of Section III-B, the thrust force u_i
// itself, whatever the attitude (f is then only reported, as |u_i|).
struct VehicleInput {
  double f = 0.0;
  Vec3 M = Vec3::Zero();
  bool thrust_is_vector = false;
  Vec3 u = Vec3::Zero();
};

struct Inputs {
  std::vector<VehicleInput> vehicles;
  // The time derivative of the controller's own states (StateSpace::controller_x(), a
  // law's integral terms, docs/model.md §17) that goes with these inputs, in the order of
  // those states; empty: they are held where they are (inputs given from outside).
  std::vector<double> rates;

  Inputs() = default;
  explicit Inputs(std::size_t n) : vehicles(n) {}
};

// Forces from the environment, inertial frame: on the load and on each vehicle; and a
// moment on a rigid-body load about its centre of mass, in its body frame (a point load
// takes none: it is not read).
struct ExternalForces {
  Vec3 load = Vec3::Zero();
  std::vector<Vec3> vehicles;
  Vec3 load_moment = Vec3::Zero();

  ExternalForces() = default;
  explicit ExternalForces(std::size_t n) : vehicles(n, Vec3::Zero()) {}
  void clear() {
    load.setZero();
    load_moment.setZero();
    for (Vec3& f : vehicles) f.setZero();
  }
};

// Time derivatives of the velocities: ÿ, ω̇_i, Ω̇_i (and ℓ̈_i of a slack cable), and the
// link tensions t_i that the constraint forces carry (positive = the link pulls).
struct Accelerations {
  Vec3 y_ddot = Vec3::Zero();
  std::vector<Vec3> omega_dot;
  std::vector<Vec3> Omega_dot;
  std::vector<double> tension;
  std::vector<double> distance_ddot;  // ℓ̈_i of a slack cable, else 0
  Vec3 Omega0_dot = Vec3::Zero();     // Ω̇_0 of a rigid-body load, else 0

  Accelerations() = default;
  explicit Accelerations(std::size_t n)
      : omega_dot(n), Omega_dot(n), tension(n), distance_ddot(n) {}
};

}  // namespace multilift

#pragma once
// A point of the state space T(R³ × (S² × SO(3))ⁿ) and the inputs acting on it.
#include <vector>

#include "multilift/geometry/types.hpp"

namespace multilift {

struct VehicleState {
  Vec3 q = e3;                // q_i ∈ S², unit vector from vehicle i to the load
  Vec3 omega = Vec3::Zero();  // ω_i, link angular velocity (inertial), q_i·ω_i = 0
  Mat3 R = Mat3::Identity();  // R_i ∈ SO(3), body to inertial
  Vec3 Omega = Vec3::Zero();  // Ω_i, body angular velocity (body frame)
};

struct State {
  Vec3 y = Vec3::Zero();      // load position
  Vec3 y_dot = Vec3::Zero();  // load velocity ẏ
  std::vector<VehicleState> vehicles;

  State() = default;
  explicit State(std::size_t n) : vehicles(n) {}
  std::size_t n() const { return vehicles.size(); }
};

struct VehicleInput {
  double f = 0.0;             // f_i, thrust magnitude; force is u_i = -f_i R_i e3
  Vec3 M = Vec3::Zero();      // M_i, body-frame moment
  Vec3 F_ext = Vec3::Zero();  // external force on vehicle i (inertial frame)
  // The simplified model of Section III-B: the thrust force is the vector u, whatever
  // the attitude (f is then only reported, as |u|).
  bool thrust_is_vector = false;
  Vec3 u = Vec3::Zero();
};

struct Inputs {
  Vec3 F_ext_load = Vec3::Zero();  // external force on the load (inertial frame)
  std::vector<VehicleInput> vehicles;

  Inputs() = default;
  explicit Inputs(std::size_t n) : vehicles(n) {}
};

// Time derivatives of the velocities: ÿ, ω̇_i, Ω̇_i, and the link tensions t_i that the
// constraint forces carry (positive = the link pulls).
struct Accelerations {
  Vec3 y_ddot = Vec3::Zero();
  std::vector<Vec3> omega_dot;
  std::vector<Vec3> Omega_dot;
  std::vector<double> tension;

  Accelerations() = default;
  explicit Accelerations(std::size_t n) : omega_dot(n), Omega_dot(n), tension(n) {}
};

}  // namespace multilift

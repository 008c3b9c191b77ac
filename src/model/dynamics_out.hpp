#pragma once
// The two outputs of the equations of motion (dynamics.cpp, rigid_body_dynamics.cpp):
// the accelerations with the tensions (forward_dynamics), or the vector field in the
// integrators' layout (vector_field). Private to src/model.
#include "multilift/model/dynamics.hpp"

namespace multilift::detail {

// The pull T of free link i (an elastic cable's; 0 for a link that does not pull), and
// whether it acts along q = r_i/|r_i|, from the vehicle toward the load: not at
// |r_i| = 0, where there is no direction.
inline double free_link_pull(const Model& model, const State& x, std::size_t i, Vec3& q,
                             bool& acts) {
  acts = false;
  if (!(model.any_pulls() && model.link(i).pulls())) return 0.0;
  const Vec3 r = free_r(model, x, i);
  const double d = r.norm();
  const double d_dot = d > 0.0 ? r.dot(free_r_dot(model, x, i)) / d : 0.0;
  const double T = model.link(i).pull(x.mode(model.link_mode(i)), d, d_dot);
  acts = T != 0.0 && d > 0.0;
  if (acts) q = r / d;
  return T;
}

struct AccelerationsOut {
  static constexpr bool with_tension = true;
  Accelerations& a;
  Vec3& y_ddot() { return a.y_ddot; }
  Vec3& omega_dot(std::size_t i) { return a.omega_dot[i]; }
  Vec3& Omega_dot(std::size_t i) { return a.Omega_dot[i]; }
  double& tension(std::size_t i) { return a.tension[i]; }
  // ℓ̈ = d²|r|/dt² = (r·r̈ + |ṙ|² - ℓ̇²)/ℓ, what the cables' modes are settled by.
  void free(std::size_t i, const Vec3& r, const Vec3& r_dot, const Vec3& r_ddot) {
    const double ell = r.norm();
    if (!(ell > 0.0)) {
      a.distance_ddot[i] = 0.0;
      return;
    }
    const double rate = r.dot(r_dot) / ell;
    a.distance_ddot[i] = (r.dot(r_ddot) + r_dot.squaredNorm() - rate * rate) / ell;
  }
  void y_dot(const State&) {}
  void Omega(std::size_t, const Vec3&) {}
  Vec3& Omega0_dot() { return a.Omega0_dot; }
  void load_rotation(const Vec3&) {}
};

// The field in the algebra layout of the paper's space (state_space.hpp): (ẏ, ÿ), then
// per vehicle the link's ω̇_i in the second half of its slot, Ω_i, Ω̇_i.
template <bool Tension>
struct FieldOutOf {
  static constexpr bool with_tension = Tension;
  const Model& model;
  double* tensions = nullptr;
  double& tension(std::size_t i) { return tensions[i]; }
  double* f;
  double* vehicle(std::size_t i) {
    return f + StateSpace::vehicles_a + StateSpace::vehicle_a_stride * i;
  }
  Eigen::Map<Vec3> y_ddot() { return Eigen::Map<Vec3>(f + StateSpace::load_a + 3); }
  Eigen::Map<Vec3> omega_dot(std::size_t i) { return Eigen::Map<Vec3>(vehicle(i) + 3); }
  Eigen::Map<Vec3> Omega_dot(std::size_t i) { return Eigen::Map<Vec3>(vehicle(i) + 9); }
  void y_dot(const State& x) { Eigen::Map<Vec3>(f + StateSpace::load_a) = x.y_dot(); }
  // The free link's block: its time derivative (ṙ, r̈).
  void free(std::size_t i, const Vec3&, const Vec3& r_dot, const Vec3& r_ddot) {
    double* c = f + model.link_a(i);
    Eigen::Map<Vec3>{c} = r_dot;
    Eigen::Map<Vec3>{c + 3} = r_ddot;
  }
  void Omega(std::size_t i, const Vec3& Omega) { Eigen::Map<Vec3>(vehicle(i) + 6) = Omega; }  // (2)
  // A rigid-body load's slot (state_space.hpp): Ṙ_0 = R_0 Ω̂_0, then Ω̇_0.
  void load_rotation(const Vec3& Omega0) {
    Eigen::Map<Vec3>(f + model.space().payload_a()) = Omega0;
  }
  Eigen::Map<Vec3> Omega0_dot() { return Eigen::Map<Vec3>(f + model.space().payload_a() + 3); }
};
using FieldOut = FieldOutOf<false>;

// The equations of motion of a rigid-body load (docs/model.md §15), into either output.
void rigid_body_dynamics(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F, AccelerationsOut& out);
void rigid_body_dynamics(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F, FieldOutOf<false>& out);
void rigid_body_dynamics(const Model& model, const State& x, const Inputs& u,
                         const ExternalForces& F, FieldOutOf<true>& out);

}  // namespace multilift::detail

#pragma once
// Equations of motion (5)–(7), the vector field the integrators advance, and the
// mechanical quantities derived from the state (docs/model.md).
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

// Thrust force of vehicle i in the inertial frame: u_i = -f_i R_i e3, or u_i itself in
// the simplified model.
inline Vec3 thrust_vector(const State& x, std::size_t i, const VehicleInput& u) {
  return u.thrust_is_vector ? u.u : Vec3(-u.f * x.R(i).col(2));
}

// Link i is free in x (docs/model.md §13): a slack cable, an elastic cable. Its vehicle
// then flies free of the load, m_i ẍ_i = m_i g e3 + u_i + T_i q_i with the link's pull
// T_i (0 for a slack cable), and the link's block holds r_i = p_i - x_i and ṙ_i, from
// the vehicle to its attachment point p_i (y for a point load, §15).
inline bool link_free(const Model& model, const State& x, std::size_t i) {
  const std::size_t k = model.link_mode(i);
  return k != Model::npos && x.mode(k) != held_mode;
}
inline Eigen::Map<const Vec3> free_r(const Model& model, const State& x, std::size_t i) {
  return Eigen::Map<const Vec3>(x.data() + model.link_x(i));
}
inline Eigen::Map<const Vec3> free_r_dot(const Model& model, const State& x, std::size_t i) {
  return Eigen::Map<const Vec3>(x.data() + model.link_x(i) + 3);
}
// |x_i - y| and its rate: l_i and 0 for a held link.
inline double link_distance(const Model& model, const State& x, std::size_t i) {
  return link_free(model, x, i) ? free_r(model, x, i).norm() : model.l(i);
}
inline double link_distance_rate(const Model& model, const State& x, std::size_t i) {
  if (!link_free(model, x, i)) return 0.0;
  const double d = free_r(model, x, i).norm();
  return d > 0.0 ? free_r(model, x, i).dot(free_r_dot(model, x, i)) / d : 0.0;
}
// Link i as its guard and its log see it (link.hpp), with the tension of a held link.
inline LinkSense link_sense(const Model& model, const State& x, std::size_t i, double tension) {
  const std::size_t k = model.link_mode(i);
  return {k == Model::npos ? held_mode : x.mode(k), link_distance(model, x, i),
          link_distance_rate(model, x, i), tension};
}
// What the controller and the log see: x, with each free link's (q_i, ω_i) the
// direction (y - x_i)/|y - x_i| and its angular velocity; where the vehicle is at its
// load (|r_i| below 1e-12 l_i) the direction keeps the value x holds (the last one).
// Returns x itself when no link is free.
const State& link_view(const Model& model, const State& x, State& view);

// Forward dynamics: fills `a` from (5), (6), (7), with the sums of (5) over the held
// links; a free link's ℓ̈_i is that of its free vehicle, its pull acting on both bodies. The
// external forces enter (5) on the load and add to u_i on each vehicle. Throws
// std::invalid_argument if a size is not model.n(); allocates nothing.
void forward_dynamics(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                      Accelerations& a);

// The vector field at x, (5)–(7) as forward_dynamics computes them, written as the
// factors of model.space() take it (state_space.hpp): (ẏ, ÿ) for the load, ω̇_i for
// each link, Ω_i for each attitude and Ω̇_i for each body rate; `f` holds
// model.space().algebra() numbers. The tensions are not computed.
void vector_field(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                  double* f);
// The same, with the link tensions written to `tension` (n numbers) as well.
void vector_field(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                  double* f, double* tension);

// Where link i is attached to the load and its velocity: p_i = x_0 + R_0 ρ_i and
// ṗ_i = ẋ_0 + R_0 (Ω_0 × ρ_i) for a rigid body (§15), y and ẏ for a point load.
Vec3 attachment_position(const Model& model, const State& x, std::size_t i);
Vec3 attachment_velocity(const Model& model, const State& x, std::size_t i);

// Vehicle position x_i = p_i - l_i q_i and velocity ẋ_i = ṗ_i - l_i ω_i × q_i (a free
// link: p_i - r_i and ṗ_i - ṙ_i), p_i = y for a point load.
Vec3 vehicle_position(const Model& model, const State& x, std::size_t i);
Vec3 vehicle_velocity(const Model& model, const State& x, std::size_t i);

struct Energy {
  double kinetic = 0.0;    // T, (3)
  double potential = 0.0;  // U, (4), and the energy stored in elastic links (§14)
  double total() const { return kinetic + potential; }
};
Energy energy(const Model& model, const State& x);

// Kinetic energy relative to the centre of mass, T - ½ M |v_cm|² with M the total
// mass. Uniform gravity leaves it constant when no input acts, and unlike E it is not
// swamped by the growing energy of free fall.
double internal_kinetic_energy(const Model& model, const State& x);

// Power of all non-conservative forces, Ė = Σ (u_i·ẋ_i + M_i·Ω_i) plus the power of
// the external forces on the load and vehicles.
double input_power(const Model& model, const State& x, const Inputs& u, const ExternalForces& F);

// Centre of mass of load and vehicles, and its velocity.
Vec3 centre_of_mass(const Model& model, const State& x);
Vec3 centre_of_mass_velocity(const Model& model, const State& x);

// Total angular momentum about the centre of mass: the point masses' orbital part
// plus each vehicle's spin R_i J_i Ω_i (inertial frame).
Vec3 angular_momentum_about_com(const Model& model, const State& x);

}  // namespace multilift

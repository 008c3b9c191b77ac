#pragma once
// Equations of motion (5)–(7) and the mechanical quantities derived from them.
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

// Thrust force u_i = -f_i R_i e3 in the inertial frame (or u_i itself, simplified model).
inline Vec3 thrust_vector(const VehicleState& x, const VehicleInput& u) {
  return u.thrust_is_vector ? u.u : Vec3(-u.f * x.R.col(2));
}

// Forward dynamics: fills `a` (sized for model.n()) from (5), (6), (7). External
// forces enter (5) on the load and add to u_i on each vehicle. No heap allocation.
void forward_dynamics(const Model& model, const State& x, const Inputs& u, Accelerations& a);

// Vehicle position x_i = y - l_i q_i and velocity ẋ_i = ẏ - l_i ω_i × q_i.
Vec3 vehicle_position(const Model& model, const State& x, std::size_t i);
Vec3 vehicle_velocity(const Model& model, const State& x, std::size_t i);

struct Energy {
  double kinetic = 0.0;    // T, (3)
  double potential = 0.0;  // U, (4)
  double total() const { return kinetic + potential; }
};
Energy energy(const Model& model, const State& x);

// Kinetic energy relative to the centre of mass, T - ½ M |v_cm|² with M the total
// mass. Uniform gravity leaves it constant when no input acts, and unlike E it is not
// swamped by the growing energy of free fall.
double internal_kinetic_energy(const Model& model, const State& x);

// Power of all non-conservative forces, Ė = Σ (u_i·ẋ_i + M_i·Ω_i) plus the power of
// the external forces on the load and vehicles.
double input_power(const Model& model, const State& x, const Inputs& u);

// Centre of mass of load and vehicles, and its velocity.
Vec3 centre_of_mass(const Model& model, const State& x);
Vec3 centre_of_mass_velocity(const Model& model, const State& x);

// Total angular momentum about the centre of mass: the point masses' orbital part
// plus each vehicle's spin R_i J_i Ω_i (inertial frame).
Vec3 angular_momentum_about_com(const Model& model, const State& x);

}  // namespace multilift

#pragma once
// Immutable physical parameters of the multibody system (docs/model.md): a load (a point
// mass m_y, or a rigid body m_0, J_0, §15) hanging from n quadrotors on massless links,
// and its state space.
// Built once, shared read-only by integrators, controllers and writers; the mutable
// workspace lives elsewhere.
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "multilift/geometry/types.hpp"
#include "multilift/model/link.hpp"
#include "multilift/model/rotors.hpp"
#include "multilift/model/state_space.hpp"

namespace multilift {

struct VehicleParameters {
  double m = 0.0;         // m_i [kg]
  Mat3 J = Mat3::Zero();  // J_i [kg m²], symmetric positive-definite
  double l = 0.0;         // l_i [m], link length
  // Absent: f_i and M_i act as commanded (the paper's model).
  std::optional<RotorParameters> rotors;
  // What joins it to the load (link.hpp); rigid by default, the paper's.
  LinkParameters link;
  // ρ_i [m], where the link is attached to a rigid-body load, in its body frame; a point
  // load takes only 0.
  Vec3 rho = Vec3::Zero();
};

struct ModelParameters {
  double m_y = 0.0;  // load mass [kg] (m_0 of a rigid body)
  double g = 9.81;   // gravitational acceleration [m/s²], along +e3
  std::vector<VehicleParameters> vehicles;
  // A rigid-body load (docs/model.md §15): its attitude R_0 and body rate Ω_0 are state
  // and its inertia J_0 about its centre of mass [kg m²] enters the equations; false:
  // the paper's point mass.
  bool rigid_body = false;
  Mat3 J_0 = Mat3::Zero();
  // Blocks of the controller's own states (FactorBlock::controller), appended to the
  // state after the model's: the model does not read or move them (docs/model.md §17).
  std::vector<FactorBlock> controller_blocks;
};

// Validated parameters with derived quantities cached (J⁻¹).
class Model {
 public:
  // Throws std::invalid_argument naming the offending parameter (vehicles numbered
  // from 1) if a mass, length or g is not positive and finite, or J is not SPD.
  explicit Model(ModelParameters p);

  std::size_t n() const { return vehicles_.size(); }
  double m_y() const { return p_.m_y; }
  double g() const { return p_.g; }
  double m(std::size_t i) const { return vehicles_[i].m; }
  double l(std::size_t i) const { return vehicles_[i].l; }
  const Mat3& J(std::size_t i) const { return vehicles_[i].J; }
  const Mat3& J_inv(std::size_t i) const { return vehicles_[i].J_inv; }
  // 1/l_i and 1/(m_i l_i), the coefficients of (6), kept to spare divisions per step.
  double inv_l(std::size_t i) const { return vehicles_[i].inv_l; }
  double inv_ml(std::size_t i) const { return vehicles_[i].inv_ml; }
  double total_mass() const { return total_mass_; }
  // A rigid-body load: J_0, its inverse, and the attachment points ρ_i (body frame).
  bool rigid_body() const { return p_.rigid_body; }
  const Mat3& J_0() const { return p_.J_0; }
  const Mat3& J_0_inv() const { return J_0_inv_; }
  const Vec3& rho(std::size_t i) const { return vehicles_[i].rho; }
  const ModelParameters& parameters() const { return p_; }
  // The state space of the model: the paper's, R⁶ × (TS² × SO(3) × R³)ⁿ, then (R⁴)ᵐ for
  // the m vehicles whose rotors lag, then (R⁶)ᶜ with one mode each for the c links whose
  // vehicle can fly free (cables, elastic cables), then SO(3) × R³ for a rigid-body
  // load's attitude and body rate, then the controller's states if it has any.
  const StateSpace& space() const { return *space_; }
  const std::shared_ptr<const StateSpace>& space_ptr() const { return space_; }

  // Vehicle i's rotors, or null when it has none.
  const Rotors* rotors(std::size_t i) const {
    return vehicles_[i].rotors ? &*vehicles_[i].rotors : nullptr;
  }
  bool any_rotors() const { return any_rotors_; }
  // Some vehicle's rotor thrusts are state (a time constant > 0).
  bool any_lagged_rotors() const { return any_lagged_; }
  // Where vehicle i's four rotor thrusts are in the state and the algebra, or npos when
  // its rotors do not lag (or it has none).
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
  std::size_t rotor_x(std::size_t i) const { return vehicles_[i].rotor_x; }
  std::size_t rotor_a(std::size_t i) const { return vehicles_[i].rotor_a; }

  // Vehicle i's link (link.hpp). Links whose vehicle can fly free of l_i (free_flight)
  // have a block (r_i, ṙ_i) in the state at link_x(i) (its algebra slot at link_a(i)):
  // while free, r_i = y - x_i and its rate; and a mode, State::mode(link_mode(i)):
  // held_mode while held at l_i, nonzero while free (docs/model.md §13). npos for a link
  // that is always held (rigid).
  const Link& link(std::size_t i) const { return *vehicles_[i].link; }
  bool free_flight(std::size_t i) const { return vehicles_[i].link_x != npos; }
  bool any_free_flight() const { return any_free_flight_; }
  // Some free link pulls its vehicle when free (an elastic cable).
  bool any_pulls() const { return any_pulls_; }
  std::size_t link_x(std::size_t i) const { return vehicles_[i].link_x; }
  std::size_t link_a(std::size_t i) const { return vehicles_[i].link_a; }
  std::size_t link_mode(std::size_t i) const { return vehicles_[i].link_m; }

 private:
  struct Vehicle {
    double m, l, inv_l, inv_ml;
    Mat3 J, J_inv;
    Vec3 rho = Vec3::Zero();
    std::optional<Rotors> rotors;
    std::size_t rotor_x = npos, rotor_a = npos;
    std::shared_ptr<const Link> link;
    std::size_t link_x = npos, link_a = npos, link_m = npos;
  };
  ModelParameters p_;
  std::vector<Vehicle> vehicles_;
  double total_mass_ = 0.0;
  Mat3 J_0_inv_ = Mat3::Zero();
  bool any_rotors_ = false, any_lagged_ = false, any_free_flight_ = false, any_pulls_ = false;
  std::shared_ptr<const StateSpace> space_;
};

// The state space of a model with these parameters (Model::space()).
std::shared_ptr<const StateSpace> state_space(const ModelParameters& p);

}  // namespace multilift

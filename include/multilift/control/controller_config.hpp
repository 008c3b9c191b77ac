#pragma once
// Settings of the paper's geometric controllers (Section III, docs/model.md): formation
// mode, gains, formation, heading, desired body axes, and how the law is applied.
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "multilift/geometry/types.hpp"
#include "multilift/model/state_space.hpp"
#include "multilift/model/rotors.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

// `gains.attitude`: k_R and k_Ω of a vehicle from the natural frequency ω_n and damping ζ
// of its linearised attitude loop about its least-controlled axis, the largest
// eigenvalue J_max of its inertia: k_R = ε² ω_n² J_max, k_Ω = 2 ζ ε ω_n J_max
// (docs/model.md, "Attitude gains sized to the vehicle"). `auto`: ω_n such that a 30°
// attitude error at rest asks for the largest moment its rotors make about its hover
// thrust, k_R/ε² · sin 30° = M_h (VehicleAuthority), so ω_n = sqrt(2 M_h / J_max).
struct AttitudeSizing {
  bool automatic = false;          // natural_frequency: auto
  double natural_frequency = 0.0;  // ω_n [rad/s], when not automatic
  double damping = 0.0;            // ζ
  void describe(Archive& a);
};

// `vehicles[i].gains`: a vehicle's own attitude gains, in place of those `controller.gains`
// gives it: k_R and k_Omega (each absent: the controller's), or `attitude`.
struct VehicleGains {
  double k_R = 0.0;      // 0: not given
  double k_Omega = 0.0;  // 0: not given
  bool has_attitude = false;
  AttitudeSizing attitude;
  bool any() const { return k_R > 0.0 || k_Omega > 0.0 || has_attitude; }
  void describe(Archive& a);
};

struct Gains {
  double k_y = 12.0;     // load position, (16)
  double k_ydot = 5.0;   // load velocity, (16)
  double k_q = 16.0;     // link direction, (24)
  double k_omega = 5.0;  // link angular velocity, (24)
  double k_R = 9.0;      // attitude, (30), divided by ε²
  double k_Omega = 3.0;  // body rate, (30), divided by ε
  // ε of the singular-perturbation argument (Proposition 2): small enough that the
  // attitude settles faster than the links. With the other defaults, ε = 0.9 lets the
  // paper's n = 4 examples diverge from their ~180° initial attitude errors; 0.2 does not.
  double epsilon = 0.2;
  // k_R and k_Omega of each vehicle from its own inertia (and rotors) instead.
  bool has_attitude = false;
  AttitudeSizing attitude;
  void describe(Archive& a);
  // k_q … epsilon alone, without the point load's k_y, k_ydot (the rigid-body controller).
  void describe_links(Archive& a);
};

// The gains of the load's pose in the rigid-body controller (docs/model.md §16): position
// and velocity as (16.2) writes them, per unit load mass; attitude and body rate as
// moments [N m per rad, N m per rad/s], (16.3).
struct LoadPoseGains {
  double k_x = 12.0;  // load position, (16.2), as k_y of (16)
  double k_v = 5.0;   // load velocity, (16.2), as k_ẏ of (16)
  // With J_0 ≈ 0.02 kg m² (a 1 kg plate of 0.5 m), sqrt(k_R0/J_0) ≈ 3.2 rad/s, below the
  // links' sqrt(k_q) = 4 rad/s as the position's sqrt(k_x) ≈ 3.5, damped at ζ ≈ 0.8.
  double k_R0 = 0.2;      // load attitude, (16.3)
  double k_Omega0 = 0.1;  // load body rate, (16.3)
  void describe(Archive& a);
};

// The integral terms (docs/model.md §17, after T. Lee, IEEE TCST 2018, (30)–(32)):
// estimates of constant disturbances, part of the state and integrated with the plant,
//   Δ̄̇_y  = h_y (e_ẏ + c_y e_y)            the force on the load, subtracted in F_d,
//   Δ̄̇_R0 = h_R0 (e_Ω0 + c_R0 e_R0)        the moment on a rigid-body load, in M_d,
//   Δ̄̇_i  = h_q q_i × (e_ωi + c_q e_qi)    the force on vehicle i across its link, in u_i,
// each stopping at its bound (anti-windup: the part of the rate that would take the
// estimate beyond it is removed).
// The defaults are tuned on the shipped triangle (0.6 kg, vehicles of 0.755 kg on 1 m
// links, the default gains) and measured in docs/model.md §17: h_y about m_0 k_x/2, h_R0
// about k_R0, h_q about 2 m_i l_i k_q; below about m_i l_i k_q/2 the links' estimates
// leave the load oscillating, above 4 m_i l_i k_q they do too.
struct IntegralGains {
  double h_y = 3.6;   // [N/m], the estimate's rate per unit of e_ẏ + c_y e_y
  double c_y = 1.5;   // [1/s]
  double h_R0 = 0.1;  // [N m/rad] per unit of e_Ω0 + c_R0 e_R0 [rad/s]
  double c_R0 = 1.0;  // [1/s]
  double h_q = 24.0;  // [N s/rad] per unit of e_ω + c_q e_q [rad/s]
  double c_q = 1.5;   // [1/s]
  // |Δ̄_y| and each |Δ̄_i| stay at most `limit` [N], |Δ̄_R0| at most `limit_R0` [N m];
  // 0: the total weight m_T g, and that weight at the farthest attachment point.
  double limit = 0.0, limit_R0 = 0.0;
  // (17.4) The bounds in force, for a total weight m_T g and the farthest attachment
  // point at `reach` [m] from the load's centre of mass.
  double force_bound(double weight) const { return limit > 0.0 ? limit : weight; }
  double moment_bound(double weight, double reach) const {
    return limit_R0 > 0.0 ? limit_R0 : weight * reach;
  }
  void describe(Archive& a, bool rigid_body);
};

// The disturbance observer of a point load (docs/model.md §18): a first-order estimate
// F̂_y of the net external force on the load from the measured state and the commanded
// thrusts, F̂̇_y = bandwidth (F_y - F̂_y) for the model (5), fed forward in F_d as Δ̄_y is.
// Its state, the load's predicted momentum p̂ (18.2), is integrated with the plant.
struct ObserverGains {
  double bandwidth = 0.0;  // [rad/s], 1/time constant of the estimate's first-order response
  void describe(Archive& a);
};

// `controller.allocation` of the rigid-body and the point load's controllers (docs/model.md
// §19): how the desired force (and moment) are distributed over the links.
// pseudo_inverse: the law's own, the minimum-norm distribution (16.4) or the formation's
// (19); qp: the link forces of least norm (rigid body) or nearest the formation's (point
// load) with each link taut (upward component ≥ T_min), below T_max, inside a cone of
// half-angle max_angle about the vertical and within its vehicle's thrust, solved at
// every update (19.1)–(19.6), (19.16).
enum class AllocationMethod { pseudo_inverse, qp };
struct AllocationConfig {
  AllocationMethod method = AllocationMethod::pseudo_inverse;
  double tension_min = 0.0;  // T_min [N]: the least upward component of each link force
  double tension_max = 0.0;  // T_max [N]: the largest |μ_i|; 0: none (needs max_angle)
  double max_angle = 0.0;    // θ [deg]: the cone about the vertical; 0: none
  double separation = 0.0;   // r [m]: the least distance between desired vehicle positions; 0: none
  double smoothing = 0.0;    // s ≥ 0: weight of |μ̄ − μ̄_prev|² against |μ̄|²
  bool warm_start = true;    // start each solve from the last active set
  // τ [N²] > 0: the log-barrier allocation (19.10) in place of the QP's, C∞ in the state
  // and strictly inside every bound; 0: none (the QP (19.1)). qp only.
  double barrier = 0.0;
  bool qp() const { return method == AllocationMethod::qp; }
  void describe(Archive& a);
};

// relative (17)–(19) and inertial (20)–(22): the point load's formation laws; rigid_body:
// the full-pose law of a rigid-body load (docs/model.md §16), which sets q_id itself.
enum class Formation { relative, inertial, rigid_body };
// full: thrust along -R_i e3 with attitude control (27)–(30); simplified: u_i (26)
// applied directly as the thrust vector, attitude not controlled (Section III-B).
enum class AttitudeModel { full, simplified };
// exact: ω̇_id, Ω_ci, Ω̇_ci as exact time derivatives (docs/model.md); none: ω̇_id dropped
// and Ω_ci = Ω̇_ci = 0, for comparison.
enum class Feedforward { exact, none };

struct ControllerConfig {
  Formation formation = Formation::relative;
  AttitudeModel model = AttitudeModel::full;
  Feedforward feedforward = Feedforward::exact;
  Gains gains;
  LoadPoseGains load_gains;  // rigid_body only; k_y, k_ydot of `gains` unused there
  // The integral terms, off unless has_integral (the paper's law: no controller states).
  bool has_integral = false;
  IntegralGains integral;
  // The disturbance observer (§18), off unless has_observer; point loads only.
  bool has_observer = false;
  ObserverGains observer;
  // The distribution of F_d (and M_d) over the links (§19); absent: (16.4), (19) or (21).
  bool has_allocation = false;
  AllocationConfig allocation;
  // rigid_body: the load's desired attitude R_0d(t) comes with the reference
  // (Reference::attitude, docs/model.md (16.8)). With exact feedforward, (16.3) takes its
  // term J_0 R_0ᵀR_0d Ω̇_0d = ψ̈ J_0 R_0ᵀe3; false drops that term alone, to compare.
  bool yaw_acceleration = true;
  // Relative mode: r_id, unit, one per vehicle, with r_1d·e2 = 0, Σr_id ∥ +e3 (10) and
  // r_id·e3 ≠ 0 (11); s_d, the heading of link 1 (unused for n = 1).
  std::vector<Vec3> r_d;
  // Or a formation changing in time: r_id(t) reaches entry k's directions at its time,
  // moving from entry k - 1's along each link's geodesic with the rest-to-rest law
  // (docs/references.md, "Formations in time"); r_d is then entry 1's. Empty: constant.
  std::vector<TimedDirections> r_d_schedule;
  Vec3 s_d = e1;
  // s_d(t) turns about e3 at this rate [rad/s] (0: constant), turning the formation.
  double s_d_rate = 0.0;
  // Inertial mode (n ≥ 3): q_id(0), unit, one per vehicle; q_id(t) turns about e3 at
  // q_d_rate [rad/s] (0: constant).
  std::vector<Vec3> q_d;
  double q_d_rate = 0.0;
  // Vehicles below the load (Remark 2): q_id → -q_id. One flag per vehicle, or empty.
  std::vector<bool> inverted;
  // Desired first body axis b_1i(0), one per vehicle; turns about e3 at b1_rate.
  std::vector<Vec3> b1;
  double b1_rate = 0.0;
  // b > 0: e_y enters (16) as σ(e_y) = e_y / sqrt(1 + |e_y|²/b²), |σ| < b, which leaves
  // the paper's law (docs/references.md, "A bounded load error"); 0: the paper's (16).
  double error_bound = 0.0;
  // vehicles[i].gains: empty, or one per vehicle (an entry with nothing given: the
  // vehicle takes what `gains` gives it).
  std::vector<VehicleGains> vehicle_gains;
};

// The blocks of the controller's own states (FactorBlock::controller) for n vehicles:
// with integral terms "integral" (Δ̄_y, and Δ̄_R0 for a rigid-body load) and
// "integral_links" (Δ̄_i per vehicle); with the observer "observer" (p̂ of §18); in this
// order, which is that of Inputs::rates. None for the paper's law.
std::vector<FactorBlock> controller_blocks(const ControllerConfig& c, std::size_t n);
// The attitude gains one vehicle flies with, and where they come from.
struct AttitudeGains {
  double k_R = 0.0, k_Omega = 0.0;  // as `gains` takes them: divided by ε², ε in (30)
  // The key they come from: "controller.gains", "controller.gains.attitude",
  // "vehicles.2.gains", "vehicles.2.gains.attitude" (or a mix, k_R from one, k_Omega
  // from the other: "vehicles.2.gains.k_R, controller.gains").
  std::string source;
  bool sized = false;      // from natural_frequency and damping
  bool automatic = false;  // natural_frequency: auto
  double natural_frequency = 0.0, damping = 0.0;  // ω_n [rad/s], ζ, when sized
  double J_max = 0.0;           // [kg m²], the largest eigenvalue of J_i
  double hover_thrust = 0.0, largest_moment = 0.0;  // f_h [N], M_h [N m], when automatic
};

// What `auto` sizes a vehicle with: the moment its rotors make with no rotor reaching a
// limit at every thrust from that (29) commands at a 30° error at rest, f_h cos 30°, to
// its hover thrust f_h = (m_i + m_load/n) g (its weight and an even share of the load's):
// M_h = min(Rotors::largest_moment_at(f_h), largest_moment_at(f_h cos 30°)).
struct VehicleAuthority {
  bool rotors = false;
  double hover_thrust = 0.0;  // f_h [N]
  double moment = 0.0;        // M_h [N m]; 0 when f_h/4 or f_h cos 30°/4 is not within the limits
};
VehicleAuthority authority(const RotorParameters* rotors, double m_i, double m_load,
                           std::size_t n, double g);

// Each vehicle's k_R, k_Omega under `c` (vehicles[i].gains first, then c.gains), sized
// from J[i] and, for `auto`, authority[i]. Throws SpecError naming the key when `auto`
// meets a vehicle without rotors, or rotors that cannot hold its hover thrust.
std::vector<AttitudeGains> attitude_gains(const ControllerConfig& c, const std::vector<Mat3>& J,
                                          const std::vector<VehicleAuthority>& authority);

// Throws SpecError (a std::invalid_argument) with the key of the `controller:` section
// it concerns ("formation.2", "gains.k_q", "type"; vehicles numbered from 1): sizes not
// n, non-unit vectors, (10) or (11) violated, n < 3 in inertial mode, non-positive gains.
void validate(const ControllerConfig& c, std::size_t n);

// The checks validate() makes, one by one, for the scenario reader to run where the
// values are read.
void check_inertial_size(std::size_t n);
void check_relative_formation(const std::vector<Vec3>& r_d);  // (10), (11)
// Times from 0, increasing; every entry, and every instant of every change, with (10),
// (11) (the keys name the entry: formation.2.directions.3).
void check_formation_schedule(const std::vector<TimedDirections>& schedule);
// r_id(t) of a schedule, and its Taylor coefficients to order `order` in c (c[k] =
// r^(k)/k!), per vehicle.
void formation_at(const std::vector<TimedDirections>& schedule, double t, int order,
                  std::vector<std::array<Vec3, 8>>& c);
void check_inertial_formation(const std::vector<Vec3>& q_d);  // three independent
// A zero-order hold of `rate` Hz needs a period of a whole number of steps of `step` s.
void check_rate(double rate, double step);
// A point load's allocation with method qp (docs/model.md §19, "The point load"): no
// vehicle inverted, and separation only with a heading and formation fixed in time.
void check_point_allocation(const ControllerConfig& c);
// The rigid-body controller's attachment points ρ_i: at least three not on a line, so
// that P of (16.4) has rank 6 and the links can give any force and moment; the key names
// the last vehicle's attachment ("vehicles.3.attachment").
void check_attachments(const std::vector<Vec3>& rho);

// The law cannot be evaluated at this state: (17) s_d ∥ F_d or F_d = 0, (21) S Sᵀ
// singular, (27) u_i = 0, (28) b_1i ∥ b_3i. The message names the vehicle.
class ControlSingularity : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The law's terms stopped being finite: the state has run so far from the reference
// that the closed loop is diverging (a failure of the run, not of the law's geometry).
class ControlOverflow : public ControlSingularity {
 public:
  using ControlSingularity::ControlSingularity;
};

}  // namespace multilift

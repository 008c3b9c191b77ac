#pragma once
// Rotors: what a vehicle's four rotors can do with what its controller commands
// (docs/model.md §8). Rotor k sits at r_k = d (cos α_k, sin α_k, 0) in the body frame (α_k
// from b1 toward b2) and pushes T_k ≥ 0 along -b3; with the reaction torque s_k c_τ T_k
// about b3,
//
//   f = Σ T_k,   M = Σ T_k (d (-sin α_k, cos α_k, 0) + s_k c_τ e3):   (f, M) = A T.
//
// Layout x: α = 45°, 135°, 225°, 315°; layout plus: 0°, 90°, 180°, 270°; spins s =
// +1, -1, +1, -1 for rotors 1..4. The mixer inverts A within the rotors' limits, giving up
// yaw first; a first-order lag Ṫ_k = (T_c,k - T_k)/τ then makes the thrusts a state.
#include <Eigen/Core>
#include <array>

#include "multilift/geometry/types.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

struct RotorParameters {
  enum class Layout { x, plus };
  Layout layout = Layout::x;
  double arm_length = 0.2;            // d [m]
  double thrust_min = 0.0;            // per rotor [N]
  double thrust_max = 6.0;            // per rotor [N]
  double torque_coefficient = 0.016;  // c_τ [m]: yaw torque per newton of thrust
  double time_constant = 0.0;         // τ [s]: first-order motor lag; 0 for none
  // `vehicles[i].rotors` in a scenario.
  void describe(Archive& a);
};

// The result of mixing a command.
struct Mix {
  Vec4 T = Vec4::Zero();  // rotor thrusts, each in [thrust_min, thrust_max]
  double f = 0.0;         // the thrust and moment they give, A T
  Vec3 M = Vec3::Zero();
  bool saturated = false;  // a rotor at a limit, or the command reduced to fit
};

class Rotors {
 public:
  // Throws std::invalid_argument if the parameters are not physical (d > 0, c_τ ≥ 0,
  // 0 ≤ thrust_min < thrust_max, τ ≥ 0, all finite).
  explicit Rotors(const RotorParameters& p);

  const RotorParameters& parameters() const { return p_; }
  bool lagged() const { return p_.time_constant > 0.0; }
  // A and its inverse.
  const Mat4& allocation() const { return A_; }
  const Mat4& inverse() const { return A_inv_; }

  // The rotor thrusts for the command (f, M): A⁻¹ (f, M) when that is within the limits.
  // Otherwise (docs/model.md §8), yaw is given up first, and roll and pitch are kept
  // before thrust as long as they can be: if the roll and pitch moments fit between
  // the limits at some collective thrust, they are kept whole and the thrust per rotor
  // moves as little as needed; if their spread alone exceeds the range, the thrust is
  // clamped to [4 T_min, 4 T_max] and they are scaled down by the largest factor that
  // fits around it. Yaw is then added by the largest fraction (0 to 1) that fits.
  Mix mix(double f, const Vec3& M) const;
  // The thrust and moment of the rotor thrusts T, A T.
  void unmix(const Vec4& T, double& f, Vec3& M) const;
  // The largest |M| any rotor thrusts within the limits make, at any collective thrust:
  // max |A_M T| over T_k in [thrust_min, thrust_max] (A_M: the moment rows of A). The
  // moments make a zonotope, the image of that box, and a convex function such as the
  // norm is largest at one of its corners, so this is the largest over the 16 corners
  // T_k in {thrust_min, thrust_max}. A command above it cannot be made in any direction.
  double largest_moment() const { return largest_moment_; }
  // The largest |M| with every rotor within its limits and none moved further from f/4
  // than the nearer limit, d = min(thrust_max - f/4, f/4 - thrust_min): the moments of
  // the box f/4 ± d, the limits' box scaled by 2d/(thrust_max - thrust_min) about even
  // thrusts (which make no moment in either layout), so largest_moment() scaled so;
  // 0 when f/4 is not within the limits.
  double largest_moment_at(double f) const;

 private:
  RotorParameters p_;
  Mat4 A_, A_inv_;
  double largest_moment_ = 0.0;
};

}  // namespace multilift

#pragma once
// References a user flies: transfers, waypoints and closed curves, each with y_d
// continuous in its derivatives to order 6 at every instant, t = 0 and every knot
// included, as the exact feedforward needs (docs/references.md).
#include <array>
#include <vector>

#include "multilift/reference/reference.hpp"

namespace multilift {

// The rest-to-rest time law s(τ) = τ⁷ Σ_{k=0}^{6} C(6+k, k) (1-τ)^k on [0, 1] (degree
// 13, s(0) = 0, s(1) = 1, derivatives 1..6 zero at both ends), 0 before and 1 after:
// d[k] = s^(k)(τ), k = 0..order.
void rest_to_rest(double tau, int order, double* d);

// Taylor coefficients (c[k] = f^(k)/k!, k = 0..order) of sin φ and cos φ from those of
// φ, by k S_k = Σ_{j=1}^{k} j φ_j C_{k-j} and k C_k = -Σ_{j=1}^{k} j φ_j S_{k-j}.
void sin_cos_series(const double* phi, int order, double* s, double* c);

// From `start` to `to` along s((t - t0)/T), then at rest at `to`; with `back`, after
// `hold` seconds there, back to `start` in the same way and at rest there.
class TransferReference final : public Reference {
 public:
  TransferReference(const Vec3& start, const Vec3& to, double t0, double T, bool back, double hold);
  void evaluate(double t, int order, Vec3* d) const override;

 private:
  Vec3 start_, to_;
  double t0_, T_, back_at_;  // back_at_: start of the way back, +inf without
};

// Through points P_0..P_m at times t_0 = 0 < ... < t_m, with y_d(t_j) = P_j: on each
// [t_j, t_j+1] a polynomial, the spline that minimises ∫ |y_d⁽ⁿ⁾|² dt (docs/references.md,
// "waypoints"), at rest at P_0 before t_0 and at P_m after t_m.
//  - Minimize::snap, n = 4 (minimum snap): the spline p of degree 7, at rest at both ends
//    to order 3 only (derivatives 1..3 zero, 4..6 free), continuous to order 6 at the
//    interior knots; flown on the time law y_d(t) = p(σ(t)) (W3), σ the identity but in
//    the first and last legs, where it brings ẏ_d to rest with derivatives 1..6 of y_d
//    zero at t_0 and t_m, keeps every knot's time, and joins the identity C⁶. No
//    velocities.
//  - Minimize::order7, n = 7: degree 13, at rest at both ends to order 6 and, where
//    given, ẏ_d(t_j) = V_j; continuous to order 12 at the knots (to 11 where a velocity
//    is given); no time law (σ(t) = t).
class WaypointReference final : public Reference {
 public:
  enum class Minimize { snap, order7 };
  // Throws std::invalid_argument for fewer than two points, times that do not increase,
  // velocities of another count or not zero at the ends, or velocities with snap.
  WaypointReference(Minimize minimize, std::vector<Vec3> points, std::vector<double> times,
                    std::vector<Vec3> velocities = {});
  void evaluate(double t, int order, Vec3* d) const override;
  const std::vector<double>& times() const { return times_; }
  const std::vector<Vec3>& points() const { return points_; }

  // The largest |ẏ_d| over [t_0, t_m] and where: 64 samples a leg, the best refined by
  // golden-section search to a relative 1e-12 in t (|ẏ_d| is flat at its maximum, so
  // the speed is far closer still).
  struct Peak {
    double value, t;
  };
  Peak max_speed() const;
  // How far y_d gets from the points' axis-aligned bounding box (0 inside it): the
  // distance, its time and the point of y_d there, from 256 samples a leg.
  struct Excursion {
    double distance, t;
    Vec3 at;
  };
  Excursion box_excursion() const;

  // σ(t) and its derivatives 1..6 (d[0..6]) of the time law (W3) at t in [t_0, t_m]
  // (the identity with order7, and in the middle legs).
  void time_law(double t, double* d) const;
  // The spline p itself, without the time law, and its derivatives 0..order at t (at
  // rest outside [t_0, t_m]); the same as evaluate() with order7. y_d(t) = p(σ(t)).
  void spline(double t, int order, Vec3* d) const;

 private:
  std::vector<Vec3> points_;
  std::vector<double> times_;
  // The lengths of the time law's ramps at t_0 and t_m (W3): the first and last legs'
  // durations, half of the only leg's for two points; 0 with order7 (no time law).
  double ramp_first_ = 0.0, ramp_last_ = 0.0;
  int size_;  // coefficients per axis and segment: 8 (snap) or 14 (order7)
  // Per segment the coefficients of each axis in u = 2 (t - t_j)/T_j - 1, the first
  // size_ of them used.
  std::vector<std::array<Vec3, 14>> coefficients_;
};

// A closed curve flown at the phase rate ω, reached from rest: the phase φ(t) has
// φ̇ = ω s(t/ramp) over the first `ramp` seconds, then ω, so that every derivative of
// y_d is continuous at t = 0 (at rest before) and at t = ramp. u, v span the plane
// normal to `normal` (u the unit projection of e1, or of e2 if normal is along e1,
// v = normal × u).
class CurveReference final : public Reference {
 public:
  enum class Shape {
    circle,      // start - r u + r (cos φ u + sin φ v)
    lemniscate,  // start + a sin φ u + (a/2) sin 2φ v (Gerono's figure-eight)
    helix,       // the circle, and -climb_rate φ/ω along normal
  };
  CurveReference(Shape shape, const Vec3& start, const Vec3& normal, double size,
                 double angular_rate, double ramp, double climb_rate = 0.0);
  void evaluate(double t, int order, Vec3* d) const override;

 private:
  // φ^(k)(t), k = 0..order.
  void phase(double t, int order, double* phi) const;
  Shape shape_;
  Vec3 start_, n_, u_, v_;
  double size_, omega_, ramp_, climb_;
};

}  // namespace multilift

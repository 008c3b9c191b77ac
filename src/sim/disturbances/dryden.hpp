#pragma once
// Dryden turbulence (MIL-F-8785C; docs/model.md §9): three independent gust
// components, u along the mean wind, v across it, w vertical, as a frozen field advected
// past the vehicle at speed V (Taylor's hypothesis), so that the spatial spectra become
// spectra in temporal frequency ω [rad/s]. The one-sided PSDs, each integrating over
// [0, ∞) to σ², are
//
//   Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)
//   Φ_v(ω) = σ_v² (L_v / (π V)) (1 + 3 (L_v ω / V)²) / (1 + (L_v ω / V)²)²   (w likewise)
//
// realised by the forming filters driven by white noise of unit intensity,
//
//   H_u(s) = σ_u √(2T_u) / (1 + T_u s),   H_v(s) = σ_v √T_v (1 + √3 T_v s) / (1 + T_v s)²,
//
// with T = L / V (the output variance (1/π)∫_0^∞ |H(jω)|² dω is then σ²).
//
// The filters are discretised exactly on a fixed grid t_k = kΔ of their own, so the
// samples do not depend on the integrator's step: u is the Gauss–Markov recursion
// x_{k+1} = a x_k + σ_u √(1 − a²) n_k with a = e^{−Δ/T_u}; v and w are a two-state
// realisation with transition e^{AΔ} and the exact discrete noise covariance
// Q_d = ∫_0^Δ e^{As} B Bᵀ e^{Aᵀs} ds (both in closed form, dryden.cpp). The filters
// start from their stationary distribution, so the process is stationary from t = 0.
// Between grid points the samples are joined by Catmull–Rom cubics (C¹), which keep the
// forcing smooth enough for the higher-order integrators.
//
// The noise is counter-based (multilift/sim/random.hpp, streams 0 to 5 of the seed; see
// dryden.cpp), so a sample is a pure function of (parameters, t) whatever the order of the
// queries.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "multilift/geometry/types.hpp"

namespace multilift {

struct DrydenParameters {
  Vec3 sigma = Vec3::Zero();         // σ_u, σ_v, σ_w [m/s]
  Vec3 scale_length = Vec3::Ones();  // L_u, L_v, L_w [m], > 0
  double airspeed = 1.0;             // V [m/s], > 0
  double grid_step = 0.01;           // Δ [s], > 0
  std::uint64_t seed = 0;
};

enum class TurbulenceIntensity { light, moderate, severe };

// σ and L of MIL-F-8785C at low altitude, h = altitude [m] above ground. The wind at
// 20 ft, W20, is 15, 30 and 45 knots for light, moderate and severe turbulence, and, with
// h in feet,
//   σ_w = 0.1 W20,  σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4,
//   L_w = h,        L_u = L_v = h / (0.177 + 0.000823 h)^1.2.
// The scale lengths vanish at the ground, so h is taken as at least 10 ft (3.048 m): a
// vehicle on or near the ground sees the turbulence of 10 ft rather than a degenerate
// filter. Throws std::invalid_argument for a negative or non-finite altitude and above
// 1000 ft (304.8 m), where the low-altitude model does not apply.
void dryden_low_altitude(TurbulenceIntensity intensity, double altitude, Vec3& sigma,
                         Vec3& scale_length);

class DrydenTurbulence {
 public:
  // Throws std::invalid_argument for a non-finite or negative σ, and for a non-finite or
  // non-positive L, V or Δ.
  explicit DrydenTurbulence(const DrydenParameters& p);

  // The turbulence (u, v, w) at t >= 0 [m/s]. Never allocates: it is called at every
  // integrator stage. Queries are cheapest in non-decreasing time; one that needs a grid
  // point older than the ring holds (1024 points back) replays the filters from t = 0,
  // which is slow but gives the same value. Throws std::invalid_argument for a negative or
  // non-finite t.
  Vec3 at(double t);
  // The exact sample at grid point k, t = kΔ.
  Vec3 grid_value(std::size_t k);
  // Back to t = 0 (the same realisation again).
  void reset();
  const DrydenParameters& parameters() const { return p_; }

  // The analytic one-sided PSDs above [(m/s)² / (rad/s)].
  static double psd_u(double sigma, double L, double V, double omega);
  static double psd_vw(double sigma, double L, double V, double omega);

 private:
  // The exact one-step map of the two-state filter of v or w (dryden.cpp).
  struct SecondOrder {
    double decay = 0.0;                      // e^{−Δ/T}
    double coupling = 0.0;                   // (Δ/T) e^{−Δ/T}
    double l11 = 0.0, l21 = 0.0, l22 = 0.0;  // chol(Q_d)
    double c1 = 0.0, c2 = 0.0;               // the output row C
  };

  // Grid points are numbered from j = 0 at t = −Δ, one before t = 0, so that every
  // interval of t >= 0, the first included, has the central tangents of Catmull–Rom.
  void restart();
  void advance();
  // Makes the ring hold grid points lo..hi (hi − lo < the ring's size).
  void ensure(std::uint64_t lo, std::uint64_t hi);
  const Vec3& held(std::uint64_t j) const { return ring_[j & (ring_.size() - 1)]; }

  DrydenParameters p_;
  double u_decay_ = 0.0, u_gain_ = 0.0;
  SecondOrder v_, w_;
  // The filters' state at grid point newest_.
  double xu_ = 0.0, xv_[2] = {0.0, 0.0}, xw_[2] = {0.0, 0.0};
  std::uint64_t newest_ = 0;
  std::vector<Vec3> ring_;
};

}  // namespace multilift

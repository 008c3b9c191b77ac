#pragma once
// Shared fixtures for the physics tests: heterogeneous models and states on the
// manifold, built from fixed seeds so that every run checks the same numbers.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <type_traits>
#include <utility>
#include <vector>

#include "multilift/geometry/so3.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/sim/closed_loop.hpp"
#include "multilift/sim/disturbance.hpp"

namespace multilift::testing {

// Three draws as a vector, in a fixed order: the arguments of Vec3(U(rng), U(rng),
// U(rng)) are evaluated in an order the compiler chooses (GCC from the last, clang from
// the first), which would give each compiler other test problems. The order is GCC's,
// the one these tests were first measured with: z, then y, then x.
template <class Draw>
Vec3 draw3(Draw&& draw, double scale_z = 1.0) {
  const double z = scale_z * draw(), y = draw(), x = draw();
  return Vec3(x, y, z);
}

// n vehicles with different masses, link lengths and full (non-diagonal) inertias.
inline Model heterogeneous_model(std::size_t n, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  ModelParameters p;
  p.m_y = 0.4;
  p.g = 9.81;
  for (std::size_t i = 0; i < n; ++i) {
    VehicleParameters v;
    v.m = 0.755 + 0.2 * U(rng);
    v.l = 0.8 + 0.3 * U(rng);
    const Mat3 Q = exp_so3(draw3([&] { return U(rng); }));
    v.J = Q * Vec3(0.0820, 0.0845, 0.1377).asDiagonal() * Q.transpose();
    v.J = 0.5 * (v.J + v.J.transpose()).eval();
    p.vehicles.push_back(v);
  }
  return Model(p);
}

// Links spread around the downward vertical and spinning, bodies tumbling; rates in
// rad/s scaled by `rate`.
inline State spinning_state(std::size_t n, double rate = 1.0, unsigned seed = 2) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  State x(n);
  x.y() = Vec3(1.0, 0.0, 0.0);
  x.y_dot() = Vec3(0.3, -0.2, 0.1);
  for (std::size_t i = 0; i < n; ++i) {
    x.q(i) = (e3 + 0.8 * draw3([&] { return U(rng); }, 0.3)).normalized();
    const Vec3 w = rate * 2.0 * draw3([&] { return U(rng); });
    x.omega(i) = w - x.q(i).dot(w) * x.q(i);
    x.R(i) = exp_so3(draw3([&] { return U(rng); }));
    x.Omega(i) = rate * 3.0 * draw3([&] { return U(rng); });
  }
  return x;
}

// Inputs and external forces that are not in balance: thrust, moments and external
// forces all non-zero.
struct Busy {
  Inputs u;
  ExternalForces F;
};
inline Busy busy_inputs(const Model& model, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Busy b{Inputs(model.n()), ExternalForces(model.n())};
  b.F.load = 0.3 * draw3([&] { return U(rng); });
  for (std::size_t i = 0; i < model.n(); ++i) {
    b.u.vehicles[i].f = (model.m(i) + model.m_y() / model.n()) * model.g() * (1.0 + 0.2 * U(rng));
    b.u.vehicles[i].M = 0.02 * draw3([&] { return U(rng); });
    b.F.vehicles[i] = 0.2 * draw3([&] { return U(rng); });
  }
  return b;
}

class ConstantInputs final : public InputSource {
 public:
  explicit ConstantInputs(Inputs u) : u_(std::move(u)) {}
  void evaluate(double, const State&, Inputs& u) override { u = u_; }

 private:
  Inputs u_;
};

// The closed loop of constant inputs and constant external forces.
struct ConstantLoop {
  ConstantInputs inputs;
  DisturbancePipeline forces;
  ClosedLoop field;
  ConstantLoop(const Model& model, Inputs u, const ExternalForces& F = {})
      : inputs(std::move(u)), forces(model.n()), field(model, inputs, &forces) {
    if (!F.vehicles.empty()) forces.add(std::make_unique<ConstantForces>(F.load, F.vehicles));
  }
  explicit ConstantLoop(const Model& model, const Busy& b) : ConstantLoop(model, b.u, b.F) {}
};

// Embedded distance between two states, summed over every coordinate.
inline double distance(const State& a, const State& b) {
  double d = (a.y() - b.y()).norm() + (a.y_dot() - b.y_dot()).norm();
  for (std::size_t i = 0; i < a.n(); ++i)
    d += (a.q(i) - b.q(i)).norm() + (a.omega(i) - b.omega(i)).norm() + (a.R(i) - b.R(i)).norm() +
         (a.Omega(i) - b.Omega(i)).norm();
  return d;
}

inline State integrate(const Model& model, const State& x0, VectorField& field,
                       const std::string& method, double h, std::size_t steps) {
  auto integ = make_integrator(method, model.space_ptr());
  State x = x0;
  for (std::size_t k = 0; k < steps; ++k) integ->step(static_cast<double>(k) * h, h, x, field);
  return x;
}

// The full law's outputs at t0 + (j - 2) Δ, j = 0..4, Δ = per_delta h, along the closed
// loop of `loop` (the simplified law, whose derivatives the full law feeds forward)
// integrated by rkmk4 at step h from x: the samples of a central difference.
inline std::vector<ControlOutput> outputs_around(const Model& model, GeometricController& loop,
                                                 GeometricController& full, State x, double h,
                                                 double t0, int per_delta) {
  ClosedLoop closed(model, loop);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  const int k0 = static_cast<int>(std::lround(t0 / h));
  std::vector<ControlOutput> out(5);
  for (int k = 0; k <= k0 + 2 * per_delta; ++k) {
    const int offset = k - k0;
    if (offset % per_delta == 0 && std::abs(offset) <= 2 * per_delta)
      full.compute(k * h, x, out[offset / per_delta + 2]);
    integ->step(k * h, h, x, closed);
  }
  return out;
}

// 4th-order central difference from samples at t - 2Δ, t - Δ, t + Δ, t + 2Δ.
template <class T>
T central(const T& m2, const T& m1, const T& p1, const T& p2, double delta) {
  return (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * delta);
}

// |a - b| relative to |b|, or absolute below 1.
inline double relative_difference(const Vec3& a, const Vec3& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

// The largest relative difference between what two laws give one vehicle: q_id, ω_id,
// ω̇_id, μ_i, u_i, M_i, Ω̇_ci and f_i (the allocations' "no bound active" comparisons, §19).
inline double largest_difference(const VehicleControl& a, const VehicleControl& b) {
  double worst = std::abs(b.f - a.f) / std::max(1.0, std::abs(a.f));
  for (const auto& [p, q] : {std::pair{a.q_d, b.q_d}, std::pair{a.omega_d, b.omega_d},
                             std::pair{a.omega_d_dot, b.omega_d_dot}, std::pair{a.mu, b.mu},
                             std::pair{a.u, b.u}, std::pair{a.M, b.M},
                             std::pair{a.Omega_c_dot, b.Omega_c_dot}})
    worst = std::max(worst, relative_difference(q, p));
  return worst;
}

// How far vehicle i's fed-forward derivatives (docs/model.md §16) are, relatively, from
// central differences of the five outputs of outputs_around at step Δ: ω_id against
// q_id × q̇_id, ω̇_id, Ω_ci against (R_ciᵀ Ṙ_ci)^∨, and Ω̇_ci.
struct FeedforwardDifferences {
  double omega_d, omega_d_dot, Omega_c, Omega_c_dot;
  double largest() const { return std::max({omega_d, omega_d_dot, Omega_c, Omega_c_dot}); }
};

inline FeedforwardDifferences feedforward_differences(const std::vector<ControlOutput>& out,
                                                      std::size_t i, double delta) {
  const auto pick = [&](auto member) {
    return std::array<Vec3, 5>{member(out[0].vehicles[i]), member(out[1].vehicles[i]),
                               member(out[2].vehicles[i]), member(out[3].vehicles[i]),
                               member(out[4].vehicles[i])};
  };
  const auto q_d = pick([](const VehicleControl& v) { return v.q_d; });
  const auto w_d = pick([](const VehicleControl& v) { return v.omega_d; });
  const auto W_c = pick([](const VehicleControl& v) { return v.Omega_c; });
  const VehicleControl& v = out[2].vehicles[i];
  const Vec3 q_d_dot = central(q_d[0], q_d[1], q_d[3], q_d[4], delta);
  const Mat3 R_c_dot = central(out[0].vehicles[i].R_c, out[1].vehicles[i].R_c,
                               out[3].vehicles[i].R_c, out[4].vehicles[i].R_c, delta);
  const Mat3 skew = v.R_c.transpose() * R_c_dot;
  return {relative_difference(v.omega_d, v.q_d.cross(q_d_dot)),
          relative_difference(v.omega_d_dot, central(w_d[0], w_d[1], w_d[3], w_d[4], delta)),
          relative_difference(v.Omega_c, vee(0.5 * (skew - skew.transpose()))),
          relative_difference(v.Omega_c_dot, central(W_c[0], W_c[1], W_c[3], W_c[4], delta))};
}

// The coefficients about τ = s of the polynomial Σ_m c_m τ^m: c'_k = Σ_{m ≥ k} C(m, k)
// c_m s^{m−k} (an allocation's inputs moved along a trajectory, re-expanded at a point).
template <class T, std::size_t N>
std::array<T, N> shifted(const std::array<T, N>& c, double s) {
  std::array<T, N> out;
  for (std::size_t k = 0; k < N; ++k) {
    out[k] = 0.0 * c[k];
    for (std::size_t m = k; m < N; ++m) {
      double binom = 1.0;
      for (std::size_t j = 1; j <= k; ++j) binom = binom * static_cast<double>(m - k + j) / j;
      out[k] += binom * std::pow(s, static_cast<double>(m - k)) * c[m];
    }
  }
  return out;
}

// at(s, active) gives a solution's Taylor coefficients 0…3 at τ = s and its active set:
// k c_k(0) against the 4th-order central difference of c_{k−1} over τ = ±Δ, ±2Δ, k = 1…3,
// the largest |k c_k − D c_{k−1}| / max(1, |D c_{k−1}|), where the active set is the same
// non-empty one at the five points; −1 where it is not.
template <class At>
double coefficient_differences(At&& at, double delta) {
  std::vector<int> a0, a;
  const auto c0 = at(0.0, a0);
  bool same = !a0.empty();
  std::array<decltype(at(0.0, a)), 4> around;
  const double shifts[4] = {-2 * delta, -delta, delta, 2 * delta};
  for (int j = 0; j < 4; ++j) {
    around[j] = at(shifts[j], a);
    same &= a == a0;
  }
  if (!same) return -1.0;
  double worst = 0.0;
  for (int k = 1; k <= 3; ++k) {
    const auto fd = central(around[0][k - 1], around[1][k - 1], around[2][k - 1],
                            around[3][k - 1], delta);
    worst = std::max(worst, (k * c0[k] - fd).norm() / std::max(1.0, fd.norm()));
  }
  return worst;
}

// One pass of the closed loop of `loop` (the simplified law) from x, rkmk4 at step h, and
// around each instant t0 = j·every·h, j = 1 … count: the full law's outputs at t0 + (m − 2)Δ,
// m = 0 … 4, Δ = per_delta·h (the samples of feedforward_differences), and whether
// key(x, o), or key(t, x, o), computed at every step of t0 ± window steps, kept one value
// there; then
// at(outputs, same, key at t0 − window·h) once per instant. The tests of the allocations
// (§19) check the feedforward where their active set holds.
template <class Key, class At>
void around_instants(const Model& model, GeometricController& loop, GeometricController& full,
                     State x, double h, int per_delta, int window, int every, int count,
                     Key&& key, At&& at) {
  ClosedLoop closed(model, loop);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  std::vector<ControlOutput> out(5);
  ControlOutput o;
  std::vector<int> first, now;
  bool same = true;
  for (int k = 0; k <= count * every + window; ++k) {
    const int k0 = (k + every / 2) / every * every;  // the nearest t0
    const int offset = k - k0;
    if (k0 > 0 && std::abs(offset) <= window) {
      full.compute(k * h, x, o);
      if (offset % per_delta == 0 && std::abs(offset) <= 2 * per_delta)
        out[offset / per_delta + 2] = o;
      if constexpr (std::is_invocable_v<Key&, double, const State&, const ControlOutput&>)
        now = key(k * h, x, o);
      else
        now = key(x, o);
      if (offset == -window) first = now, same = true;
      same &= now == first;
      if (offset == window) at(out, same, first);
    }
    integ->step(k * h, h, x, closed);
  }
}

// The feedforward of the law c with an allocation (§19) against finite differences:
// ω_id, ω̇_id, Ω_ci, Ω̇_ci of the full law along the closed loop of its simplified model
// from x0 (rkmk4 at h = 5e-5 s, Δ = 1e-4 s: truncation Δ⁴-small and the integrator's error
// below it), at the instants t0 = j·every, j = 1 … count, those for which take(same, n)
// holds, n the inequalities in effect (alloc_active) at t0 − 5 ms and `same` whether that
// held throughout t0 ± 5 ms. The largest relative difference, the instants checked and
// those with a bound in effect.
struct AllocationFeedforward {
  int checked = 0, binding = 0;
  double worst = 0.0;
};
template <class Take>
AllocationFeedforward allocation_feedforward(const Model& model, ControllerConfig c,
                                             std::shared_ptr<const Reference> reference,
                                             const State& x0, double every, int count,
                                             Take&& take) {
  c.model = AttitudeModel::simplified;
  ControllerConfig c_full = c;
  c_full.model = AttitudeModel::full;
  GeometricController loop(model, c, reference), full(model, c_full, reference);
  const int per_delta = 2, window = 100;
  const double h = 5e-5, delta = per_delta * h;
  AllocationFeedforward r;
  around_instants(model, loop, full, x0, h, per_delta, window,
                  static_cast<int>(std::lround(every / h)), count,
                  [](const State&, const ControlOutput& o) { return std::vector<int>{o.alloc_active}; },
                  [&](const std::vector<ControlOutput>& out, bool same, const std::vector<int>& n) {
                    if (!take(same, n[0])) return;
                    ++r.checked;
                    r.binding += n[0] > 0;
                    for (std::size_t i = 0; i < out[0].vehicles.size(); ++i)
                      r.worst = std::max(r.worst, feedforward_differences(out, i, delta).largest());
                  });
  return r;
}

}  // namespace multilift::testing

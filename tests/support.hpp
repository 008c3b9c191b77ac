#pragma once
// Shared fixtures for the physics tests: heterogeneous models and states on the
// manifold, built from fixed seeds so that every run checks the same numbers.
#include <random>

#include "multilift/geometry/so3.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/model/dynamics.hpp"

namespace multilift::testing {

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
    const Mat3 Q = exp_so3(Vec3(U(rng), U(rng), U(rng)));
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
  x.y = Vec3(1.0, 0.0, 0.0);
  x.y_dot = Vec3(0.3, -0.2, 0.1);
  for (std::size_t i = 0; i < n; ++i) {
    VehicleState& v = x.vehicles[i];
    v.q = (e3 + 0.8 * Vec3(U(rng), U(rng), 0.3 * U(rng))).normalized();
    const Vec3 w = rate * 2.0 * Vec3(U(rng), U(rng), U(rng));
    v.omega = w - v.q.dot(w) * v.q;
    v.R = exp_so3(Vec3(U(rng), U(rng), U(rng)));
    v.Omega = rate * 3.0 * Vec3(U(rng), U(rng), U(rng));
  }
  return x;
}

// Inputs that are not in balance: thrust, moments and external forces all non-zero.
inline Inputs busy_inputs(const Model& model, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Inputs u(model.n());
  u.F_ext_load = 0.3 * Vec3(U(rng), U(rng), U(rng));
  for (std::size_t i = 0; i < model.n(); ++i) {
    u.vehicles[i].f = (model.m(i) + model.m_y() / model.n()) * model.g() * (1.0 + 0.2 * U(rng));
    u.vehicles[i].M = 0.02 * Vec3(U(rng), U(rng), U(rng));
    u.vehicles[i].F_ext = 0.2 * Vec3(U(rng), U(rng), U(rng));
  }
  return u;
}

class ConstantInputs final : public InputSource {
 public:
  explicit ConstantInputs(Inputs u) : u_(std::move(u)) {}
  void evaluate(double, const State&, Inputs& u) override { u = u_; }

 private:
  Inputs u_;
};

// Embedded distance between two states, summed over every coordinate.
inline double distance(const State& a, const State& b) {
  double d = (a.y - b.y).norm() + (a.y_dot - b.y_dot).norm();
  for (std::size_t i = 0; i < a.n(); ++i) {
    const auto &p = a.vehicles[i], &r = b.vehicles[i];
    d += (p.q - r.q).norm() + (p.omega - r.omega).norm() + (p.R - r.R).norm() +
         (p.Omega - r.Omega).norm();
  }
  return d;
}

inline State integrate(const Model& model, const State& x0, InputSource& src,
                       const std::string& method, double h, std::size_t steps) {
  auto integ = make_integrator(method, model);
  State x = x0;
  for (std::size_t k = 0; k < steps; ++k) integ->step(static_cast<double>(k) * h, h, x, src);
  return x;
}

}  // namespace multilift::testing

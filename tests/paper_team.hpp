#pragma once
// The paper's team (Section IV): four vehicles of 0.755 kg on links of 0.6 to 1.0 m
// under a 0.4 kg point load, its initial state, and its relative formation (φ_d = 30°),
// for the controller's tests.
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "multilift/control/controller_config.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift::testing {

inline Vec3 spherical(double theta_deg, double phi_deg) {
  const double th = theta_deg * std::numbers::pi / 180.0, ph = phi_deg * std::numbers::pi / 180.0;
  return {std::cos(th) * std::sin(ph), std::sin(th) * std::sin(ph), std::cos(ph)};
}

// The paper's vehicles, with the state's room for the controller's states of `blocks`
// (controller_blocks).
inline Model paper_model(std::size_t n, std::vector<FactorBlock> blocks = {}) {
  ModelParameters p;
  p.controller_blocks = std::move(blocks);
  p.m_y = 0.4;
  const double l[4] = {0.6, 0.8, 0.6, 1.0};
  for (std::size_t i = 0; i < n; ++i)
    p.vehicles.push_back({0.755, Vec3(0.0820, 0.0845, 0.1377).asDiagonal(), l[i % 4], {}, {}});
  return Model(p);
}

inline State paper_initial_state(std::size_t n) {
  State x(n);
  x.y() = Vec3(1, 0, 0);
  for (std::size_t i = 0; i < n; ++i) x.q(i) = spherical(90.0 * i, 80.0);
  return x;
}

inline ControllerConfig relative_config(std::size_t n) {
  ControllerConfig c;
  for (std::size_t i = 0; i < n; ++i) c.r_d.push_back(spherical(90.0 * i, 30.0));
  c.s_d = -e2;
  c.b1.assign(n, -e1);
  return c;
}

}  // namespace multilift::testing

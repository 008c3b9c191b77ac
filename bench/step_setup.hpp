#pragma once
// The open-loop system the step benchmarks advance (bench_step.cpp, bench_versus_plain.cpp).
#include <cmath>
#include <cstddef>

#include "multilift/geometry/so3.hpp"
#include "multilift/model/dynamics.hpp"

namespace multilift::bench {

// The paper's vehicles (Section IV), links spread evenly around the vertical, in
// free fall with near-hover thrust, links and bodies moving.
struct Setup {
  Model model;
  State x0;
  Inputs u;
};

inline Setup make_setup(std::size_t n) {
  ModelParameters p;
  p.m_y = 0.4;
  for (std::size_t i = 0; i < n; ++i)
    p.vehicles.push_back(
        {0.755, Vec3(0.0820, 0.0845, 0.1377).asDiagonal(), 0.6 + 0.1 * (i % 4), {}, {}});
  Setup s{Model(p), State(n), Inputs(n)};
  for (std::size_t i = 0; i < n; ++i) {
    const double theta = 2.0 * 3.141592653589793 * static_cast<double>(i) / static_cast<double>(n);
    s.x0.q(i) = Vec3(std::cos(theta) * 0.5, std::sin(theta) * 0.5, 0.866).normalized();
    s.x0.omega(i) = s.x0.q(i).cross(Vec3(0.3, -0.2, 0.1));
    s.x0.R(i) = exp_so3(Vec3(0.1, -0.05, 0.02));
    s.x0.Omega(i) = Vec3(0.2, -0.1, 0.3);
    s.u.vehicles[i].f = (0.755 + 0.4 / static_cast<double>(n)) * 9.81 / 0.866;
    s.u.vehicles[i].M = Vec3(1e-3, -2e-3, 5e-4);
  }
  return s;
}

}  // namespace multilift::bench

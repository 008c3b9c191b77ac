#pragma once
// A rigid-body load's start far from the reference, shared by the tests of its
// controller and of its force allocation.
#include <cmath>
#include <numbers>

#include "multilift/geometry/so3.hpp"
#include "multilift/model/state.hpp"

namespace multilift::testing {

// Offset by about 0.6 m, moving, the load tilted by 0.5 rad and turning, the links
// leaning out from the vertical by 15° and 5° more for each further vehicle, swinging,
// the vehicles turned.
inline State tilted_start(const Model& model) {
  State x(model.space_ptr());
  x.y() = Vec3(0.4, -0.3, 0.3);
  x.y_dot() = Vec3(-0.2, 0.1, 0.0);
  x.R0() = exp_so3(Vec3(0.3, -0.35, 0.2));
  x.Omega0() = Vec3(0.2, -0.1, 0.3);
  for (std::size_t i = 0; i < model.n(); ++i) {
    const Vec3 out = model.rho(i).normalized();
    const double lean = (15.0 + 5.0 * static_cast<double>(i)) * std::numbers::pi / 180.0;
    x.q(i) = (std::cos(lean) * e3 - std::sin(lean) * out).normalized();
    x.omega(i) = x.q(i).cross(Vec3(0.1, -0.2, 0.1));
    x.R(i) = exp_so3(Vec3(0.1, 0.05 * static_cast<double>(i), -0.1));
  }
  return x;
}

}  // namespace multilift::testing

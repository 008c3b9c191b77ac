#pragma once
// Fixed-size linear-algebra types used throughout multilift. Fixed sizes keep every
// quantity of the model on the stack, so a simulation step never touches the heap.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace multilift {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline const Vec3 e1 = Vec3::UnitX();
inline const Vec3 e2 = Vec3::UnitY();
// e3 points down, along gravity (docs/model.md §1).
inline const Vec3 e3 = Vec3::UnitZ();

}  // namespace multilift

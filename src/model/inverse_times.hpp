#pragma once
// M⁻¹ r for a 3×3 M, with the operations of Eigen's M.inverse() * r in their order
// (cofactors, det = (c00 m00 + c10 m10) + c20 m20, each entry times 1/det, then the
// product: rows 0 and 1 as one packet, (p0 + p1) + p2, row 2 summed in halves,
// p0 + (p1 + p2)), so the numbers are Eigen's to the last bit (test_dynamics). Eigen keeps
// the cofactors in memory and reloads them as 16-byte packets: a load spanning two 8-byte
// stores is not forwarded from them and waits for both, and that took a third of the
// vector field at n = 4. Here the numbers stay in registers. Private to src/model.
#include <cstring>

#include "multilift/geometry/types.hpp"

namespace multilift::detail {

inline Vec3 inverse_times(const Mat3& m, const Vec3& r) {
  const double m00 = m(0, 0), m01 = m(0, 1), m02 = m(0, 2), m10 = m(1, 0), m11 = m(1, 1),
               m12 = m(1, 2), m20 = m(2, 0), m21 = m(2, 1), m22 = m(2, 2);
  const double c00 = m11 * m22 - m12 * m21, c10 = m21 * m02 - m22 * m01,
               c20 = m01 * m12 - m02 * m11;
  const double inv_det = 1.0 / (c00 * m00 + c10 * m10 + c20 * m20);
  const double i00 = c00 * inv_det, i01 = c10 * inv_det, i02 = c20 * inv_det;
  const double i10 = (m12 * m20 - m10 * m22) * inv_det, i11 = (m22 * m00 - m20 * m02) * inv_det,
               i12 = (m02 * m10 - m00 * m12) * inv_det;
  const double i20 = (m10 * m21 - m11 * m20) * inv_det, i21 = (m20 * m01 - m21 * m00) * inv_det,
               i22 = (m00 * m11 - m01 * m10) * inv_det;
  // Rows 0 and 1 in the two lanes of one register, stored at once: the callers' Eigen
  // expressions load them as one packet, which three single stores would make wait.
  typedef double Pair __attribute__((vector_size(16)));
  const Pair xy = Pair{i00, i10} * r[0] + Pair{i01, i11} * r[1] + Pair{i02, i12} * r[2];
  Vec3 out;
  std::memcpy(out.data(), &xy, sizeof xy);
  out[2] = i20 * r[0] + (i21 * r[1] + i22 * r[2]);
  return out;
}

}  // namespace multilift::detail

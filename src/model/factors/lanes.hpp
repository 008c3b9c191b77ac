#pragma once
// L elements of one kernel in the L lanes of a vector register (GCC's vector extension),
// so that a block's action costs one packed operation where it cost L scalar ones. Each
// lane performs the scalar kernel's operations in the scalar kernel's order, and SSE2
// rounds a packed product or sum as it rounds a scalar one: the lanes give the scalar
// code's numbers to the last bit (test_factors:
// BlockActsAsItsElementsAtTheStepsOfAnIntegrator).
#include <cstddef>

namespace multilift::detail {

// GCC takes a vector size only from a constant, not from a template's parameter.
template <std::size_t L>
struct LaneVector;
template <>
struct LaneVector<2> {
  typedef double type __attribute__((vector_size(16)));
};

template <std::size_t L>
struct Lanes {
  using V = typename LaneVector<L>::type;

  // Element l's number at p + l·stride, in lane l.
  static V load(const double* p, std::size_t stride) {
    V v;
    for (std::size_t l = 0; l < L; ++l) v[l] = p[l * stride];
    return v;
  }
  // True if every lane of a comparison's result is true.
  template <class M>
  static bool all(M m) {
    for (std::size_t l = 0; l < L; ++l)
      if (!m[l]) return false;
    return true;
  }

  struct V3 {
    V x, y, z;
  };
  static V3 load3(const double* p, std::size_t stride) {
    return {load(p, stride), load(p + 1, stride), load(p + 2, stride)};
  }
  // Each element's (x, y) in one 16-byte store, then z: the readers load a 3-vector as
  // those two (Eigen's packet and its remainder), and a load that spans two narrower
  // stores is not forwarded from them but waits for both to reach the cache.
  static void store3(const V3& v, double* p, std::size_t stride) {
    typedef double Pair __attribute__((vector_size(16)));
    for (std::size_t l = 0; l < L; ++l) {
      const Pair xy = {v.x[l], v.y[l]};
      __builtin_memcpy(p + l * stride, &xy, sizeof xy);
      p[l * stride + 2] = v.z[l];
    }
  }
  // As Eigen's cross(): (a_y b_z - a_z b_y, a_z b_x - a_x b_z, a_x b_y - a_y b_x).
  static V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  }
  // As Eigen's squaredNorm() of a 3-vector: (x² + y²) + z².
  static V squared_norm(const V3& a) { return a.x * a.x + a.y * a.y + a.z * a.z; }
};

}  // namespace multilift::detail

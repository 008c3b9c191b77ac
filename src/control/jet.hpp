#pragma once
// Truncated Taylor series in time ("jets"): c[k] = x⁽ᵏ⁾(t₀)/k!, k = 0..N. Arithmetic on
// jets gives the exact time derivatives of a formula, to order N, from those of its
// arguments; coefficient k of a result depends only on coefficients ≤ k of the inputs.
// Used for the exact feedforward terms of the controller (docs/model.md, "Feedforward").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <type_traits>
#include <utility>

#include "multilift/geometry/types.hpp"

// The law is built twice (law_kernel.hpp): for pairs of vehicles in SSE2 lanes, and for
// four at a time in AVX lanes (law_avx.cpp, which sets MULTILIFT_LANES to 4). Each build
// has its own namespace, so that no function of one is taken for the other's.
#ifndef MULTILIFT_LANES
#define MULTILIFT_LANES 2
#endif
#if MULTILIFT_LANES == 2
#define MULTILIFT_LANE_NS pairs
#elif MULTILIFT_LANES == 4
#define MULTILIFT_LANE_NS quads
#else
#error "MULTILIFT_LANES is 2 or 4"
#endif

// The law's functions that run at every evaluation go together in the program's code:
// GCC puts hot functions in .text.hot, which the linker places before the rest. Left
// among the other files' code, the paper run's step loop took 34 or 38.5 ms depending on
// the size of an unrelated file linked between the law and the dynamics; clustered, 33.4
// to 34.6 ms whatever that size (docs/architecture.md, "The law in vector lanes").
#define MULTILIFT_HOT [[gnu::hot]]

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {

inline constexpr int jet_order = 5;

struct Jet {
  static constexpr int N = jet_order;
  std::array<double, N + 1> c{};

  Jet() = default;
  Jet(double v) { c[0] = v; }  // NOLINT: a constant is a jet
  double value() const { return c[0]; }
  // k-th time derivative, k! c[k].
  double derivative(int k) const {
    double f = 1.0;
    for (int j = 2; j <= k; ++j) f *= j;
    return f * c[k];
  }
};

inline Jet operator+(Jet a, const Jet& b) {
  for (int k = 0; k <= Jet::N; ++k) a.c[k] += b.c[k];
  return a;
}
inline Jet operator-(Jet a, const Jet& b) {
  for (int k = 0; k <= Jet::N; ++k) a.c[k] -= b.c[k];
  return a;
}
inline Jet operator-(Jet a) {
  for (double& v : a.c) v = -v;
  return a;
}
inline Jet operator*(double s, Jet a) {
  for (double& v : a.c) v *= s;
  return a;
}
inline Jet& operator+=(Jet& a, const Jet& b) {
  return a = a + b;
}
inline Jet& operator-=(Jet& a, const Jet& b) {
  return a = a - b;
}

// d/dt: the top coefficient is unknown afterwards and set to zero.
inline Jet d_dt(const Jet& a) {
  Jet r;
  for (int k = 0; k < Jet::N; ++k) r.c[k] = (k + 1) * a.c[k + 1];
  return r;
}

struct JVec {
  Jet x, y, z;

  JVec() = default;
  JVec(const Jet& a, const Jet& b, const Jet& c) : x(a), y(b), z(c) {}
  JVec(const Vec3& v) : x(v.x()), y(v.y()), z(v.z()) {}  // NOLINT: a constant vector
  Vec3 value() const { return {x.c[0], y.c[0], z.c[0]}; }
  Vec3 coefficient(int k) const { return {x.c[k], y.c[k], z.c[k]}; }
  void set_coefficient(int k, const Vec3& v) {
    x.c[k] = v.x();
    y.c[k] = v.y();
    z.c[k] = v.z();
  }
  Vec3 derivative(int k) const { return {x.derivative(k), y.derivative(k), z.derivative(k)}; }
};

struct LVec;

// Component-wise arithmetic of the two three-component types, a vector of jets and a
// vector of lanes.
template <class V>
concept Triple = std::is_same_v<V, JVec> || std::is_same_v<V, LVec>;
template <Triple V>
inline V operator+(const V& a, const V& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <Triple V>
inline V operator-(const V& a, const V& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <Triple V>
inline V operator-(const V& a) {
  return {-a.x, -a.y, -a.z};
}
template <Triple V>
inline V operator*(double s, const V& a) {
  return {s * a.x, s * a.y, s * a.z};
}

inline JVec& operator+=(JVec& a, const JVec& b) {
  return a = a + b;
}
inline JVec& operator-=(JVec& a, const JVec& b) {
  return a = a - b;
}
inline JVec d_dt(const JVec& a) {
  return {d_dt(a.x), d_dt(a.y), d_dt(a.z)};
}

// `lanes` vehicles side by side: a number of each of vehicles lanes·p .. lanes·p + lanes - 1
// in one register (two in SSE2, four in AVX), each operation applied to all of them (the
// compiler's vector extension) as the scalar code applies it to each. The formation law
// goes through the vehicles in such groups, called pairs in the code (formation_law.cpp).
inline constexpr std::size_t lanes = MULTILIFT_LANES;
// The alignment is stated: a 32-byte vector is aligned to 16 bytes in code built without
// AVX. Lanes is never a template argument (std::vector<Lanes>, std::array<Lanes, k>),
// which would drop the attribute: only members of structs and plain arrays.
using Lanes = double __attribute__((vector_size(8 * lanes), aligned(8 * lanes)));

// A jet of Lanes, and a vector and a vector jet of them.
struct LJet {
  Lanes c[Jet::N + 1] = {};
};
struct LVec {
  Lanes x{}, y{}, z{};
};

inline LVec& operator+=(LVec& a, const LVec& b) {
  return a = a + b;
}
inline LVec& operator-=(LVec& a, const LVec& b) {
  return a = a - b;
}
inline LVec operator*(Lanes s, const LVec& a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline LVec operator*(const LVec& a, Lanes s) {
  return {a.x * s, a.y * s, a.z * s};
}
// The same number in every lane.
inline Lanes splat(double v) {
  return Lanes{} + v;
}
inline LVec splat(const Vec3& v) {
  return {splat(v.x()), splat(v.y()), splat(v.z())};
}
inline LVec cross(const LVec& a, const LVec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline Vec3 lane(const LVec& v, std::size_t l) {
  return {v.x[l], v.y[l], v.z[l]};
}
// Whether every lane of a is below b (not where one is NaN): one comparison of all the
// lanes, whose signs the movemask gathers into one integer, all bits set if all are below.
inline bool all_below(Lanes a, double b) {
#if defined(__x86_64__)
  const auto below = a < splat(b);  // all bits set in a lane below b, none elsewhere or NaN
#if MULTILIFT_LANES == 4
  return _mm256_movemask_pd(reinterpret_cast<__m256d>(below)) == 0xF;
#else
  return _mm_movemask_pd(reinterpret_cast<__m128d>(below)) == 0x3;
#endif
#else
  for (std::size_t l = 0; l < lanes; ++l)
    if (!(a[l] < b)) return false;
  return true;
#endif
}
inline bool all_finite(const LVec& v) {
  for (std::size_t l = 0; l < lanes; ++l)
    if (!lane(v, l).allFinite()) return false;
  return true;
}

// f(i, lane) for each vehicle i in order, the lane of its pair a compile-time constant
// (std::integral_constant), so that its numbers come out of registers, not memory.
template <class F>
void for_each_vehicle(std::size_t n, F&& f) {
  for (std::size_t p = 0; lanes * p < n; ++p) [&]<std::size_t... l>(std::index_sequence<l...>) {
      ((lanes * p + l < n ? f(lanes * p + l, std::integral_constant<std::size_t, l>{}) : void()),
       ...);
    }
  (std::make_index_sequence<lanes>{});
}

// Vehicle lanes·p + l, or the last vehicle for a repeated lane (n not a multiple of lanes).
inline std::size_t vehicle_of(std::size_t p, std::size_t l, std::size_t n) {
  return std::min(lanes * p + l, n - 1);
}

// The same number of each vehicle of group p, f(i) for vehicle i (vehicle_of), built in
// registers.
template <class F>
Lanes gather(std::size_t p, std::size_t n, F&& f) {
  return [&]<std::size_t... l>(std::index_sequence<l...>) {
    return Lanes{f(vehicle_of(p, l, n))...};
  }
  (std::make_index_sequence<lanes>{});
}

// The same 3-vector of each vehicle of group p, v(i) for vehicle i, one component at a
// time as gather.
template <class F>
LVec gather_vec(std::size_t p, std::size_t n, F&& v) {
  return {gather(p, n, [&](std::size_t i) { return v(i).x(); }),
          gather(p, n, [&](std::size_t i) { return v(i).y(); }),
          gather(p, n, [&](std::size_t i) { return v(i).z(); })};
}

struct LJVec {
  LJet x, y, z;
  LJVec() = default;  // with the type, as LinkIntegral's (formation_law.hpp)
  LVec coefficient(int k) const { return {x.c[k], y.c[k], z.c[k]}; }
  void set_coefficient(int k, const LVec& v) {
    x.c[k] = v.x;
    y.c[k] = v.y;
    z.c[k] = v.z;
  }
  void set_lane(std::size_t l, const JVec& v) {
    for (int k = 0; k <= Jet::N; ++k) {
      x.c[k][l] = v.x.c[k];
      y.c[k][l] = v.y.c[k];
      z.c[k][l] = v.z.c[k];
    }
  }
};

// Lane l of coefficient k, read from memory as three numbers.
inline Vec3 lane(const LJVec& v, int k, std::size_t l) {
  return {v.x.c[k][l], v.y.c[k][l], v.z.c[k][l]};
}

// The vector of three numbers, Vec3 for double and LVec for Lanes.
template <class T>
struct VecOf {
  using type = Vec3;
};
template <>
struct VecOf<double __attribute__((vector_size(8 * lanes)))> {  // Lanes, as a template argument
  using type = LVec;
};

// The products, quotients and square roots of jets, one coefficient at a time: the one
// definition of each, which the whole-jet operations below loop over k. An evaluation
// that goes order by order (each quantity's coefficient k computed once, when the
// coefficients below it are known) calls them directly, on jets of doubles, of Lanes, or
// one of each. In each sum the terms that hold coefficient k of an argument are added
// last: in such a sweep those are the newest numbers, and the rest of the sum is
// computed while they are (the sweep is a chain of dependent operations, whose latency
// sets its speed). `r` holds the coefficients < k already.
//
// The whole-jet operations, whose arguments are all known at once, add the same terms in
// order instead, j = 0, 1, …, k: Sum::in_order. The two orders give the same sum to
// rounding, not to the bit, so the order is part of what each result is.
enum class Sum { newest_last, in_order };

// Coefficient k of a·b.
template <Sum O = Sum::newest_last, class A, class B>
inline auto mul_at(const A& a, const B& b, int k) {
  if (k == 0) return a.c[0] * b.c[0];
  auto s = a.c[0] * b.c[k];
  if constexpr (O == Sum::in_order) {
    for (int j = 1; j <= k; ++j) s += a.c[j] * b.c[k - j];
    return s;
  }
  if (k >= 2) {
    auto older = a.c[1] * b.c[k - 1];
    for (int j = 2; j < k; ++j) older += a.c[j] * b.c[k - j];
    s += older;
  }
  return s + a.c[k] * b.c[0];
}
// Element-wise square root.
inline double sqrt_of(double v) {
  return std::sqrt(v);
}
inline Lanes sqrt_of(Lanes v) {
#if MULTILIFT_LANES == 4
  return __builtin_ia32_sqrtpd256(v);  // correctly rounded, as std::sqrt
#else
  // One sqrtsd per lane: one sqrtpd for a pair was measured slower in the law (1.11
  // against 0.86 µs per evaluation at n = 4).
  for (std::size_t l = 0; l < lanes; ++l) v[l] = std::sqrt(v[l]);
  return v;
#endif
}

// 1/b₀ and ½/b₀ of a jet b that divides (a norm, a determinant): every coefficient k ≥ 1
// of a quotient by b (div_at) or, b being a square root, of b itself (sqrt_at) takes one
// of them, so they are made once, from coefficient 0, not at every order (sqrt_at makes
// a square root's; a determinant's is made where it is checked). ½·(1/b₀) is ½/b₀ to
// the bit: a product by ½ is exact (for b₀ below 2^1021).
struct Reciprocal {
  double inv, half;
};
struct LReciprocal {
  Lanes inv, half;
};
inline void set_reciprocal(Reciprocal& r, double b0) {
  r.inv = 1.0 / b0;
  r.half = 0.5 * r.inv;
}
inline void set_reciprocal(LReciprocal& r, Lanes b0) {
  r.inv = 1.0 / b0;
  r.half = 0.5 * r.inv;
}

// Coefficient k of a / b, by the recurrence b·r = a, where a_k is the numerator's
// coefficient k and rec the Reciprocal of b.
template <Sum O = Sum::newest_last, class T, class B, class R, class I>
inline void div_at(T a_k, const B& b, R& r, int k, const I& rec) {
  if (k == 0) {
    r.c[0] = a_k * rec.inv;
    return;
  }
  auto s = a_k - r.c[0] * b.c[k];
  if constexpr (O == Sum::in_order) {
    for (int j = 1; j < k; ++j) s -= r.c[j] * b.c[k - j];
  } else if (k >= 2) {
    auto older = r.c[1] * b.c[k - 1];
    for (int j = 2; j < k; ++j) older += r.c[j] * b.c[k - j];
    s -= older;
  }
  r.c[k] = s * rec.inv;
}
// Coefficient k of r = sqrt(a), by the recurrence r·r = a, a₀ > 0; at k = 0 it also
// makes rec, the Reciprocal of r, which the higher coefficients and the quotients by r
// take.
template <Sum O = Sum::newest_last, class A, class I>
inline void sqrt_at(const A& a, A& r, int k, I& rec) {
  if (k == 0) {
    r.c[0] = sqrt_of(a.c[0]);
    set_reciprocal(rec, r.c[0]);
    return;
  }
  if constexpr (O == Sum::in_order) {
    auto s = a.c[k];
    for (int j = 1; j < k; ++j) s -= r.c[j] * r.c[k - j];
    r.c[k] = s * rec.half;
    return;
  }
  if (k == 1) {
    r.c[1] = a.c[1] * rec.half;
    return;
  }
  auto older = r.c[1] * r.c[k - 1];
  for (int j = 2; j < k; ++j) older += r.c[j] * r.c[k - j];
  r.c[k] = (a.c[k] - older) * rec.half;
}
// Coefficient k of dot(a, b).
template <Sum O = Sum::newest_last, class A, class B>
inline auto dot_at(const A& a, const B& b, int k) {
  return mul_at<O>(a.x, b.x, k) + mul_at<O>(a.y, b.y, k) + mul_at<O>(a.z, b.z, k);
}
// Coefficient k of a·a: each product a_j a_{k-j} once, doubled (exactly); equal to
// mul_at(a, a, k) to rounding.
template <class A>
inline auto square_at(const A& a, int k) {
  if (k == 0) return a.c[0] * a.c[0];
  const auto newest = 2.0 * (a.c[0] * a.c[k]);
  if (k == 1) return newest;
  auto older = k % 2 == 0 ? a.c[k / 2] * a.c[k / 2] : 2.0 * (a.c[1] * a.c[k - 1]);
  for (int j = k % 2 == 0 ? 1 : 2; 2 * j < k; ++j) older += 2.0 * (a.c[j] * a.c[k - j]);
  return older + newest;
}
// Coefficient k of dot(a, a).
template <class A>
inline auto square_at_vec(const A& a, int k) {
  return square_at(a.x, k) + square_at(a.y, k) + square_at(a.z, k);
}
inline double square_at(const JVec& a, int k) {
  return square_at_vec(a, k);
}
inline Lanes square_at(const LJVec& a, int k) {
  return square_at_vec(a, k);
}
// Coefficient k of cross(a, b).
template <Sum O = Sum::newest_last, class A, class B>
inline auto cross_at(const A& a, const B& b, int k) {
  using V = typename VecOf<decltype(mul_at(a.x, b.x, k))>::type;
  return V{mul_at<O>(a.y, b.z, k) - mul_at<O>(a.z, b.y, k),
           mul_at<O>(a.z, b.x, k) - mul_at<O>(a.x, b.z, k),
           mul_at<O>(a.x, b.y, k) - mul_at<O>(a.y, b.x, k)};
}
// Coefficient k of s a, a scalar jet times a vector jet.
template <Sum O = Sum::newest_last, class S, class A>
inline auto scale_at(const S& s, const A& a, int k) {
  using V = typename VecOf<decltype(mul_at(s, a.x, k))>::type;
  return V{mul_at<O>(s, a.x, k), mul_at<O>(s, a.y, k), mul_at<O>(s, a.z, k)};
}
// Coefficient k of a / s (a vector jet over a jet), the quotient's coefficients < k in r;
// one reciprocal (rec, of s) for the three components.
template <class V, class S, class R, class I>
inline void div_vec_at(const V& a_k, const S& s, R& r, int k, const I& rec) {
  if (k == 0) {
    r.set_coefficient(0, a_k * rec.inv);
    return;
  }
  V v = a_k - s.c[k] * r.coefficient(0);
  if (k >= 2) {
    V older = s.c[k - 1] * r.coefficient(1);
    for (int j = 2; j < k; ++j) older += s.c[k - j] * r.coefficient(j);
    v -= older;
  }
  r.set_coefficient(k, v * rec.inv);
}
inline void div_at(const Vec3& a_k, const Jet& s, JVec& r, int k, const Reciprocal& rec) {
  div_vec_at(a_k, s, r, k, rec);
}
inline void div_at(const LVec& a_k, const LJet& s, LJVec& r, int k, const LReciprocal& rec) {
  div_vec_at(a_k, s, r, k, rec);
}

// Whole jets, coefficient by coefficient through the recurrences above (Sum::in_order).

// The product to order D only, the higher coefficients left zero: quantities needed to a
// low order only are computed at that order, each coefficient the same as in the full
// product.
template <int D>
inline Jet mul(const Jet& a, const Jet& b) {
  static_assert(D >= 0 && D <= Jet::N);
  Jet r;
  for (int k = 0; k <= D; ++k) r.c[k] = mul_at<Sum::in_order>(a, b, k);
  return r;
}
inline Jet operator*(const Jet& a, const Jet& b) {
  return mul<Jet::N>(a, b);
}
inline Jet operator/(const Jet& a, const Jet& b) {
  Jet r;
  Reciprocal rec;
  set_reciprocal(rec, b.c[0]);
  for (int k = 0; k <= Jet::N; ++k) div_at<Sum::in_order>(a.c[k], b, r, k, rec);
  return r;
}
// a.c[0] > 0.
inline Jet sqrt(const Jet& a) {
  Jet r;
  Reciprocal rec{};  // made by sqrt_at at k = 0
  for (int k = 0; k <= Jet::N; ++k) sqrt_at<Sum::in_order>(a, r, k, rec);
  return r;
}

template <int D = Jet::N>
inline JVec scale(const Jet& s, const JVec& a) {
  JVec r;
  for (int k = 0; k <= D; ++k) r.set_coefficient(k, scale_at<Sum::in_order>(s, a, k));
  return r;
}
inline JVec operator*(const Jet& s, const JVec& a) {
  return scale(s, a);
}
inline JVec operator/(const JVec& a, const Jet& s) {
  JVec r;
  Reciprocal rec;
  set_reciprocal(rec, s.c[0]);
  for (int k = 0; k <= Jet::N; ++k) {  // each component as a quotient of jets
    div_at<Sum::in_order>(a.x.c[k], s, r.x, k, rec);
    div_at<Sum::in_order>(a.y.c[k], s, r.y, k, rec);
    div_at<Sum::in_order>(a.z.c[k], s, r.z, k, rec);
  }
  return r;
}
template <int D = Jet::N>
inline Jet dot(const JVec& a, const JVec& b) {
  Jet r;
  for (int k = 0; k <= D; ++k) r.c[k] = dot_at<Sum::in_order>(a, b, k);
  return r;
}
template <int D = Jet::N>
inline JVec cross(const JVec& a, const JVec& b) {
  JVec r;
  for (int k = 0; k <= D; ++k) r.set_coefficient(k, cross_at<Sum::in_order>(a, b, k));
  return r;
}
inline Jet norm(const JVec& a) {
  return sqrt(dot(a, a));
}

}  // namespace MULTILIFT_LANE_NS
}  // namespace multilift::detail

#pragma once
// Truncated Taylor series in time ("jets"): c[k] = x⁽ᵏ⁾(t₀)/k!, k = 0..N. Arithmetic on
// jets gives the exact time derivatives of a formula, to order N, from those of its
// arguments; coefficient k of a result depends only on coefficients ≤ k of the inputs.
// Used for the exact feedforward terms of the controller (docs/model.md, "Feedforward").
#include <array>
#include <cmath>

#include "multilift/geometry/types.hpp"

namespace multilift::detail {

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
// The product to order D only, the higher coefficients left zero. Each coefficient is
// the same sum as in the full product, so it is the same to the last bit: quantities
// needed to a low order only (the links' terms) are computed at that order.
template <int D>
inline Jet mul(const Jet& a, const Jet& b) {
  static_assert(D >= 0 && D <= Jet::N);
  Jet r;
  for (int k = 0; k <= D; ++k) {
    double s = a.c[0] * b.c[k];
    for (int j = 1; j <= k; ++j) s += a.c[j] * b.c[k - j];
    r.c[k] = s;
  }
  return r;
}
inline Jet operator*(const Jet& a, const Jet& b) {
  return mul<Jet::N>(a, b);
}
inline Jet& operator+=(Jet& a, const Jet& b) {
  return a = a + b;
}
inline Jet& operator-=(Jet& a, const Jet& b) {
  return a = a - b;
}

// a / b by the recurrence b·r = a.
inline Jet operator/(const Jet& a, const Jet& b) {
  Jet r;
  const double inv = 1.0 / b.c[0];
  for (int k = 0; k <= Jet::N; ++k) {
    double s = a.c[k];
    for (int j = 0; j < k; ++j) s -= r.c[j] * b.c[k - j];
    r.c[k] = s * inv;
  }
  return r;
}

// sqrt by the recurrence r·r = a; a.c[0] > 0.
inline Jet sqrt(const Jet& a) {
  Jet r;
  r.c[0] = std::sqrt(a.c[0]);
  const double inv = 0.5 / r.c[0];
  for (int k = 1; k <= Jet::N; ++k) {
    double s = a.c[k];
    for (int j = 1; j < k; ++j) s -= r.c[j] * r.c[k - j];
    r.c[k] = s * inv;
  }
  return r;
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

inline JVec operator+(const JVec& a, const JVec& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline JVec operator-(const JVec& a, const JVec& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline JVec operator-(const JVec& a) {
  return {-a.x, -a.y, -a.z};
}
inline JVec operator*(double s, const JVec& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <int D = Jet::N>
inline JVec scale(const Jet& s, const JVec& a) {
  return {mul<D>(s, a.x), mul<D>(s, a.y), mul<D>(s, a.z)};
}
inline JVec operator*(const Jet& s, const JVec& a) {
  return scale(s, a);
}
inline JVec operator/(const JVec& a, const Jet& s) {
  return {a.x / s, a.y / s, a.z / s};
}
inline JVec& operator+=(JVec& a, const JVec& b) {
  return a = a + b;
}
inline JVec& operator-=(JVec& a, const JVec& b) {
  return a = a - b;
}
template <int D = Jet::N>
inline Jet dot(const JVec& a, const JVec& b) {
  return mul<D>(a.x, b.x) + mul<D>(a.y, b.y) + mul<D>(a.z, b.z);
}
template <int D = Jet::N>
inline JVec cross(const JVec& a, const JVec& b) {
  return {mul<D>(a.y, b.z) - mul<D>(a.z, b.y), mul<D>(a.z, b.x) - mul<D>(a.x, b.z),
          mul<D>(a.x, b.y) - mul<D>(a.y, b.x)};
}
inline Jet norm(const JVec& a) {
  return sqrt(dot(a, a));
}
inline JVec d_dt(const JVec& a) {
  return {d_dt(a.x), d_dt(a.y), d_dt(a.z)};
}

// One coefficient at a time, for evaluations that go order by order (each quantity's
// coefficient k computed once, when the coefficients below it are known). Each is the
// same sum, in the same order, as the coefficient k of the whole-jet operation above, so
// it gives the same number to the last bit. `r` holds the coefficients < k already.

// Coefficient k of a·b (mul).
inline double mul_at(const Jet& a, const Jet& b, int k) {
  double s = a.c[0] * b.c[k];
  for (int j = 1; j <= k; ++j) s += a.c[j] * b.c[k - j];
  return s;
}
// Coefficient k of a / b (operator/), where a_k is the numerator's coefficient k.
inline void div_at(double a_k, const Jet& b, Jet& r, int k) {
  const double inv = 1.0 / b.c[0];
  double s = a_k;
  for (int j = 0; j < k; ++j) s -= r.c[j] * b.c[k - j];
  r.c[k] = s * inv;
}
// Coefficient k of sqrt(a).
inline void sqrt_at(const Jet& a, Jet& r, int k) {
  if (k == 0) {
    r.c[0] = std::sqrt(a.c[0]);
    return;
  }
  const double inv = 0.5 / r.c[0];
  double s = a.c[k];
  for (int j = 1; j < k; ++j) s -= r.c[j] * r.c[k - j];
  r.c[k] = s * inv;
}
// Coefficient k of dot(a, b).
inline double dot_at(const JVec& a, const JVec& b, int k) {
  return mul_at(a.x, b.x, k) + mul_at(a.y, b.y, k) + mul_at(a.z, b.z, k);
}
// Coefficient k of a·a: each product a_j a_{k-j} once, doubled; equal to mul_at(a, a, k)
// to rounding (for k <= 1 to the last bit).
inline double square_at(const Jet& a, int k) {
  if (k == 0) return a.c[0] * a.c[0];
  double s = a.c[0] * a.c[k];
  for (int j = 1; 2 * j < k; ++j) s += a.c[j] * a.c[k - j];
  s += s;
  if (k % 2 == 0) s += a.c[k / 2] * a.c[k / 2];
  return s;
}
// Coefficient k of dot(a, a).
inline double square_at(const JVec& a, int k) {
  return square_at(a.x, k) + square_at(a.y, k) + square_at(a.z, k);
}
// Coefficient k of cross(a, b).
inline Vec3 cross_at(const JVec& a, const JVec& b, int k) {
  return {mul_at(a.y, b.z, k) - mul_at(a.z, b.y, k), mul_at(a.z, b.x, k) - mul_at(a.x, b.z, k),
          mul_at(a.x, b.y, k) - mul_at(a.y, b.x, k)};
}
// Coefficient k of scale(s, a).
inline Vec3 scale_at(const Jet& s, const JVec& a, int k) {
  return {mul_at(s, a.x, k), mul_at(s, a.y, k), mul_at(s, a.z, k)};
}
// Coefficient k of a / s (JVec / Jet), the quotient's coefficients < k in r; one
// reciprocal for the three components, the same number div_at computes for each.
inline void div_at(const Vec3& a_k, const Jet& s, JVec& r, int k) {
  const double inv = 1.0 / s.c[0];
  Vec3 v = a_k;
  for (int j = 0; j < k; ++j) v -= s.c[k - j] * r.coefficient(j);
  r.set_coefficient(k, v * inv);
}

}  // namespace multilift::detail

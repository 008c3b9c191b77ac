#pragma once
// Factors made of element kernels (euclidean.hpp, sphere_tangent.hpp, rotation.hpp): one
// kernel repeated over the elements of a block, or a Bundle of kernels side by side in
// each element (the vehicle: link, attitude, body rate), as manif's Bundle. The kernels'
// functions are inlined into one loop per block, so a block costs one virtual call per
// integrator operation however many factors it bundles.
#include <algorithm>
#include <cstddef>
#include <string>

#include "multilift/model/state_space.hpp"

namespace multilift::detail {

// Kernels K... side by side: the coordinates and algebra of each at its offset.
template <class... K>
struct Bundle {
  static constexpr std::size_t nx = (K::nx + ...), na = (K::na + ...);
  static constexpr bool completes = (K::completes || ...), abelian = (K::abelian && ...);
  static std::string name() {
    std::string n;
    ((n += (n.empty() ? "" : " x ") + K::name()), ...);
    return n;
  }
  static void initial(double* x) {
    each([&]<class C>(std::size_t ox, std::size_t) { C::initial(x + ox); });
  }
  static void complete(const double* x, double* xi) {
    each([&]<class C>(std::size_t ox, std::size_t oa) {
      if constexpr (C::completes) C::complete(x + ox, xi + oa);
    });
  }
  static void act(const double* xi, const double* x0, double* x) {
    each([&]<class C>(std::size_t ox, std::size_t oa) { C::act(xi + oa, x0 + ox, x + ox); });
  }
  // act() of L elements at strides sa, sx, each kernel in lanes.
  template <std::size_t L>
  static void act_lanes(const double* xi, std::size_t sa, const double* x0, double* x,
                        std::size_t sx) {
    each([&]<class C>(std::size_t ox, std::size_t oa) {
      C::template act_lanes<L>(xi + oa, sa, x0 + ox, x + ox, sx);
    });
  }
  static void bracket(double s, const double* a, const double* b, double* u) {
    each([&]<class C>(std::size_t, std::size_t oa) {
      if constexpr (!C::abelian) C::bracket(s, a + oa, b + oa, u + oa);
    });
  }
  static void derivative(const double* x, const double* f, double* dx) {
    each([&]<class C>(std::size_t ox, std::size_t oa) { C::derivative(x + ox, f + oa, dx + ox); });
  }
  static void project(double* x) {
    each([&]<class C>(std::size_t ox, std::size_t) { C::project(x + ox); });
  }
  static double off_manifold(const double* x) {
    double d = 0.0;
    each([&]<class C>(std::size_t ox, std::size_t) { d = std::max(d, C::off_manifold(x + ox)); });
    return d;
  }

 private:
  // f.template operator()<K_j>(offset of K_j's coordinates, of its algebra), j in order.
  template <class F>
  static void each(F&& f) {
    std::size_t ox = 0, oa = 0;
    ((f.template operator()<K>(ox, oa), ox += K::nx, oa += K::na), ...);
  }
};

// A factor of `count` elements of kernel K.
template <class K>
class KernelFactor final : public Factor {
 public:
  std::string name() const override { return K::name(); }
  std::size_t coordinates() const override { return K::nx; }
  std::size_t algebra() const override { return K::na; }
  bool abelian() const override { return K::abelian; }
  bool completes_algebra() const override { return K::completes; }
  void complete_algebra(std::size_t count, const double* x, double* xi) const override {
    for (std::size_t i = 0; i < count; ++i, x += K::nx, xi += K::na) K::complete(x, xi);
  }
  void initial(std::size_t count, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, x += K::nx) K::initial(x);
  }
  void act(std::size_t count, const double* xi, const double* x0, double* x) const override {
    std::size_t i = 0;
    if constexpr (lanes > 1)
      for (; i + lanes <= count;
           i += lanes, xi += lanes * K::na, x0 += lanes * K::nx, x += lanes * K::nx)
        K::template act_lanes<lanes>(xi, K::na, x0, x, K::nx);
    for (; i < count; ++i, xi += K::na, x0 += K::nx, x += K::nx) K::act(xi, x0, x);
  }
  void add_bracket(std::size_t count, double s, const double* a, const double* b,
                   double* u) const override {
    for (std::size_t i = 0; i < count; ++i, a += K::na, b += K::na, u += K::na)
      K::bracket(s, a, b, u);
  }
  void to_derivative(std::size_t count, const double* x, const double* f,
                     double* dx) const override {
    for (std::size_t i = 0; i < count; ++i, x += K::nx, f += K::na, dx += K::nx)
      K::derivative(x, f, dx);
  }
  void project(std::size_t count, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, x += K::nx) K::project(x);
  }
  double off_manifold(std::size_t i, const double* x) const override {
    return K::off_manifold(x + i * K::nx);
  }

 private:
  // Elements acted on together (lanes.hpp): two, one SSE2 register, for the kernels that
  // cost something; the lone element of the load needs no lanes. Where the compiler may
  // fuse multiply-adds (-march=native with FMA), Eigen's products fuse theirs and the
  // lanes would not round as they do: each element then goes alone.
#ifdef __FMA__
  static constexpr std::size_t lanes = 1;
#else
  static constexpr std::size_t lanes = K::abelian ? 1 : 2;
#endif
};

}  // namespace multilift::detail

#pragma once
// Rᴰ with the translation group: an abelian factor whose field is the time derivative of
// its coordinates (docs/model.md §6). One element; kernel_factor.hpp makes factors of it.
#include <algorithm>
#include <cstddef>
#include <string>

namespace multilift::detail {

template <std::size_t D>
struct Euclidean {
  static constexpr std::size_t nx = D, na = D;
  static constexpr bool completes = false, abelian = true;
  static std::string name() { return "R^" + std::to_string(D); }
  static void initial(double* x) { std::fill_n(x, D, 0.0); }
  static void complete(const double*, double*) {}
  static void act(const double* xi, const double* x0, double* x) {
    for (std::size_t k = 0; k < D; ++k) x[k] = x0[k] + xi[k];
  }
  template <std::size_t L>
  static void act_lanes(const double* xi, std::size_t sa, const double* x0, double* x,
                        std::size_t sx) {
    for (std::size_t l = 0; l < L; ++l) act(xi + l * sa, x0 + l * sx, x + l * sx);
  }
  static void bracket(double, const double*, const double*, double*) {}
  static void derivative(const double*, const double* f, double* dx) { std::copy_n(f, D, dx); }
  static double off_manifold(const double*) { return 0.0; }
  static void project(double*) {}
};

}  // namespace multilift::detail

#pragma once
// Values and derivatives of polynomials given by their coefficients (degree ascending),
// for the references (docs/references.md).
#include <cstddef>

namespace multilift::detail {

// out[d] = p^(d)(x), d = 0..order, p(x) = Σ_k c[k] x^k of `size` coefficients.
template <typename T>
void polynomial_derivatives(const T* c, std::size_t size, double x, int order, T* out) {
  for (int d = 0; d <= order; ++d) {
    T v = c[0] * 0.0;
    // Horner on the d-th derivative: Σ_{k>=d} k!/(k-d)! c[k] x^(k-d)
    for (std::size_t k = size; k-- > static_cast<std::size_t>(d);) {
      double f = 1.0;
      for (std::size_t j = k - static_cast<std::size_t>(d) + 1; j <= k; ++j)
        f *= static_cast<double>(j);
      v = v * x + c[k] * f;
    }
    out[d] = v;
  }
}

}  // namespace multilift::detail

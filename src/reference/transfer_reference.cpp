// The rest-to-rest time law and the transfer along it (docs/references.md).
#include <cmath>
#include <limits>

#include "multilift/reference/trajectories.hpp"
#include "polynomial.hpp"

namespace multilift {

namespace {

// s(τ) = τ⁷ Σ_{k=0}^{6} C(6+k, k) (1-τ)^k expanded: the integers of degrees 7..13.
constexpr double rest_to_rest_coefficients[14] = {
    0, 0, 0, 0, 0, 0, 0, 1716., -9009., 20020., -24024., 16380., -6006., 924.};

}  // namespace

void rest_to_rest(double tau, int order, double* d) {
  if (tau <= 0.0 || tau >= 1.0) {
    d[0] = tau <= 0.0 ? 0.0 : 1.0;
    for (int k = 1; k <= order; ++k) d[k] = 0.0;
    return;
  }
  // Beyond 1/2 by the symmetry s(τ) = 1 - s(1 - τ): the sum of the expanded form
  // cancels less near 0 (its terms there are ~τ⁷), so the small derivatives near either
  // end keep their relative accuracy.
  const bool mirrored = tau > 0.5;
  detail::polynomial_derivatives(rest_to_rest_coefficients, 14, mirrored ? 1.0 - tau : tau, order,
                                 d);
  if (mirrored) {
    d[0] = 1.0 - d[0];
    for (int k = 1; k <= order; ++k)
      if (k % 2 == 0) d[k] = -d[k];  // d/dτ of s(1 - τ) brings (-1)^k; 1 - s flips all
  }
}

TransferReference::TransferReference(const Vec3& start, const Vec3& to, double t0, double T,
                                     bool back, double hold)
    : start_(start),
      to_(to),
      t0_(t0),
      T_(T),
      back_at_(back ? t0 + T + hold : std::numeric_limits<double>::infinity()) {}

void TransferReference::evaluate(double t, int order, Vec3* d) const {
  // Out: start + (to - start) s((t - t0)/T); back: to + (start - to) s((t - back_at)/T).
  const bool going_back = t >= back_at_;
  const Vec3 from = going_back ? to_ : start_, delta = going_back ? start_ - to_ : to_ - start_;
  double s[Reference::max_order + 1];
  rest_to_rest((t - (going_back ? back_at_ : t0_)) / T_, order, s);
  d[0] = from + s[0] * delta;
  double scale = 1.0;
  for (int k = 1; k <= order; ++k) {
    scale /= T_;  // d/dt = (1/T) d/dτ
    d[k] = (s[k] * scale) * delta;
  }
}

}  // namespace multilift

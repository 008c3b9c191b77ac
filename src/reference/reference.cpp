#include "multilift/reference/reference.hpp"

#include <cmath>
#include <numbers>

namespace multilift {

void LoadAttitude::yaw(double t, int order, double* psi) const {
  if (!yaw_) {
    psi[0] = rate_ * t;
    for (int k = 1; k <= order; ++k) psi[k] = k == 1 ? rate_ : 0.0;
    return;
  }
  Vec3 d[Reference::max_order + 1];
  yaw_->evaluate(t, order, d);
  for (int k = 0; k <= order; ++k) psi[k] = d[k].x();
}

Mat3 LoadAttitude::at(double t) const {
  double psi = 0.0;
  yaw(t, 0, &psi);
  return Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix() * R_;
}

void HoverReference::evaluate(double, int order, Vec3* d) const {
  d[0] = point_;
  for (int k = 1; k <= order; ++k) d[k].setZero();
}

SinusoidReference::SinusoidReference(const Vec3& offset, const Vec3& velocity,
                                     std::array<std::vector<SinusoidTerm>, 3> terms)
    : offset_(offset), velocity_(velocity), terms_(std::move(terms)) {}

void SinusoidReference::evaluate(double t, int order, Vec3* d) const {
  d[0] = offset_ + velocity_ * t;
  for (int k = 1; k <= order; ++k) d[k] = k == 1 ? velocity_ : Vec3::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    for (const SinusoidTerm& s : terms_[axis]) {
      // d^k/dt^k sin(ωt + φ) = ω^k sin(ωt + φ + kπ/2)
      const double arg = s.angular_frequency * t + s.phase;
      const double sn = std::sin(arg), cs = std::cos(arg);
      double wk = s.amplitude;
      for (int k = 0; k <= order; ++k) {
        static constexpr double sin_shift[4] = {1, 0, -1, 0}, cos_shift[4] = {0, 1, 0, -1};
        d[k][axis] += wk * (sin_shift[k % 4] * sn + cos_shift[k % 4] * cs);
        wk *= s.angular_frequency;
      }
    }
  }
}

std::unique_ptr<Reference> paper_reference() {
  std::array<std::vector<SinusoidTerm>, 3> terms;
  terms[0] = {{0.8, 2.0, 0.0}};                     // 0.8 sin 2t
  terms[2] = {{0.4, 1.0, 0.5 * std::numbers::pi}};  // 0.4 cos t
  return std::make_unique<SinusoidReference>(Vec3::Zero(), Vec3(0.0, 0.08, 0.0), terms);
}

}  // namespace multilift

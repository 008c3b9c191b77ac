// SO(3), the attitude of a vehicle (docs/model.md): R ↦ R exp(θ̂) with body-frame
// increments θ, so RᵀR = I holds by construction; the model's field is the body rate
// Ω, (2) Ṙ = R Ω̂. Acting from the right flips the sign of the bracket.
#include "multilift/geometry/so3.hpp"
#include "multilift/model/state_space.hpp"

namespace multilift {
namespace {

using CVec = Eigen::Map<const Vec3>;
using Vec = Eigen::Map<Vec3>;
using CMat = Eigen::Map<const Mat3>;
using Mat = Eigen::Map<Mat3>;

class Rotation final : public Factor {
 public:
  std::string name() const override { return "SO(3)"; }
  std::size_t coordinates() const override { return 9; }  // R, column by column
  std::size_t algebra() const override { return 3; }      // θ, body frame
  std::size_t field() const override { return 3; }        // Ω, which is ξ, (2)
  bool abelian() const override { return false; }

  void initial(std::size_t count, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, x += 9) Mat(x).setIdentity();
  }
  void act(std::size_t count, const double* xi, const double* x0, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, xi += 3, x0 += 9, x += 9)
      Mat(x).noalias() = CMat(x0) * exp_so3(CVec(xi));
  }
  void add_bracket(std::size_t count, double s, const double* a, const double* b,
                   double* u) const override {
    // so(3) acting from the right: the bracket of body-frame increments is -θ1 × θ2.
    for (std::size_t i = 0; i < count; ++i, a += 3, b += 3, u += 3)
      Vec{u} -= s * CVec(a).cross(CVec(b));
  }
  void to_derivative(std::size_t count, const double* x, const double* f,
                     double* dx) const override {
    for (std::size_t i = 0; i < count; ++i, x += 9, f += 3, dx += 9)
      Mat(dx).noalias() = CMat(x) * hat(CVec(f));  // (2)
  }
  void project(std::size_t count, double* x) const override {
    for (std::size_t i = 0; i < count; ++i, x += 9) Mat{x} = reorthonormalize(CMat(x));
  }
};

}  // namespace

std::shared_ptr<const Factor> rotation_factor() {
  static const auto f = std::make_shared<Rotation>();
  return f;
}

}  // namespace multilift

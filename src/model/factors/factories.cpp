// The factors of the paper's state space (docs/model.md §6).
#include <algorithm>
#include <map>
#include <mutex>

#include "euclidean.hpp"
#include "kernel_factor.hpp"
#include "rotation.hpp"
#include "sphere_tangent.hpp"

namespace multilift {
namespace {

// Rⁿ of a dimension known only at run time.
class EuclideanN final : public Factor {
 public:
  explicit EuclideanN(std::size_t d) : d_(d) {}
  std::string name() const override { return "R^" + std::to_string(d_); }
  std::size_t coordinates() const override { return d_; }
  std::size_t algebra() const override { return d_; }
  bool abelian() const override { return true; }
  void initial(std::size_t count, double* x) const override { std::fill_n(x, count * d_, 0.0); }
  void act(std::size_t count, const double* xi, const double* x0, double* x) const override {
    for (std::size_t k = 0, m = count * d_; k < m; ++k) x[k] = x0[k] + xi[k];
  }
  void add_bracket(std::size_t, double, const double*, const double*, double*) const override {}
  void to_derivative(std::size_t count, const double*, const double* f, double* dx) const override {
    std::copy_n(f, count * d_, dx);
  }
  void project(std::size_t, double*) const override {}

 private:
  std::size_t d_;
};

template <class K>
std::shared_ptr<const Factor> kernel_factor() {
  static const auto f = std::make_shared<detail::KernelFactor<K>>();
  return f;
}

}  // namespace

std::shared_ptr<const Factor> euclidean_factor(std::size_t dimension) {
  if (dimension == 3) return kernel_factor<detail::Euclidean<3>>();
  if (dimension == 6) return kernel_factor<detail::Euclidean<6>>();
  static std::mutex mutex;
  static std::map<std::size_t, std::shared_ptr<const Factor>> made;
  std::lock_guard lock(mutex);
  auto& f = made[dimension];
  if (!f) f = std::make_shared<EuclideanN>(dimension);
  return f;
}

std::shared_ptr<const Factor> sphere_tangent_factor() {
  return kernel_factor<detail::SphereTangent>();
}

std::shared_ptr<const Factor> rotation_factor() {
  return kernel_factor<detail::Rotation>();
}

std::shared_ptr<const Factor> vehicle_factor() {
  return kernel_factor<
      detail::Bundle<detail::SphereTangent, detail::Rotation, detail::Euclidean<3>>>();
}

std::shared_ptr<const Factor> rigid_body_factor() {
  return kernel_factor<detail::Bundle<detail::Rotation, detail::Euclidean<3>>>();
}

}  // namespace multilift

// Rⁿ with the translation group: an abelian factor whose field is the time derivative
// of its coordinates (docs/model.md, "State space").
#include <algorithm>
#include <map>
#include <mutex>

#include "multilift/model/state_space.hpp"

namespace multilift {
namespace {

class Euclidean final : public Factor {
 public:
  explicit Euclidean(std::size_t d) : d_(d) {}
  std::string name() const override { return "R^" + std::to_string(d_); }
  std::size_t coordinates() const override { return d_; }
  std::size_t algebra() const override { return d_; }
  std::size_t field() const override { return d_; }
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

}  // namespace

std::shared_ptr<const Factor> euclidean_factor(std::size_t dimension) {
  static std::mutex mutex;
  static std::map<std::size_t, std::shared_ptr<const Factor>> made;
  std::lock_guard lock(mutex);
  auto& f = made[dimension];
  if (!f) f = std::make_shared<Euclidean>(dimension);
  return f;
}

}  // namespace multilift

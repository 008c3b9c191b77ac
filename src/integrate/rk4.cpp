// Classical RK4 on the embedding coordinates of every factor (y, ẏ, q_i, ω_i, R_i, Ω_i ∈
// R^(6+18n) for the paper's system), followed by each factor's projection back onto its
// manifold: q_i normalised, ω_i projected onto the tangent plane of the new q_i, R_i
// replaced by its orthogonal polar factor. The baseline most users know; rkmk4 keeps
// the constraints without projection.
#include <algorithm>
#include <memory>
#include <vector>

#include "multilift/integrate/integrator.hpp"
#include "product.hpp"

namespace multilift {
namespace {

class Rk4 final : public Integrator {
 public:
  explicit Rk4(std::shared_ptr<const StateSpace> space)
      : space_(std::move(space)),
        blocks_(detail::blocks_of(*space_)),
        x0_(space_),
        Y_(space_),
        f_(space_->algebra()),
        k_{std::vector<double>(space_->coordinates()), std::vector<double>(space_->coordinates()),
           std::vector<double>(space_->coordinates()), std::vector<double>(space_->coordinates())} {
  }

  std::string name() const override { return "rk4"; }

  void step(double t, double h, State& x, VectorField& field) override {
    detail::require_space(x, *space_);
    x0_ = x;
    Y_.copy_modes(x);  // a step never switches a mode: its stages are in x's
    derivative(t, x0_, field, k_[0]);
    add(0.5 * h, k_[0]);
    derivative(t + 0.5 * h, Y_, field, k_[1]);
    add(0.5 * h, k_[1]);
    derivative(t + 0.5 * h, Y_, field, k_[2]);
    add(h, k_[2]);
    derivative(t + h, Y_, field, k_[3]);
    finish(h, x);
  }

 private:
  void derivative(double t, const State& x, VectorField& field, std::vector<double>& k) {
    field.evaluate(t, x, f_.data());
    for (const detail::Block& b : blocks_)
      b.factor->to_derivative(b.count, x.data() + b.x, f_.data() + b.a, k.data() + b.x);
  }

  // Y = x0 + s k, in the embedding: the stages are not projected.
  void add(double s, const std::vector<double>& k) {
    const double* a = x0_.data();
    double* y = Y_.data();
    for (std::size_t j = 0; j < k.size(); ++j) y[j] = a[j] + s * k[j];
  }

  void finish(double h, State& x) const {
    const double s = h / 6.0;
    const double* a = x0_.data();
    double* y = x.data();
    for (std::size_t j = 0; j < k_[0].size(); ++j)
      y[j] = a[j] + s * (k_[0][j] + 2.0 * (k_[1][j] + k_[2][j]) + k_[3][j]);
    for (const detail::Block& b : blocks_) b.factor->project(b.count, y + b.x);
  }

  std::shared_ptr<const StateSpace> space_;
  std::vector<detail::Block> blocks_;
  State x0_, Y_;
  std::vector<double> f_;
  std::vector<double> k_[4];
};

}  // namespace

std::unique_ptr<Integrator> make_rk4(std::shared_ptr<const StateSpace> space) {
  return std::make_unique<Rk4>(std::move(space));
}

}  // namespace multilift

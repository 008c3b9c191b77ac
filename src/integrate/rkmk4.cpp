// Runge–Kutta–Munthe-Kaas method of order 4 on a product of factors, in the form of the
// classical RK4 coefficients that needs two commutators per step instead of the three
// truncated dexp⁻¹ series (Munthe-Kaas and Owren 1999; docs/model.md):
//   K1 = f(x0),  K2 = f(exp(h/2 K1)·x0),  K3 = f(exp(h/2 K2 - h²/8 [K1, K2])·x0),
//   K4 = f(exp(h K3)·x0),  x1 = exp(h/6 (K1 + 2K2 + 2K3 + K4) - h²/12 [K1, K4])·x0.
// K are elements of the product algebra; each factor turns the field into its algebra
// element, acts, and brackets (state_space.hpp).
#include <memory>
#include <vector>

#include "multilift/integrate/integrator.hpp"
#include "product.hpp"

namespace multilift {
namespace {

class Rkmk4 final : public Integrator {
 public:
  explicit Rkmk4(std::shared_ptr<const StateSpace> space)
      : space_(std::move(space)),
        blocks_(detail::blocks_of(*space_)),
        x0_(space_),
        Y_(space_),
        K_{std::vector<double>(space_->algebra()), std::vector<double>(space_->algebra()),
           std::vector<double>(space_->algebra()), std::vector<double>(space_->algebra())},
        U_(space_->algebra()) {}

  std::string name() const override { return "rkmk4"; }

  void step(double t, double h, State& x, VectorField& field) override {
    detail::require_space(x, *space_);
    x0_ = x;  // x stays untouched until the step completes
    Y_.copy_modes(x);  // a step never switches a mode: its stages are in x's
    algebra_of(t, x0_, field, K_[0]);
    scale(0.5 * h, K_[0]);
    act(x0_, Y_);
    algebra_of(t + 0.5 * h, Y_, field, K_[1]);
    scale(0.5 * h, K_[1]);
    add_bracket(-h * h / 8.0, K_[0], K_[1]);
    act(x0_, Y_);
    algebra_of(t + 0.5 * h, Y_, field, K_[2]);
    scale(h, K_[2]);
    act(x0_, Y_);
    algebra_of(t + h, Y_, field, K_[3]);
    combine(h);
    add_bracket(-h * h / 12.0, K_[0], K_[3]);
    act(x0_, x);
  }

 private:
  // The algebra element of the field at x, i.e. the frozen field of the stage: the field
  // is written into k, which the factors that need it complete in place.
  void algebra_of(double t, const State& x, VectorField& field, std::vector<double>& k) {
    field.evaluate(t, x, k.data());
    for (const detail::Block& b : blocks_)
      if (b.completes_algebra) b.factor->complete_algebra(b.count, x.data() + b.x, k.data() + b.a);
  }

  void scale(double s, const std::vector<double>& k) {
    for (std::size_t j = 0; j < U_.size(); ++j) U_[j] = s * k[j];
  }

  // U = h/6 (K1 + 2 K2 + 2 K3 + K4)
  void combine(double h) {
    const double s = h / 6.0;
    for (std::size_t j = 0; j < U_.size(); ++j)
      U_[j] = s * (K_[0][j] + 2.0 * (K_[1][j] + K_[2][j]) + K_[3][j]);
  }

  // U += s [a, b] on the non-abelian factors.
  void add_bracket(double s, const std::vector<double>& a, const std::vector<double>& b) {
    for (const detail::Block& blk : blocks_)
      if (!blk.abelian)
        blk.factor->add_bracket(blk.count, s, a.data() + blk.a, b.data() + blk.a,
                                U_.data() + blk.a);
  }

  // x = exp(U) · x0
  void act(const State& x0, State& x) const {
    for (const detail::Block& b : blocks_)
      b.factor->act(b.count, U_.data() + b.a, x0.data() + b.x, x.data() + b.x);
  }

  std::shared_ptr<const StateSpace> space_;
  std::vector<detail::Block> blocks_;
  State x0_, Y_;
  std::vector<double> K_[4];
  std::vector<double> U_;
};

}  // namespace

std::unique_ptr<Integrator> make_rkmk4(std::shared_ptr<const StateSpace> space) {
  return std::make_unique<Rkmk4>(std::move(space));
}

}  // namespace multilift

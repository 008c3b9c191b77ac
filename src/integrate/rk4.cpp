// Classical RK4 on the embedded coordinates (y, ẏ, q_i, ω_i, R_i, Ω_i) ∈ R^(6+18n),
// followed by projection back onto the manifold: q_i normalised, ω_i projected onto
// the tangent plane of the new q_i, R_i replaced by its orthogonal polar factor.
// The baseline most users know; rkmk4 keeps the constraints without projection.
#include <memory>

#include "multilift/geometry/so3.hpp"
#include "stage.hpp"

namespace multilift {
namespace {

struct Derivative {
  Vec3 y, v;
  std::vector<Vec3> q, w, W;
  std::vector<Mat3> R;
  explicit Derivative(std::size_t n) : q(n), w(n), W(n), R(n) {}
};

class Rk4 final : public Integrator {
 public:
  explicit Rk4(const Model& model)
      : model_(model),
        n_(model.n()),
        x0_(n_),
        Y_(n_),
        stage_(n_),
        k_{Derivative(n_), Derivative(n_), Derivative(n_), Derivative(n_)} {}

  std::string name() const override { return "rk4"; }

  void step(double t, double h, State& x, InputSource& inputs) override {
    x0_ = x;
    field(t, x0_, inputs, k_[0]);
    add(x0_, 0.5 * h, k_[0], Y_);
    field(t + 0.5 * h, Y_, inputs, k_[1]);
    add(x0_, 0.5 * h, k_[1], Y_);
    field(t + 0.5 * h, Y_, inputs, k_[2]);
    add(x0_, h, k_[2], Y_);
    field(t + h, Y_, inputs, k_[3]);
    finish(h, x);
  }

 private:
  void field(double t, const State& x, InputSource& inputs, Derivative& k) {
    detail::evaluate_stage(model_, inputs, t, x, stage_);
    k.y = x.y_dot;
    k.v = stage_.a.y_ddot;
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleState& xi = x.vehicles[i];
      k.q[i] = xi.omega.cross(xi.q);            // (1)
      k.w[i] = stage_.a.omega_dot[i];           // (6)
      k.R[i].noalias() = xi.R * hat(xi.Omega);  // (2)
      k.W[i] = stage_.a.Omega_dot[i];           // (7)
    }
  }

  void add(const State& x0, double s, const Derivative& k, State& x) const {
    x.y = x0.y + s * k.y;
    x.y_dot = x0.y_dot + s * k.v;
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleState& a = x0.vehicles[i];
      VehicleState& b = x.vehicles[i];
      b.q = a.q + s * k.q[i];
      b.omega = a.omega + s * k.w[i];
      b.R = a.R + s * k.R[i];
      b.Omega = a.Omega + s * k.W[i];
    }
  }

  void finish(double h, State& x) const {
    const double s = h / 6.0;
    // Evaluated to a plain Vec3/Mat3: an Eigen expression would outlive m's temporaries.
    const auto sum = [&](const auto& m) {
      return decltype(m(0))(s * (m(0) + 2.0 * (m(1) + m(2)) + m(3)));
    };
    x.y = x0_.y + sum([&](int j) { return k_[j].y; });
    x.y_dot = x0_.y_dot + sum([&](int j) { return k_[j].v; });
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleState& a = x0_.vehicles[i];
      VehicleState& b = x.vehicles[i];
      const Vec3 q = a.q + sum([&](int j) { return k_[j].q[i]; });
      b.q = q.normalized();
      const Vec3 w = a.omega + sum([&](int j) { return k_[j].w[i]; });
      b.omega = w - b.q.dot(w) * b.q;
      b.R = reorthonormalize(a.R + sum([&](int j) -> Mat3 { return k_[j].R[i]; }));
      b.Omega = a.Omega + sum([&](int j) { return k_[j].W[i]; });
    }
  }

  const Model& model_;
  std::size_t n_;
  State x0_, Y_;
  detail::StageBuffers stage_;
  Derivative k_[4];
};

}  // namespace

std::unique_ptr<Integrator> make_rk4(const Model& model) {
  return std::make_unique<Rk4>(model);
}

}  // namespace multilift

// Runge–Kutta–Munthe-Kaas method of order 4 (Munthe-Kaas 1999) on
// R³ × R³ × (TS² × SO(3) × R³)ⁿ, with the classical RK4 coefficients.
//
// Group actions, each exact on its manifold:
//   load (y, ẏ):     translation, an abelian group;
//   link (q_i, ω_i):  SE(3) ∋ (A, a) acting on TS² by (q, ω) ↦ (A q, A ω + a × A q),
//                    which keeps |q| = 1 and q·ω = 0; the vector field is the algebra
//                    element (ω_i, q_i × ω̇_i), since (q × ω̇) × q = ω̇ for ω̇ ⊥ q (6);
//   attitude R_i:    R ↦ R exp(θ̂), body-frame increments θ with θ̇ = dexp⁻¹_{-θ}(Ω) (2);
//   body rate Ω_i:   translation.
// dexp⁻¹_u(v) = v - ½[u, v] + 1/12 [u, [u, v]] is truncated after the terms order 4 needs.
#include <memory>

#include "multilift/geometry/so3.hpp"
#include "stage.hpp"

namespace multilift {
namespace {

// An element of the Lie algebra of the product group, one per stage.
struct Algebra {
  Vec3 y, v;                // load translation
  std::vector<Vec3> w, r;   // link: se(3) element (rotation w, translation r)
  std::vector<Vec3> theta;  // attitude, body frame
  std::vector<Vec3> W;      // body rate translation
  explicit Algebra(std::size_t n) : w(n), r(n), theta(n), W(n) {}
};

class Rkmk4 final : public Integrator {
 public:
  explicit Rkmk4(const Model& model)
      : model_(model),
        n_(model.n()),
        x0_(n_),
        Y_(n_),
        stage_(n_),
        K_{Algebra(n_), Algebra(n_), Algebra(n_), Algebra(n_)},
        U_(n_) {}

  std::string name() const override { return "rkmk4"; }

  void step(double t, double h, State& x, InputSource& inputs) override {
    x0_ = x;
    field(t, x0_, inputs, K_[0]);
    static constexpr double c[3] = {0.5, 0.5, 1.0};
    for (int s = 1; s < 4; ++s) {
      scale(c[s - 1] * h, K_[s - 1], U_);
      act(U_, x0_, Y_);
      field(t + c[s - 1] * h, Y_, inputs, K_[s]);
      dexp_inverse(U_, K_[s]);
    }
    combine(h);
    act(U_, x0_, x);
  }

 private:
  // Algebra element of the vector field at x, i.e. the frozen field of the stage.
  void field(double t, const State& x, InputSource& inputs, Algebra& k) {
    detail::evaluate_stage(model_, inputs, t, x, stage_);
    const Accelerations& a = stage_.a;
    k.y = x.y_dot;
    k.v = a.y_ddot;
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleState& xi = x.vehicles[i];
      k.w[i] = xi.omega;                    // (1) q̇ = ω × q
      k.r[i] = xi.q.cross(a.omega_dot[i]);  // (6) through the TS² action
      k.theta[i] = xi.Omega;                // (2) Ṙ = R Ω̂
      k.W[i] = a.Omega_dot[i];              // (7)
    }
  }

  static void scale(double s, const Algebra& k, Algebra& u) {
    u.y = s * k.y;
    u.v = s * k.v;
    for (std::size_t i = 0; i < k.w.size(); ++i) {
      u.w[i] = s * k.w[i];
      u.r[i] = s * k.r[i];
      u.theta[i] = s * k.theta[i];
      u.W[i] = s * k.W[i];
    }
  }

  // U_ = h/6 (K1 + 2 K2 + 2 K3 + K4)
  void combine(double h) {
    const double s = h / 6.0;
    U_.y = s * (K_[0].y + 2.0 * (K_[1].y + K_[2].y) + K_[3].y);
    U_.v = s * (K_[0].v + 2.0 * (K_[1].v + K_[2].v) + K_[3].v);
    for (std::size_t i = 0; i < n_; ++i) {
      U_.w[i] = s * (K_[0].w[i] + 2.0 * (K_[1].w[i] + K_[2].w[i]) + K_[3].w[i]);
      U_.r[i] = s * (K_[0].r[i] + 2.0 * (K_[1].r[i] + K_[2].r[i]) + K_[3].r[i]);
      U_.theta[i] = s * (K_[0].theta[i] + 2.0 * (K_[1].theta[i] + K_[2].theta[i]) + K_[3].theta[i]);
      U_.W[i] = s * (K_[0].W[i] + 2.0 * (K_[1].W[i] + K_[2].W[i]) + K_[3].W[i]);
    }
  }

  // k ← dexp⁻¹_u(k) on the non-abelian factors.
  static void dexp_inverse(const Algebra& u, Algebra& k) {
    for (std::size_t i = 0; i < k.w.size(); ++i) {
      // se(3): [(w1, r1), (w2, r2)] = (w1 × w2, w1 × r2 - w2 × r1)
      const Vec3 b1_w = u.w[i].cross(k.w[i]);
      const Vec3 b1_r = u.w[i].cross(k.r[i]) - k.w[i].cross(u.r[i]);
      const Vec3 b2_w = u.w[i].cross(b1_w);
      const Vec3 b2_r = u.w[i].cross(b1_r) - b1_w.cross(u.r[i]);
      k.w[i] += -0.5 * b1_w + (1.0 / 12.0) * b2_w;
      k.r[i] += -0.5 * b1_r + (1.0 / 12.0) * b2_r;
      // Right-trivialised SO(3): θ̇ = Ω + ½ θ × Ω + 1/12 θ × (θ × Ω)
      const Vec3 c1 = u.theta[i].cross(k.theta[i]);
      k.theta[i] += 0.5 * c1 + (1.0 / 12.0) * u.theta[i].cross(c1);
    }
  }

  // x = exp(u) · x0
  void act(const Algebra& u, const State& x0, State& x) const {
    x.y = x0.y + u.y;
    x.y_dot = x0.y_dot + u.v;
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleState& a = x0.vehicles[i];
      VehicleState& b = x.vehicles[i];
      const Vec3& w = u.w[i];
      const auto k = rodrigues_coefficients(w.norm());
      const Vec3 wq = w.cross(a.q), ww = w.cross(a.omega);
      b.q = a.q + k.a * wq + k.b * w.cross(wq);                // A q
      const Vec3 Aw = a.omega + k.a * ww + k.b * w.cross(ww);  // A ω
      const Vec3 wr = w.cross(u.r[i]);
      const Vec3 a_tr = u.r[i] + k.b * wr + k.c * w.cross(wr);  // a = J_l(w) r, SE(3) exp
      b.omega = Aw + a_tr.cross(b.q);
      b.R.noalias() = a.R * exp_so3(u.theta[i]);
      b.Omega = a.Omega + u.W[i];
    }
  }

  const Model& model_;
  std::size_t n_;
  State x0_, Y_;  // x stays untouched until the step completes
  detail::StageBuffers stage_;
  Algebra K_[4];
  Algebra U_;
};

}  // namespace

std::unique_ptr<Integrator> make_rkmk4(const Model& model) {
  return std::make_unique<Rkmk4>(model);
}

}  // namespace multilift

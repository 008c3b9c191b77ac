// Runge–Kutta–Munthe-Kaas method of order 4 on R³ × R³ × (TS² × SO(3) × R³)ⁿ, the form
// of the classical RK4 coefficients that needs two commutators per step instead of the
// three truncated dexp⁻¹ series (Munthe-Kaas and Owren 1999):
//   K1 = f(x0),  K2 = f(exp(h/2 K1)·x0),  K3 = f(exp(h/2 K2 - h²/8 [K1, K2])·x0),
//   K4 = f(exp(h K3)·x0),  x1 = exp(h/6 (K1 + 2K2 + 2K3 + K4) - h²/12 [K1, K4])·x0.
//
// Group actions, each exact on its manifold:
//   load (y, ẏ):     translation, an abelian group;
//   link (q_i, ω_i):  SE(3) ∋ (A, a) acting on TS² by (q, ω) ↦ (A q, A ω + a × A q),
//                    which keeps |q| = 1 and q·ω = 0; the vector field is the algebra
//                    element (ω_i, q_i × ω̇_i), since (q × ω̇) × q = ω̇ for ω̇ ⊥ q (6);
//   attitude R_i:    R ↦ R exp(θ̂), body-frame increments θ with θ̇ = dexp⁻¹_{-θ}(Ω) (2);
//   body rate Ω_i:   translation.
// The attitude is moved from the right, so its bracket carries the opposite sign.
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
    scale(0.5 * h, K_[0], U_);
    act(U_, x0_, Y_);
    field(t + 0.5 * h, Y_, inputs, K_[1]);
    scale(0.5 * h, K_[1], U_);
    add_bracket(-h * h / 8.0, K_[0], K_[1], U_);
    act(U_, x0_, Y_);
    field(t + 0.5 * h, Y_, inputs, K_[2]);
    scale(h, K_[2], U_);
    act(U_, x0_, Y_);
    field(t + h, Y_, inputs, K_[3]);
    combine(h);
    add_bracket(-h * h / 12.0, K_[0], K_[3], U_);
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

  // u ← u + s [a, b] on the non-abelian factors.
  static void add_bracket(double s, const Algebra& a, const Algebra& b, Algebra& u) {
    for (std::size_t i = 0; i < a.w.size(); ++i) {
      // se(3): [(w1, r1), (w2, r2)] = (w1 × w2, w1 × r2 - w2 × r1)
      u.w[i] += s * a.w[i].cross(b.w[i]);
      u.r[i] += s * (a.w[i].cross(b.r[i]) - b.w[i].cross(a.r[i]));
      // so(3) acting from the right: the bracket of body-frame increments is -θ1 × θ2
      u.theta[i] -= s * a.theta[i].cross(b.theta[i]);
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

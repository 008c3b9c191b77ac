#pragma once
// The geometric controllers of Lee, Sreenath and Kumar (CDC 2013), Section III: the
// formation laws (12)–(26) for the load and links and the attitude law (27)–(30), with
// exact feedforward derivatives computed along the closed loop of the simplified
// model (docs/model.md, "Feedforward").
#include <memory>
#include <vector>

#include "multilift/control/controller_config.hpp"
#include "multilift/control/input_source.hpp"
#include "multilift/model/model.hpp"
#include "multilift/reference/reference.hpp"

namespace multilift {

namespace detail {
class LawKernel;
}

struct VehicleControl {
  Vec3 q_d = e3;                    // q_id, (18) or given
  Vec3 omega_d = Vec3::Zero();      // ω_id = q_id × q̇_id
  Vec3 omega_d_dot = Vec3::Zero();  // ω̇_id
  Vec3 e_q = Vec3::Zero();          // (23)
  Vec3 e_omega = Vec3::Zero();      // (23)
  Vec3 mu = Vec3::Zero();           // μ_i, (19) or (21)
  Vec3 u = Vec3::Zero();            // u_i, (26)
  Mat3 R_c = Mat3::Identity();      // (28)
  Vec3 Omega_c = Vec3::Zero();      // (R_cᵀ Ṙ_c)^∨
  Vec3 Omega_c_dot = Vec3::Zero();
  Vec3 e_R = Vec3::Zero();  // zero in the simplified model
  Vec3 e_Omega = Vec3::Zero();
  double f = 0.0;         // (29); |u_i| in the simplified model
  Vec3 M = Vec3::Zero();  // (30)
  // The integral term across the link (17.3): the estimate used and its rate.
  Vec3 Dhat = Vec3::Zero(), Dhat_rate = Vec3::Zero();
};

struct ControlOutput {
  Vec3 y_d = Vec3::Zero();
  Vec3 e_y = Vec3::Zero();  // (15)
  Vec3 e_ydot = Vec3::Zero();
  Vec3 F_d = Vec3::Zero();  // (16), or (16.2) for a rigid-body load
  // The rigid-body controller (docs/model.md §16): the load's attitude and body rate errors
  // (16.1) and the desired moment (16.3), body frame; zero for a point load.
  Vec3 e_R0 = Vec3::Zero();
  Vec3 e_Omega0 = Vec3::Zero();
  Vec3 M_d = Vec3::Zero();
  // The integral terms of the load (docs/model.md §17), zero without them: the estimates
  // the law used, (17.1), (17.2), and their rates, which move the controller's states.
  Vec3 Dhat_y = Vec3::Zero(), Dhat_R0 = Vec3::Zero();
  Vec3 Dhat_y_rate = Vec3::Zero(), Dhat_R0_rate = Vec3::Zero();
  // The disturbance observer (docs/model.md §18), zero without it: the estimate F̂_y the
  // law used (18.3). The rate of its state p̂ (18.2) is evaluate()'s alone.
  Vec3 Fhat_y = Vec3::Zero();
  // The rigid-body controller's allocation QP (docs/model.md §19), zero without it: the
  // steps of its solve, the inequalities active, the wrench residual when softened (19.6).
  int alloc_iterations = 0, alloc_active = 0;
  double alloc_slack = 0.0;
  std::vector<VehicleControl> vehicles;
};

class GeometricController final : public InputSource {
 public:
  // Throws SpecError (a std::invalid_argument) if `config` does not validate for
  // model.n(), naming the key; std::invalid_argument if `reference` is null.
  // `keep`, if given, is kept alive with the controller: the model it uses when that is
  // not the plant's (the controller's estimates).
  GeometricController(const Model& model, ControllerConfig config,
                      std::shared_ptr<const Reference> reference,
                      std::shared_ptr<const Model> keep = nullptr);
  ~GeometricController() override;

  // Inputs at (t, x): f_i, M_i (full model) or the thrust vectors u_i (simplified); `u`
  // is resized to n vehicles if needed. Throws ControlSingularity where the law is
  // undefined, std::invalid_argument if x has not n vehicles.
  void evaluate(double t, const State& x, Inputs& u) override;
  const SolveTimes* allocation_times() const override;
  // (17.4) Each estimate of the integral terms beyond its bound scaled back onto it;
  // true if one was. Nothing to do without integral terms.
  bool constrain(State& x) override;

  // Everything the law computes at (t, x). No allocation after the first call.
  void compute(double t, const State& x, ControlOutput& out);

  // With a force allocation (docs/model.md §19), whose solve starts from the last one
  // (smoothing, warm start): makes this law's allocation what `flying`'s was before its
  // last evaluation, so that compute() at that evaluation's (t, x) gives what `flying`
  // gave there, to the bit (the log's rows, taken after the loop's evaluation at the
  // row). With `before_last` false, what it is now: compute() at (t, x) gives what
  // `flying` gives when it is next evaluated there (an observation between steps). For a
  // twin of the law in the loop, which must neither disturb it nor show other numbers;
  // `flying` is a controller of the same model and configuration. Nothing to do without
  // an allocation.
  void recall_allocation(const GeometricController& flying, bool before_last = true);

  const ControllerConfig& config() const { return config_; }
  const Reference& reference() const { return *reference_; }

 private:
  // compute(), filling only f_i, M_i and u_i unless `everything`.
  void solve(double t, const State& x, ControlOutput& out, bool everything);
  std::shared_ptr<const Model> keep_;
  const Model& model_;
  ControllerConfig config_;
  std::shared_ptr<const Reference> reference_;
  // The law for this CPU's vector lanes (src/control/law_kernel.hpp); it keeps references
  // to model_, config_ and *reference_.
  std::unique_ptr<detail::LawKernel> kernel_;
  ControlOutput out_;
};

}  // namespace multilift

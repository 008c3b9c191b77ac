// The geometric controllers' log channels: F_d, |e_y|, |ė_y|, and per vehicle q_id,
// |e_qi|, |e_ωi|, |e_Ri|, |e_Ωi|, ψ_i (the angle between R_i and R_ci) and μ_i; the
// rigid-body controller adds the load's e_R0, e_Ω0 and M_d (docs/model.md §16).
// Recomputed at the logged state, so they are the errors at that instant even when the
// inputs are held.
#include <numbers>
#include <stdexcept>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"

namespace multilift {

const std::vector<ChannelGroup>& control_channel_groups() {
  static const std::vector<ChannelGroup> groups = {
      {false,
       {{"F_d", "Fd", 3, 1, "N", "desired resultant force F_d, (16)"},
        {"e_y", "e_y", 1, 1, "m", "|e_y| = |y - y_d|, (15)", Summary::peak_final},
        {"e_ydot", "e_ydot", 1, 1, "m/s", "|ydot - ydot_d|", Summary::peak_final}}},
      {true,
       {{"q_d", "qd", 3, 1, "", "desired link direction q_id, (18) or given"},
        {"e_q", "e_q", 1, 1, "", "|e_qi|, (23)", Summary::peak_final},
        {"e_omega", "e_w", 1, 1, "rad/s", "|e_omega_i|, (23)", Summary::peak_final},
        {"e_R", "e_R", 1, 1, "", "|e_Ri| (zero in the simplified model)", Summary::peak_final},
        {"e_Omega", "e_W", 1, 1, "rad/s", "|e_Omega_i| (zero in the simplified model)",
         Summary::peak_final},
        {"psi", "psi", 1, 1, "deg",
         "attitude error angle between R_i and R_ci (zero in the simplified model)",
         Summary::peak_final},
        {"mu", "mu", 3, 1, "N", "virtual control mu_i, (19) or (21)"}}}};
  return groups;
}

// Those of a point load's controller and the load's pose errors: every channel a
// geometric controller can log.
const std::vector<ChannelGroup>& rigid_body_channel_groups() {
  static const std::vector<ChannelGroup> groups = [] {
    std::vector<ChannelGroup> g = control_channel_groups();
    g.push_back(
        {false,
         // Signed components: a peak (the largest value) of each would say little, so
         // their figures are of the norm, peak_e_R0 and final_e_R0.
         {{"e_R0", "eR0", 3, 1, "", "load attitude error e_R0, (16.1)", Summary::peak_final_norm},
          {"e_Omega0", "eW0", 3, 1, "rad/s", "load body rate error e_Omega0, (16.1)",
           Summary::peak_final_norm},
          {"M_d", "Md", 3, 1, "N m", "desired moment on the load M_d, body frame, (16.3)"}}});
    return g;
  }();
  return groups;
}

// The integral terms' estimates (§17), after the others when the law has them.
std::vector<ChannelGroup> integral_channel_groups(bool rigid) {
  std::vector<Channel> load = {
      {"Dhat_y", "Dhat_y", 3, 1, "N", "estimate of the force on the load Dhat_y, (17.1)"}};
  if (rigid)
    load.push_back({"Dhat_R0", "Dhat_R0", 3, 1, "N m",
                    "estimate of the moment on the load Dhat_R0, body frame, (17.2)"});
  return {{false, std::move(load)},
          {true,
           {{"Dhat", "Dhat", 3, 1, "N",
             "estimate of the force on the vehicle Dhat_i, (17.3); its part across the link "
             "enters u_i, (16.6')"}}}};
}

// The disturbance observer's estimate (§18), after the integral terms'.
std::vector<ChannelGroup> observer_channel_groups() {
  return {{false,
           {{"Fhat_y", "Fhat_y", 3, 1, "N",
             "observer's estimate of the net external force on the load Fhat_y, (18.3)"}}}};
}

// The allocation QP's (§19), after the observer's; with `barrier` (19.10) its first two
// columns count what the barrier's solve does, which is not what the QP's does.
std::vector<ChannelGroup> allocation_channel_groups(bool barrier) {
  return {{false,
           {{"alloc_iterations", "alloc_iterations", 1, 1, "",
             barrier ? "Newton steps of the barrier allocation's solve at the logged state, "
                       "started as the law in the loop's was there (19.12)"
                     : "steps of the allocation QP's dual method at the logged state, "
                       "warm-started as the law in the loop's was there (19.1)"},
            {"alloc_active", "alloc_active", 1, 1, "",
             barrier ? "inequalities within sqrt(tau/2) of their bound at the barrier "
                       "allocation's solution (19.2)-(19.5), (19.10)"
                     : "inequalities active at the allocation QP's solution (19.2)-(19.5)"},
            {"alloc_slack", "alloc_slack", 1, 1, "N",
             barrier ? "always 0: the barrier allocation is never softened, it stops instead "
                       "(19.10)"
                     : "|P mu - [R_0^T F_d; M_d]|, the wrench the allocation could not give "
                       "within its bounds (19.6); 0 unless softened",
             Summary::peak_final}}}};
}

namespace {

class ControlChannels final : public ChannelSource {
 public:
  ControlChannels(const Model& model, const ControllerConfig& c,
                  std::shared_ptr<const Reference> reference, std::shared_ptr<const Model> keep,
                  const GeometricController* flying)
      : controller_(model, c, std::move(reference), std::move(keep)),
        flying_(flying),
        n_(model.n()),
        rigid_(c.formation == Formation::rigid_body),
        integral_(c.has_integral),
        observer_(c.has_observer),
        allocation_(c.has_allocation && c.allocation.qp()),
        groups_(rigid_ ? rigid_body_channel_groups() : control_channel_groups()) {
    if (integral_)
      for (ChannelGroup& g : integral_channel_groups(rigid_)) groups_.push_back(std::move(g));
    if (observer_)
      for (ChannelGroup& g : observer_channel_groups()) groups_.push_back(std::move(g));
    if (allocation_)
      for (ChannelGroup& g : allocation_channel_groups(c.allocation.barrier > 0.0))
        groups_.push_back(std::move(g));
  }

  const std::vector<ChannelGroup>& groups() const override { return groups_; }

  void follow(ChannelSource& fresh) override {
    const auto* f = dynamic_cast<const ControlChannels*>(&fresh);
    if (f == nullptr) throw std::logic_error("ControlChannels: follows only its own kind");
    flying_ = f->flying_;
  }

  void evaluate(double t, const State& x, double* out) override {
    // The allocation starts from its last solve (smoothing, warm start): this law's from
    // the memory the law in the loop had before its evaluation at this row, so that the
    // row shows that evaluation's numbers, whatever rows were logged before.
    if (flying_ && allocation_) controller_.recall_allocation(*flying_);
    controller_.compute(t, x, out_);
    const auto put3 = [&out](const Vec3& v) {
      *out++ = v.x();
      *out++ = v.y();
      *out++ = v.z();
    };
    put3(out_.F_d);
    *out++ = out_.e_y.norm();
    *out++ = out_.e_ydot.norm();
    const bool full = controller_.config().model == AttitudeModel::full;
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleControl& v = out_.vehicles[i];
      put3(v.q_d);
      *out++ = v.e_q.norm();
      *out++ = v.e_omega.norm();
      *out++ = v.e_R.norm();
      *out++ = v.e_Omega.norm();
      *out++ = full ? rotation_angle_between(x.R(i), v.R_c) * 180.0 / std::numbers::pi : 0.0;
      put3(v.mu);
    }
    if (rigid_) {
      put3(out_.e_R0);
      put3(out_.e_Omega0);
      put3(out_.M_d);
    }
    if (integral_) {
      put3(out_.Dhat_y);
      if (rigid_) put3(out_.Dhat_R0);
      for (std::size_t i = 0; i < n_; ++i) put3(out_.vehicles[i].Dhat);
    }
    if (observer_) put3(out_.Fhat_y);
    if (allocation_) {
      *out++ = out_.alloc_iterations;
      *out++ = out_.alloc_active;
      *out++ = out_.alloc_slack;
    }
  }

 private:
  GeometricController controller_;
  // The law in the loop whose rows these are (with a zero-order hold, the law it samples).
  const GeometricController* flying_;
  std::size_t n_;
  bool rigid_, integral_, observer_, allocation_;
  std::vector<ChannelGroup> groups_;
  ControlOutput out_;
};

}  // namespace

std::unique_ptr<ChannelSource> make_control_channels(const Model& model, const ControllerConfig& c,
                                                     std::shared_ptr<const Reference> reference,
                                                     std::shared_ptr<const Model> keep,
                                                     const GeometricController* flying) {
  return std::make_unique<ControlChannels>(model, c, std::move(reference), std::move(keep), flying);
}

}  // namespace multilift

#include "multilift/sim/scenario_inputs.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "multilift/geometry/so3.hpp"

namespace multilift {
namespace {

// Columns: Fd_x..z, e_y, e_ydot (norms), then per vehicle qd<i>_x..z, e_q<i>, e_w<i>, e_R<i>,
// e_W<i>, psi<i> (degrees between R_i and R_ci), mu<i>_x..z. Recomputed at the logged state, so
// they are the errors at that instant even when the inputs are held.
class ControlChannels final : public Channels {
 public:
  ControlChannels(GeometricController& c, std::size_t n) : c_(c), n_(n) {
    for (const char* a : {"Fd_x", "Fd_y", "Fd_z", "e_y", "e_ydot"}) names_.emplace_back(a);
    for (std::size_t k = 1; k <= n; ++k) {
      const std::string i = std::to_string(k);
      for (const char* a : {"_x", "_y", "_z"}) names_.push_back("qd" + i + a);
      for (const char* e : {"e_q", "e_w", "e_R", "e_W", "psi"}) names_.push_back(e + i);
      for (const char* a : {"_x", "_y", "_z"}) names_.push_back("mu" + i + a);
    }
  }
  const std::vector<std::string>& names() const override { return names_; }
  void evaluate(double t, const State& x, double* out) override {
    c_.compute(t, x, out_);
    const auto put3 = [&out](const Vec3& v) {
      *out++ = v.x();
      *out++ = v.y();
      *out++ = v.z();
    };
    put3(out_.F_d);
    *out++ = out_.e_y.norm();
    *out++ = out_.e_ydot.norm();
    const bool full = c_.config().model == AttitudeModel::full;
    for (std::size_t i = 0; i < n_; ++i) {
      const VehicleControl& v = out_.vehicles[i];
      put3(v.q_d);
      *out++ = v.e_q.norm();
      *out++ = v.e_omega.norm();
      *out++ = v.e_R.norm();
      *out++ = v.e_Omega.norm();
      *out++ =
          full ? rotation_angle_between(x.vehicles[i].R, v.R_c) * 180.0 / std::numbers::pi : 0.0;
      put3(v.mu);
    }
  }

 private:
  GeometricController& c_;
  std::size_t n_;
  std::vector<std::string> names_;
  ControlOutput out_;
};

}  // namespace

std::unique_ptr<Reference> make_reference(const Scenario& s) {
  const ReferenceSpec& r = s.reference;
  if (r.type == "hover") return std::make_unique<HoverReference>(r.point);
  if (r.type == "paper") return paper_reference();
  if (r.type == "sinusoids")
    return std::make_unique<SinusoidReference>(r.offset, r.velocity, r.terms);
  throw std::invalid_argument("unknown reference type '" + r.type + "'");
}

// The channels use a controller of their own, so that logging never disturbs the
// workspace or the hold of the one in the loop.
struct ScenarioInputs::Monitor {
  GeometricController controller;
  ControlChannels channels;
  Monitor(const Model& model, const ControllerConfig& c, std::shared_ptr<const Reference> ref)
      : controller(model, c, std::move(ref)), channels(controller, model.n()) {}
};

ScenarioInputs::ScenarioInputs(const Scenario& s, const Model& model)
    : reference_(make_reference(s)), F_load_(s.payload.external_force) {
  for (const VehicleSpec& v : s.vehicles) F_vehicle_.push_back(v.external_force);
  if (s.controller.type == "open-loop") {
    Inputs u(model.n());
    const OpenLoopSpec& ol = s.controller.open_loop;
    for (std::size_t i = 0; i < model.n(); ++i) {
      u.vehicles[i].f = i < ol.thrust.size() ? ol.thrust[i] : 0.0;
      u.vehicles[i].M = i < ol.moment.size() ? ol.moment[i] : Vec3::Zero();
    }
    open_loop_ = std::make_unique<OpenLoop>(std::move(u));
    inner_ = open_loop_.get();
  } else if (s.controller.type == "relative" || s.controller.type == "inertial") {
    controller_ = std::make_unique<GeometricController>(model, s.controller.geometric, reference_);
    monitor_ = std::make_unique<Monitor>(model, s.controller.geometric, reference_);
    inner_ = controller_.get();
  } else {
    throw std::invalid_argument("unknown controller type '" + s.controller.type + "'");
  }
  if (s.controller.rate > 0.0) {
    held_ = std::make_unique<SampledInputs>(*inner_, s.controller.rate, model.n());
    inner_ = held_.get();
  }
}

ScenarioInputs::~ScenarioInputs() = default;

void ScenarioInputs::evaluate(double t, const State& x, Inputs& u) {
  inner_->evaluate(t, x, u);
  u.F_ext_load = F_load_;
  for (std::size_t i = 0; i < F_vehicle_.size(); ++i) u.vehicles[i].F_ext = F_vehicle_[i];
}

Channels* ScenarioInputs::channels() {
  return monitor_ ? &monitor_->channels : nullptr;
}

std::unique_ptr<ScenarioInputs> make_input_source(const Scenario& s, const Model& model) {
  return std::make_unique<ScenarioInputs>(s, model);
}

}  // namespace multilift

#pragma once
// What a scenario asks for: its inputs (`controller:`), the desired trajectory
// (`reference:`), and the controller's quantities logged as extra CSV columns.
#include <memory>
#include <vector>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/io/scenario.hpp"
#include "multilift/sim/open_loop.hpp"
#include "multilift/sim/reference.hpp"
#include "multilift/sim/sampled_inputs.hpp"
#include "multilift/sim/simulation.hpp"

namespace multilift {

// What a scenario's run applies: its controller (or constant inputs), sampled at
// `controller.rate` if set, plus the constant external forces; with the reference
// and, for the geometric controllers, the extra CSV columns of their errors.
class ScenarioInputs final : public InputSource {
 public:
  // Throws std::invalid_argument if the controller settings do not validate.
  ScenarioInputs(const Scenario& s, const Model& model);
  ~ScenarioInputs() override;
  void evaluate(double t, const State& x, Inputs& u) override;

  std::shared_ptr<const Reference> reference() const { return reference_; }
  GeometricController* controller() { return controller_.get(); }  // null: open loop
  Channels* channels();                                            // null: open loop

 private:
  std::shared_ptr<const Reference> reference_;
  std::unique_ptr<OpenLoop> open_loop_;
  std::unique_ptr<GeometricController> controller_;
  std::unique_ptr<SampledInputs> held_;
  InputSource* inner_ = nullptr;
  Vec3 F_load_;
  std::vector<Vec3> F_vehicle_;
  struct Monitor;
  std::unique_ptr<Monitor> monitor_;
};

std::unique_ptr<ScenarioInputs> make_input_source(const Scenario& s, const Model& model);
std::unique_ptr<Reference> make_reference(const Scenario& s);

}  // namespace multilift

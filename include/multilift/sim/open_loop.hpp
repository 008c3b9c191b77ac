#pragma once
// The input sources a scenario can ask for (`controller:`), the desired trajectory
// (`reference:`), and the controller's quantities logged as extra CSV columns.
#include <memory>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/io/scenario.hpp"
#include "multilift/sim/reference.hpp"
#include "multilift/sim/simulation.hpp"

namespace multilift {

// Constant inputs: `controller: {type: open-loop}`. For checks and drop tests.
class OpenLoop final : public InputSource {
 public:
  explicit OpenLoop(Inputs constant) : u_(std::move(constant)) {}
  void evaluate(double t, const State& x, Inputs& u) override;

 private:
  Inputs u_;
};

// Zero-order hold: the inner source is sampled at t = k/rate, at the state of that
// instant, and held in between, as on a vehicle whose controller runs at `rate` Hz.
// The period must be a whole number of integrator steps, so that every sample falls
// on the first stage of a step.
class SampledInputs final : public InputSource {
 public:
  SampledInputs(InputSource& inner, double rate, std::size_t n);
  void evaluate(double t, const State& x, Inputs& u) override;

 private:
  InputSource& inner_;
  double period_;
  long next_ = 0;  // index of the next sample
  Inputs held_;
};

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

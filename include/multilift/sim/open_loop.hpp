#pragma once
// Constant inputs: `controller: {type: open-loop}`. For checks and drop tests.
#include <memory>

#include "multilift/integrate/integrator.hpp"
#include "multilift/io/scenario.hpp"
#include "multilift/sim/reference.hpp"

namespace multilift {

class OpenLoop final : public InputSource {
 public:
  explicit OpenLoop(Inputs constant) : u_(std::move(constant)) {}
  void evaluate(double t, const State& x, Inputs& u) override;

 private:
  Inputs u_;
};

// The InputSource a validated scenario asks for (its `controller:` section), with the
// scenario's constant external forces included.
std::unique_ptr<InputSource> make_input_source(const Scenario& s, const Model& model);

// The desired load trajectory of a scenario: hover at the initial load position.
std::unique_ptr<Reference> make_reference(const Scenario& s);

}  // namespace multilift

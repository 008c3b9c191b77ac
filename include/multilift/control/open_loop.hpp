#pragma once
// Constant inputs: `controller: {type: open-loop}`. For checks and drop tests.
#include "multilift/control/input_source.hpp"

namespace multilift {

class OpenLoop final : public InputSource {
 public:
  explicit OpenLoop(Inputs constant) : u_(std::move(constant)) {}
  void evaluate(double t, const State& x, Inputs& u) override;

 private:
  Inputs u_;
};

}  // namespace multilift

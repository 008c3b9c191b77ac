#pragma once
// Time steppers on T(R³ × (S² × SO(3))ⁿ), chosen by name:
//   rkmk4  Runge–Kutta–Munthe-Kaas, order 4. Links move by the SE(3) action on TS²,
//          (q, ω) ↦ (A q, A ω + a × A q), and attitudes by R ↦ R exp(θ̂), so |q_i| = 1,
//          q_i·ω_i = 0 and R_iᵀR_i = I hold by construction (to rounding).
//   rk4    classical Runge–Kutta 4 on the embedded coordinates, then q_i normalised,
//          ω_i projected onto the tangent plane and R_i re-orthonormalised.
#include <memory>
#include <string>
#include <vector>

#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

// Supplies the inputs at time t and state x: a controller, or constant inputs.
// Called at every integrator stage.
class InputSource {
 public:
  virtual ~InputSource() = default;
  virtual void evaluate(double t, const State& x, Inputs& u) = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Advances x from t to t + h. Allocates nothing.
  virtual void step(double t, double h, State& x, InputSource& inputs) = 0;
  virtual std::string name() const = 0;
};

// The names accepted by make_integrator, default first.
const std::vector<std::string>& integrator_names();

// Throws std::invalid_argument for an unknown name. The integrator keeps a reference
// to `model`, which must outlive it, and owns a workspace sized for model.n().
std::unique_ptr<Integrator> make_integrator(const std::string& method, const Model& model);

}  // namespace multilift

#pragma once
// Time steppers on a StateSpace, written once over its factors (state_space.hpp) and
// chosen by name from integrator_types():
//   rkmk4  Runge–Kutta–Munthe-Kaas, order 4: every factor moves by its group action,
//          so |q_i| = 1, q_i·ω_i = 0 and R_iᵀR_i = I hold by construction (to rounding).
//   rk4    classical Runge–Kutta 4 on the embedding coordinates, then each factor
//          projected back onto its manifold.
// docs/model.md, "Integrators".
#include <memory>
#include <string>
#include <vector>

#include "multilift/model/state.hpp"
#include "multilift/model/state_space.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

// The right-hand side an integrator advances: at (t, x), the model's field for every
// factor, written into x.space().algebra() numbers laid out as the algebra, each
// element's slot as its factor takes it (state_space.hpp).
class VectorField {
 public:
  virtual ~VectorField() = default;
  virtual void evaluate(double t, const State& x, double* f) = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Advances x from t to t + h. Allocates nothing. x must be of the space the
  // integrator was made for (std::invalid_argument otherwise). The modes of x
  // (State::modes) hold for the whole step: every stage state carries them, and the
  // field is evaluated in them (the hybrid step switches modes between steps).
  virtual void step(double t, double h, State& x, VectorField& field) = 0;
  virtual std::string name() const = 0;
};

// The integrator registry: one entry per method, the default first. A new method is
// a file with its class and a line in this table (src/integrate/integrator.cpp), or,
// defined outside the library, an entry given to register_integrator().
struct IntegratorType {
  const char* name;
  const char* doc;
  int order;  // of convergence; the tests measure it
  std::unique_ptr<Integrator> (*make)(std::shared_ptr<const StateSpace> space);
};
const std::vector<IntegratorType>& integrator_types();
std::vector<std::string> integrator_names();

// Appends a method defined outside the library (a test's, an application's) to the
// registry, after the built-in ones; it is then listed, made by name and accepted in
// scenarios like them. name and doc must outlive every use (string literals). Call it
// before integrators are listed or made on other threads: the registry is not locked.
// Throws std::invalid_argument if the name is taken or make is null.
void register_integrator(const IntegratorType& type);

// Throws std::invalid_argument for an unknown name.
std::unique_ptr<Integrator> make_integrator(const std::string& method,
                                            std::shared_ptr<const StateSpace> space);

// `integrator:` in a scenario.
struct IntegratorSpec {
  std::string method = "rkmk4";
  double step = 1e-3;  // h [s]; the last step of a run is shortened to end at its duration
  void describe(Archive& a);
};

}  // namespace multilift

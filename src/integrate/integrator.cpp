#include "multilift/integrate/integrator.hpp"

#include <stdexcept>

namespace multilift {

std::unique_ptr<Integrator> make_rkmk4(std::shared_ptr<const StateSpace> space);
std::unique_ptr<Integrator> make_rk4(std::shared_ptr<const StateSpace> space);

namespace {

std::vector<IntegratorType>& registry() {
  static std::vector<IntegratorType> types{
      {"rkmk4",
       "Runge-Kutta-Munthe-Kaas of order 4 (two commutators per step): every factor moves by "
       "its group action, so the constraints hold to rounding",
       4, make_rkmk4},
      {"rk4",
       "classical Runge-Kutta 4 on the embedding coordinates, then q_i normalised, omega_i "
       "projected on the tangent plane and R_i replaced by its polar factor",
       4, make_rk4},
  };
  return types;
}

}  // namespace

const std::vector<IntegratorType>& integrator_types() {
  return registry();
}

void register_integrator(const IntegratorType& type) {
  if (type.name == nullptr || type.make == nullptr)
    throw std::invalid_argument("an integrator needs a name and a factory");
  for (const IntegratorType& t : registry())
    if (std::string(t.name) == type.name)
      throw std::invalid_argument("integrator '" + std::string(type.name) +
                                  "' is registered already");
  registry().push_back(type);
}

std::vector<std::string> integrator_names() {
  std::vector<std::string> names;
  for (const IntegratorType& t : integrator_types()) names.emplace_back(t.name);
  return names;
}

std::unique_ptr<Integrator> make_integrator(const std::string& method,
                                            std::shared_ptr<const StateSpace> space) {
  std::string known;
  for (const IntegratorType& t : integrator_types()) {
    if (method == t.name) return t.make(std::move(space));
    known += (known.empty() ? "" : ", ") + std::string(t.name);
  }
  throw std::invalid_argument("unknown integrator '" + method + "' (known: " + known + ")");
}

void IntegratorSpec::describe(Archive& a) {
  a.choice({.key = "method", .doc = "the integration method", .default_doc = nullptr}, method,
           integrator_names(), "method");
  a.number({.key = "step",
            .doc = "the integrator step h; the last step is shortened to end at "
                   "the duration",
            .unit = "s"},
           step, Bound::positive);
}

}  // namespace multilift

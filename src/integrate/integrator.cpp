#include "multilift/integrate/integrator.hpp"

#include <stdexcept>

namespace multilift {

std::unique_ptr<Integrator> make_rkmk4(const Model& model);
std::unique_ptr<Integrator> make_rk4(const Model& model);

const std::vector<std::string>& integrator_names() {
  static const std::vector<std::string> names{"rkmk4", "rk4"};
  return names;
}

std::unique_ptr<Integrator> make_integrator(const std::string& method, const Model& model) {
  if (method == "rkmk4") return make_rkmk4(model);
  if (method == "rk4") return make_rk4(model);
  throw std::invalid_argument("unknown integrator '" + method + "' (known: rkmk4, rk4)");
}

}  // namespace multilift

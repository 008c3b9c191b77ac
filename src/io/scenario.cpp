#include "multilift/io/scenario.hpp"

#include <utility>

namespace multilift {

namespace {

std::string format_what(const std::string& file, int line, const std::string& key,
                        const std::string& message) {
  std::string s;
  s.reserve(file.size() + key.size() + message.size() + 32);
  s.append(file.empty() ? "<scenario>" : file);
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  // A message that concerns the whole file (a syntax error, a missing file) has no key.
  if (!key.empty()) s.append(key).append(": ");
  s.append(message);
  return s;
}

}  // namespace

ScenarioError::ScenarioError(std::string file, int line, std::string key, std::string message)
    : std::runtime_error(format_what(file, line, key, message)),
      file_(std::move(file)),
      key_(std::move(key)),
      message_(std::move(message)),
      line_(line > 0 ? line : 0) {}

ModelParameters model_parameters(const Scenario& s) {
  ModelParameters p;
  p.m_y = s.payload.mass;
  p.g = s.gravity;
  p.vehicles.reserve(s.vehicles.size());
  for (const VehicleSpec& v : s.vehicles) {
    VehicleParameters vp;
    vp.m = v.mass;
    vp.J = v.inertia;
    vp.l = v.link_length;
    p.vehicles.push_back(vp);
  }
  return p;
}

State initial_state(const Scenario& s) {
  State x(s.vehicles.size());
  x.y = s.payload.position;
  x.y_dot = s.payload.velocity;
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleSpec& v = s.vehicles[i];
    VehicleState& xi = x.vehicles[i];
    xi.q = v.link_direction;
    xi.omega = v.link_rate;
    xi.R = v.attitude;
    xi.Omega = v.body_rate;
  }
  return x;
}

}  // namespace multilift

#include "multilift/io/summary_json.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "multilift/version.hpp"

namespace multilift {

namespace {

using nlohmann::ordered_json;

ordered_json vec(const Vec3& v) {
  return ordered_json::array({v.x(), v.y(), v.z()});
}

ordered_json rows(const Mat3& M) {
  ordered_json a = ordered_json::array();
  for (int r = 0; r < 3; ++r) a.push_back(ordered_json::array({M(r, 0), M(r, 1), M(r, 2)}));
  return a;
}

ordered_json vecs(const std::vector<Vec3>& vs) {
  ordered_json a = ordered_json::array();
  for (const Vec3& v : vs) a.push_back(vec(v));
  return a;
}

ordered_json reference_object(const ReferenceSpec& r) {
  ordered_json j;
  j["type"] = r.type;
  if (r.type == "hover") j["point"] = vec(r.point);
  if (r.type != "sinusoids") return j;
  j["offset"] = vec(r.offset);
  j["velocity"] = vec(r.velocity);
  const char* const axes[] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    ordered_json terms = ordered_json::array();
    for (const SinusoidTerm& t : r.terms[a])
      terms.push_back({{"amplitude", t.amplitude},
                       {"angular_frequency", t.angular_frequency},
                       {"phase", t.phase}});
    j[axes[a]] = terms;
  }
  return j;
}

// `n`: the number of vehicles (inverted is written as one flag each, even if empty).
ordered_json controller_object(const ControllerSpec& c, std::size_t n) {
  ordered_json j;
  j["type"] = c.type;
  if (c.type == "open-loop") {
    j["thrust"] = c.open_loop.thrust;
    j["moment"] = vecs(c.open_loop.moment);
    return j;
  }
  const ControllerConfig& g = c.geometric;
  const bool relative = g.formation == Formation::relative;
  j["model"] = g.model == AttitudeModel::full ? "full" : "simplified";
  j["feedforward"] = g.feedforward == Feedforward::exact ? "exact" : "none";
  j["rate"] = c.rate;
  j["gains"] = {{"k_y", g.gains.k_y},        {"k_ydot", g.gains.k_ydot},
                {"k_q", g.gains.k_q},        {"k_omega", g.gains.k_omega},
                {"k_R", g.gains.k_R},        {"k_Omega", g.gains.k_Omega},
                {"epsilon", g.gains.epsilon}};
  j["formation"] = vecs(relative ? g.r_d : g.q_d);
  if (relative)
    j["heading"] = vec(g.s_d);
  else
    j["formation_rate"] = g.q_d_rate;
  ordered_json inverted = ordered_json::array();
  for (std::size_t i = 0; i < n; ++i) inverted.push_back(i < g.inverted.size() && g.inverted[i]);
  j["inverted"] = inverted;
  j["b1"] = vecs(g.b1);
  j["b1_rate"] = g.b1_rate;
  return j;
}

ordered_json scenario_object(const Scenario& s) {
  ordered_json j;
  j["name"] = s.name;
  j["gravity"] = s.gravity;
  j["duration"] = s.duration;
  j["integrator"] = {{"method", s.integrator.method}, {"step", s.integrator.step}};
  j["log"] = {{"every", s.log.every}};
  j["payload"] = {{"mass", s.payload.mass},
                  {"position", vec(s.payload.position)},
                  {"velocity", vec(s.payload.velocity)},
                  {"external_force", vec(s.payload.external_force)}};
  ordered_json vehicles = ordered_json::array();
  for (const VehicleSpec& v : s.vehicles) {
    vehicles.push_back({{"mass", v.mass},
                        {"inertia", rows(v.inertia)},
                        {"link_length", v.link_length},
                        {"link_direction", vec(v.link_direction)},
                        {"link_rate", vec(v.link_rate)},
                        {"attitude", rows(v.attitude)},
                        {"body_rate", vec(v.body_rate)},
                        {"external_force", vec(v.external_force)}});
  }
  j["vehicles"] = vehicles;
  j["reference"] = reference_object(s.reference);
  j["controller"] = controller_object(s.controller, s.vehicles.size());
  return j;
}

ordered_json state_object(const State& x) {
  ordered_json j;
  j["y"] = vec(x.y);
  j["y_dot"] = vec(x.y_dot);
  ordered_json vehicles = ordered_json::array();
  for (const VehicleState& v : x.vehicles)
    vehicles.push_back(
        {{"q", vec(v.q)}, {"omega", vec(v.omega)}, {"R", rows(v.R)}, {"Omega", vec(v.Omega)}});
  j["vehicles"] = vehicles;
  return j;
}

bool holds_objects(const ordered_json& j) {
  if (j.is_object()) return true;
  if (!j.is_array()) return false;
  for (const auto& e : j)
    if (holds_objects(e)) return true;
  return false;
}

// Like dump(2), but vectors and matrices stay on one line ("[1.0, 0.0, 0.0]"), so a
// resolved scenario reads like the YAML it came from.
void dump_readable(const ordered_json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      if (!first) out += ",\n";
      first = false;
      out += pad + ordered_json(key).dump() + ": ";
      dump_readable(value, indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (j.is_array() && !j.empty()) {
    const bool multiline = holds_objects(j);
    out += multiline ? "[\n" : "[";
    bool first = true;
    for (const auto& e : j) {
      if (!first) out += multiline ? ",\n" : ", ";
      first = false;
      if (multiline) out += pad;
      dump_readable(e, indent + 2, out);
    }
    if (multiline) out += "\n" + std::string(static_cast<std::size_t>(indent), ' ');
    out += "]";
  } else {
    out += j.dump();
  }
}

std::string readable(const ordered_json& j) {
  std::string out;
  dump_readable(j, 0, out);
  return out + "\n";
}

}  // namespace

std::string scenario_json(const Scenario& resolved) {
  return readable(scenario_object(resolved));
}

std::string summary_json(const Scenario& resolved, const SimulationOutcome& outcome,
                         const Figures& figures) {
  ordered_json j;
  j["multilift_version"] = version;
  j["status"] = outcome.ok ? std::string("ok") : outcome.error;
  j["steps"] = outcome.steps;
  j["t_final"] = outcome.t_final;
  j["wall_seconds"] = outcome.wall_seconds;
  j["scenario_file"] = resolved.source;
  j["scenario"] = scenario_object(resolved);
  j["final_state"] = state_object(outcome.final_state);
  ordered_json f = ordered_json::object();
  for (const auto& [name, value] : figures) f[name] = value;
  j["figures"] = f;
  // Non-finite numbers (a failed run's last state) become null rather than invalid JSON.
  return readable(j);
}

void write_text_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr)
    throw std::runtime_error("cannot open " + path + " for writing: " + std::strerror(errno));
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int saved = errno;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed)
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(wrote ? errno : saved));
}

}  // namespace multilift

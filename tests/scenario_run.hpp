#pragma once
// Runs a shipped scenario through the library, as `multilift run` does, and keeps every
// logged sample in memory for the tests of the paper's claims.
#include <map>
#include <string>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/scenario_inputs.hpp"
#include "multilift/sim/simulation.hpp"

namespace multilift::testing {

inline std::string scenario_path(const std::string& name) {
  return std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

struct Row {
  double t;
  State x;
  Inputs u;
  std::vector<double> tension;
  Vec3 y_d;
  std::vector<double> extra;
};

struct ScenarioRun {
  Scenario scenario;
  SimulationOutcome outcome;
  std::vector<std::string> channels;
  std::vector<Row> rows;
  // Value of the channel `name` in row k.
  double at(std::size_t k, const std::string& name) const {
    for (std::size_t c = 0; c < channels.size(); ++c)
      if (channels[c] == name) return rows[k].extra[c];
    throw std::out_of_range("no channel " + name);
  }
  Vec3 vec(std::size_t k, const std::string& prefix) const {
    return {at(k, prefix + "_x"), at(k, prefix + "_y"), at(k, prefix + "_z")};
  }
  // Largest value of channel `name` over rows with t in [t0, t1].
  double max_over(const std::string& name, double t0, double t1) const {
    double m = 0.0;
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (rows[k].t >= t0 - 1e-12 && rows[k].t <= t1 + 1e-12)
        m = std::max(m, std::abs(at(k, name)));
    return m;
  }
};

class Recorder final : public SampleSink {
 public:
  explicit Recorder(ScenarioRun& r) : r_(r) {}
  void write(const Sample& s) override {
    r_.rows.push_back({s.t, s.x, s.u, s.a.tension, s.y_d, {s.extra.begin(), s.extra.end()}});
  }

 private:
  ScenarioRun& r_;
};

inline ScenarioRun run_scenario(const std::string& name,
                                const std::vector<std::string>& sets = {}) {
  ScenarioRun r;
  r.scenario = load_scenario_file(scenario_path(name), sets);
  const Model model(model_parameters(r.scenario));
  ScenarioInputs inputs(r.scenario, model);
  if (inputs.channels()) r.channels = inputs.channels()->names();
  SimulationConfig config;
  config.duration = r.scenario.duration;
  config.step = r.scenario.integrator.step;
  config.log_stride = static_cast<std::size_t>(std::llround(r.scenario.log.every / config.step));
  config.method = r.scenario.integrator.method;
  Recorder rec(r);
  r.outcome = simulate(model, initial_state(r.scenario), inputs, *inputs.reference(), config, rec,
                       nullptr, inputs.channels());
  return r;
}

}  // namespace multilift::testing

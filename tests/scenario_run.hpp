#pragma once
// Runs a shipped scenario through the Simulator, as `multilift run` does, and keeps
// every logged row in memory for the tests of the paper's claims.
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"

namespace multilift::testing {

inline std::string scenario_path(const std::string& name) {
  return std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

struct ScenarioRun {
  Scenario scenario;
  RunOutcome outcome;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  std::size_t column(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return c;
    throw std::out_of_range("no column " + name);
  }
  // Value of the column `name` in row k.
  double at(std::size_t k, const std::string& name) const { return rows[k][column(name)]; }
  double t(std::size_t k) const { return at(k, "t"); }
  Vec3 vec(std::size_t k, const std::string& prefix) const {
    return {at(k, prefix + "_x"), at(k, prefix + "_y"), at(k, prefix + "_z")};
  }
  // Largest |value| of column `name` over rows with t in [t0, t1].
  double max_over(const std::string& name, double t0, double t1) const {
    const std::size_t c = column(name), ct = column("t");
    double m = 0.0;
    for (const auto& row : rows)
      if (row[ct] >= t0 - 1e-12 && row[ct] <= t1 + 1e-12) m = std::max(m, std::abs(row[c]));
    return m;
  }
};

class Recorder final : public SampleSink {
 public:
  explicit Recorder(ScenarioRun& r) : r_(r) {}
  void write(std::span<const double> row) override { r_.rows.emplace_back(row.begin(), row.end()); }

 private:
  ScenarioRun& r_;
};

// A scenario already loaded (and perhaps changed in code), run with every row kept.
inline ScenarioRun run_scenario(const Scenario& s) {
  ScenarioRun r;
  r.scenario = s;
  Simulator sim(r.scenario);
  r.columns = sim.schema().columns();
  Recorder rec(r);
  sim.run(&rec);
  r.outcome = sim.outcome();
  return r;
}

inline ScenarioRun run_scenario(const std::string& name,
                                const std::vector<std::string>& sets = {}) {
  return run_scenario(load_scenario_file(scenario_path(name), sets));
}

}  // namespace multilift::testing

// The cost per step of each real-vehicle feature on the n = 4 paper formation (the run
// of rotors-relative-n4: the paper's trajectory and formation from a start on it), 1 s
// simulated without logging, against the same run without the feature. Run with
// `make bench`; the counter ns_per_step is the wall time per integrator step.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"

using namespace multilift;

namespace {

const std::string paper_relative =
    std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";

// The paper run started on its formation, with attitude gains the rotors can follow.
std::vector<std::string> base() {
  return {"duration=1",
          "payload.position=[0, 0, 0.4]",
          "payload.velocity=[1.6, 0.08, 0]",
          "vehicles.1.link_direction={theta: 270, phi: 30}",
          "vehicles.2.link_direction={theta: 0, phi: 30}",
          "vehicles.3.link_direction={theta: 90, phi: 30}",
          "vehicles.4.link_direction={theta: 180, phi: 30}",
          "controller.b1=[1, 0, 0]",
          "controller.gains.k_R=0.74",
          "controller.gains.k_Omega=0.4"};
}

std::vector<std::string> with(std::vector<std::string> sets, const std::vector<std::string>& more) {
  sets.insert(sets.end(), more.begin(), more.end());
  return sets;
}

const std::string rotors = "{thrust_max: 6, time_constant: 0.03}";
const std::string drag =
    "drag: {payload: {quadratic: 0.01}, vehicles: {linear: 0.1, quadratic: 0.03}}";
const std::string noise =
    "sensing={noise: {y: 0.005, y_dot: 0.02, q: 0.01, omega: 0.02, R: 0.005, Omega: 0.01}, "
    "seed: 1}";

std::vector<std::string> features(const std::string& which) {
  const std::vector<std::string> b = base();
  const std::vector<std::string> lagged{
      "vehicles.1.rotors=" + rotors, "vehicles.2.rotors=" + rotors, "vehicles.3.rotors=" + rotors,
      "vehicles.4.rotors=" + rotors};
  const std::string drag_only = "environment={" + drag + "}";
  const std::string dryden =
      "environment={wind: {mean: [3, 0, 0], turbulence: {intensity: moderate}}, " + drag + "}";
  if (which == "none") return b;
  if (which == "rotors_lag") return with(b, lagged);
  if (which == "drag") return with(b, {drag_only});
  if (which == "dryden_drag") return with(b, {dryden});
  if (which == "none_200Hz") return with(b, {"controller.rate=200"});
  if (which == "noise_200Hz") return with(b, {"controller.rate=200", noise});
  if (which == "rotors_lag_200Hz") return with(with(b, lagged), {"controller.rate=200"});
  if (which == "drag_200Hz") return with(b, {"controller.rate=200", drag_only});
  if (which == "dryden_drag_200Hz") return with(b, {"controller.rate=200", dryden});
  if (which == "all_200Hz")
    return with(with(b, lagged),
                {"controller.rate=200", noise, dryden, "controller.estimates.payload_mass=0.32"});
  throw std::logic_error("unknown feature " + which);
}

void BM_Feature(benchmark::State& state, const std::string& which) {
  const Scenario s = load_scenario_file(paper_relative, features(which));
  std::size_t steps = 0;
  for (auto _ : state) {
    Simulator sim(s);
    sim.run();
    steps += sim.steps();
    benchmark::DoNotOptimize(sim.state().data());
  }
  state.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(steps) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Feature, none, std::string("none"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, rotors_lag, std::string("rotors_lag"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, drag, std::string("drag"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, dryden_drag, std::string("dryden_drag"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, none_200Hz, std::string("none_200Hz"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, noise_200Hz, std::string("noise_200Hz"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, rotors_lag_200Hz, std::string("rotors_lag_200Hz"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, drag_200Hz, std::string("drag_200Hz"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, dryden_drag_200Hz, std::string("dryden_drag_200Hz"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Feature, all_200Hz, std::string("all_200Hz"))->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

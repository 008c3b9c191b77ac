// The cost of a sweep: cases per second of the paper's n = 4 relative run (2 s simulated
// per case, so that a sample takes seconds, not minutes) on 1 and 2 threads, and one case
// through SweepPlan::run (scenario built from the sweep file, metrics from the logged
// rows) against the same scenario on a bare Simulator, without and with its log. Run with
// `make bench`; the counter cases_per_second is the throughput.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "multilift/sim/simulator.hpp"
#include "multilift/sweep/sweep_runner.hpp"

using namespace multilift;

namespace {

const std::string sweep_text =
    "base: paper-relative-n4.yaml\n"
    "set: {duration: 2}\n"
    "grid: {controller.gains.epsilon: [0.1, 0.15, 0.2, 0.25]}\n"
    "random: {samples: 2, seed: 1}\n";

const SweepPlan& plan() {
  static const SweepPlan p(
      parse_sweep(sweep_text, std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/bench.yaml"));
  return p;
}

void BM_SweepCases(benchmark::State& state) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("multilift-bench-sweep-" + std::to_string(::getpid())))
                              .string();
  SweepOptions o;
  o.output = dir;
  o.jobs = static_cast<unsigned>(state.range(0));
  o.restart = true;
  for (auto _ : state) run_sweep(plan(), o);
  std::filesystem::remove_all(dir);
  state.counters["cases_per_second"] = benchmark::Counter(
      static_cast<double>(plan().size() * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SweepCases)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Case 0 (epsilon = 0.1), as the sweep runs it.
void BM_CaseThroughPlan(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(plan().run(0));
}
BENCHMARK(BM_CaseThroughPlan)->Unit(benchmark::kMillisecond);

struct Discard final : SampleSink {
  void write(std::span<const double>) override {}
};

// The same scenario, built once, on a bare Simulator: the cost of the physics alone.
void BM_CaseBareSimulator(benchmark::State& state) {
  const Scenario s = plan().scenario(0);
  for (auto _ : state) {
    Simulator sim(s);
    benchmark::DoNotOptimize(sim.run());
  }
}
BENCHMARK(BM_CaseBareSimulator)->Unit(benchmark::kMillisecond);

// And with its log sampled every 10 ms (log.every), as every case's metrics are.
void BM_CaseBareSimulatorLogged(benchmark::State& state) {
  const Scenario s = plan().scenario(0);
  Discard d;
  for (auto _ : state) {
    Simulator sim(s);
    benchmark::DoNotOptimize(sim.run(&d));
  }
}
BENCHMARK(BM_CaseBareSimulatorLogged)->Unit(benchmark::kMillisecond);

// Building a case's scenario from the sweep file's base and its values.
void BM_CaseScenarioOnly(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(plan().scenario(0));
}
BENCHMARK(BM_CaseScenarioOnly)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

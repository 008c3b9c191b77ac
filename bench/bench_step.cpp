// Integrator throughput against the number of vehicles, the cost of logging (a
// Simulator run that writes trajectory.csv every 10 steps against one that logs only
// its first and last sample) and of cable events. Run with `make bench`.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include "multilift/control/open_loop.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/closed_loop.hpp"
#include "multilift/sim/simulator.hpp"
#include "step_setup.hpp"

using namespace multilift;
using bench::make_setup;
using bench::Setup;

namespace {

void BM_Step(benchmark::State& state, const char* method) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Setup s = make_setup(n);
  OpenLoop inputs(s.u);
  ClosedLoop field(s.model, inputs);
  auto integ = make_integrator(method, s.model.space_ptr());
  State x = s.x0;
  double t = 0.0;
  const double h = 1e-3;
  std::size_t k = 0;
  for (auto _ : state) {
    integ->step(t, h, x, field);
    t += h;
    // Restart now and then so that the free fall never leaves the range of sensible
    // numbers, whatever the iteration count.
    if (++k % 100000 == 0) x = s.x0, t = 0.0;
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["ns_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_Step, rkmk4, "rkmk4")->RangeMultiplier(4)->Range(1, 1024);
BENCHMARK_CAPTURE(BM_Step, rk4, "rk4")->RangeMultiplier(4)->Range(1, 1024);

// Simulator::step() one call at a time (each takes the one-thread guard, an atomic
// compare-and-swap) against step(1000) (one guard for the batch), at n = 4 open loop: the
// difference is what the guard costs a caller that steps singly (Python's Env does).
void BM_SimulatorStep(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  Setup s = make_setup(4);
  const auto model = std::make_shared<Model>(s.model);
  Simulator sim(model, std::make_unique<OpenLoop>(s.u), s.x0, "rkmk4", {100.0, 1e-3, 100000u});
  std::size_t steps = 0;
  for (auto _ : state) {
    if (sim.steps() + batch > 100000) sim.reset();
    if (batch == 1)
      benchmark::DoNotOptimize(sim.step());
    else
      benchmark::DoNotOptimize(sim.step(batch));
    steps += batch;
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatorStep)->Arg(1)->Arg(1000);

class NullSink final : public SampleSink {
 public:
  void write(std::span<const double> row) override { benchmark::DoNotOptimize(row.data()); }
};

// Ten simulated seconds (10,000 steps at h = 1e-3) for n = 4 per iteration, as in a
// typical run, so that opening the file weighs as much as it does in practice.
void BM_Simulate(benchmark::State& state, bool log) {
  Setup s = make_setup(4);
  const auto model = std::make_shared<Model>(s.model);
  const auto path = std::filesystem::temp_directory_path() / "multilift_bench_trajectory.csv";
  for (auto _ : state) {
    Simulator sim(model, std::make_unique<OpenLoop>(s.u), s.x0, "rkmk4",
                  {10.0, 1e-3, log ? 10u : 10000u});
    if (log) {
      CsvWriter csv(path.string(), sim.schema());
      sim.run(&csv);
      csv.close();
    } else {
      NullSink sink;
      sim.run(&sink);
    }
    benchmark::DoNotOptimize(sim.steps());
  }
  std::filesystem::remove(path);
  state.counters["steps_per_s"] = benchmark::Counter(1e4 * static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Simulate, bare, false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Simulate, csv_every_10_steps, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Runs with cable events, each located by trial steps of the integrator (docs/model.md
// §13): the tossed load (6 s, 16 events) and elastic cables on the paper's vehicles at
// h = 1e-2 (restitution 1, about 650 events in 30 ms).
void BM_CableEvents(benchmark::State& state, const char* file, const char* duration) {
  const Scenario scenario =
      load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/" + file, {duration});
  std::size_t events = 0;
  for (auto _ : state) {
    Simulator sim(scenario);
    NullSink sink;
    sim.run(&sink);
    events += sim.cable_events().size();
  }
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(events), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_CableEvents, tossed_load, "scenarios/tossed-load-n3-cables.yaml", "duration=6")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CableEvents, elastic_cables,
                  "tests/data/fuzz/scenario/elastic-cables-bouncing-many-times-a-step.yaml",
                  "duration=0.03")
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

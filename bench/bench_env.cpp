// Environment steps per second of EnvBatch, the C++ side of multilift.VectorEnv: the
// paper's n = 4 relative system, physics at 1 kHz (rkmk4, h = 1e-3), an action every
// 10 steps (100 Hz), the default observation (the law's errors, one evaluation of the
// law per environment step). Arguments: environments, threads. "replace": the action is
// the inputs (a policy flying the vehicles; the law is evaluated only for the
// observation); "add": the action corrects the paper's controller, evaluated at every
// stage. An environment is reset when its episode (10 s) ends, inside the timing.
// Also: 8 runs of the paper's scenario on 1 and 2 threads of a WorkerPool, as
// multilift.run_many runs them. Run with `make bench`.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/env_batch.hpp"
#include "multilift/sim/worker_pool.hpp"

using namespace multilift;

namespace {

const Scenario& paper() {
  static const Scenario s =
      load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml");
  return s;
}

void BM_EnvBatch(benchmark::State& state, InputOverride::Mode mode) {
  const auto N = static_cast<std::size_t>(state.range(0));
  const auto threads = static_cast<unsigned>(state.range(1));
  std::vector<std::shared_ptr<Simulator>> sims;
  for (std::size_t i = 0; i < N; ++i) sims.push_back(std::make_shared<Simulator>(paper()));
  EnvTask task;
  task.substeps = 10;
  task.mode = mode;
  EnvBatch batch(sims, std::vector<Scenario>(N, paper()), task, threads);
  const std::size_t A = batch.action_size();
  // replace: each vehicle's share of the weight, straight up (e3 down); add: no change.
  std::vector<double> actions(N * A, 0.0);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t k = 0; k < batch.n(); ++k)
      if (mode == InputOverride::Mode::replace) actions[i * A + 4 * k] = (0.755 + 0.1) * 9.81;
  std::vector<double> obs(N * batch.observation_size()), reward(N);
  std::vector<unsigned char> terminated(N), truncated(N);
  std::size_t steps = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < N; ++i)
      if (terminated[i] || truncated[i]) {
        batch.simulator(i).reset();
        terminated[i] = truncated[i] = 0;
      }
    batch.step(actions.data(), nullptr, obs.data(), reward.data(), terminated.data(),
               truncated.data());
    steps += N;
  }
  benchmark::DoNotOptimize(obs.data());
  state.counters["env_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

void env_args(benchmark::internal::Benchmark* b) {
  for (int N : {1, 16, 256})
    for (int threads : {1, 2}) b->Args({N, threads});
  b->UseRealTime();
}
BENCHMARK_CAPTURE(BM_EnvBatch, replace, InputOverride::Mode::replace)->Apply(env_args);
BENCHMARK_CAPTURE(BM_EnvBatch, add, InputOverride::Mode::add)->Apply(env_args);

// 8 runs of 10 s each, no log, as run_many runs them: a Simulator per scenario made first,
// then the runs shared by the pool's threads.
void BM_RunMany(benchmark::State& state) {
  const auto threads = static_cast<unsigned>(state.range(0));
  WorkerPool pool(threads);
  for (auto _ : state) {
    std::vector<std::unique_ptr<Simulator>> sims;
    for (int i = 0; i < 8; ++i) sims.push_back(std::make_unique<Simulator>(paper()));
    pool.run(sims.size(), [&](std::size_t i) { sims[i]->run(); });
    benchmark::DoNotOptimize(sims.back()->steps());
  }
}
BENCHMARK(BM_RunMany)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

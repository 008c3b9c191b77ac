// One step of rkmk4 and of rk4 at n = 4, open loop, against a plain scalar C step of the
// same model given by PLAIN_STEP (RK4 in the embedding coordinates with re-normalisation;
// bench/CMakeLists.txt builds it with the library's options), in one run: the
// benchmarks' repetitions interleaved at random, so that a machine whose speed drifts
// slows all three alike, and the ratios of their median rates printed at the end. Without
// PLAIN_STEP the integrators run alone and the ratios are skipped. Run with `make bench`.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "multilift/control/open_loop.hpp"
#include "multilift/integrate/integrator.hpp"
#include "multilift/sim/closed_loop.hpp"
#include "step_setup.hpp"
#ifdef MULTILIFT_PLAIN_STEP
#include "plain_reference.h"
#endif

using namespace multilift;

namespace {

constexpr std::size_t n = 4;
constexpr double h = 1e-3;
// Both free falls are restarted this often, so that their numbers stay sensible.
constexpr std::size_t restart = 100000;

void BM_OpenLoopStep(benchmark::State& state, const char* method) {
  bench::Setup s = bench::make_setup(n);
  OpenLoop inputs(s.u);
  ClosedLoop field(s.model, inputs);
  auto integ = make_integrator(method, s.model.space_ptr());
  State x = s.x0;
  double t = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    integ->step(t, h, x, field);
    t += h;
    if (++k % restart == 0) x = s.x0, t = 0.0;
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_OpenLoopStep, rkmk4, "rkmk4");
BENCHMARK_CAPTURE(BM_OpenLoopStep, rk4, "rk4");

#ifdef MULTILIFT_PLAIN_STEP
void BM_OpenLoopStep_plain(benchmark::State& state) {
  plain_reference_start(static_cast<int>(n));
  std::size_t k = 0;
  for (auto _ : state) {
    plain_reference_step(h);
    if (++k % restart == 0) plain_reference_start(static_cast<int>(n));
    benchmark::DoNotOptimize(plain_reference_load_height());
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OpenLoopStep_plain)->Name("BM_OpenLoopStep/plain");
#endif

// The console's report, and each benchmark's CPU time per step at every repetition.
class Collect final : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, std::vector<double>> seconds_per_step;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && r.iterations > 0)
        seconds_per_step[r.run_name.str()].push_back(r.cpu_accumulated_time /
                                                     static_cast<double>(r.iterations));
    ConsoleReporter::ReportRuns(runs);
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

int main(int argc, char** argv) {
  // Interleaved repetitions unless the command line says otherwise (later flags win).
  std::vector<char*> args(argv, argv + argc);
  std::string reps = "--benchmark_repetitions=9",
              shuffle = "--benchmark_enable_random_interleaving=true",
              time = "--benchmark_min_time=0.2";
  args.insert(args.begin() + 1, {reps.data(), shuffle.data(), time.data()});
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  Collect report;
  benchmark::RunSpecifiedBenchmarks(&report);
  benchmark::Shutdown();

  std::map<std::string, double> per_step;
  for (const auto& [name, v] : report.seconds_per_step) per_step[name] = median(v);
  const auto at = [&](const char* name) {
    const auto it = per_step.find(std::string("BM_OpenLoopStep/") + name);
    return it == per_step.end() ? 0.0 : it->second;
  };
  std::printf("\nopen loop, n = %zu, median of the repetitions:\n", n);
  for (const char* m : {"rkmk4", "rk4", "plain"})
    if (at(m) > 0.0) std::printf("  %-6s %10.0f steps/s\n", m, 1.0 / at(m));
#ifdef MULTILIFT_PLAIN_STEP
  if (at("plain") > 0.0)
    for (const char* m : {"rkmk4", "rk4"})
      if (at(m) > 0.0) std::printf("  %s / plain: %.2f\n", m, at("plain") / at(m));
#else
  std::printf("  the plain reference is absent (no PLAIN_STEP given): no ratios\n");
#endif
  return 0;
}

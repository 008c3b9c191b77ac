// "No heap allocation inside a step": the global allocator is replaced by one that
// counts, and steps after the first must not call it, for both integrators, with
// constant inputs and with the full geometric controller (exact feedforward).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/scenario_inputs.hpp"
#include "support.hpp"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace multilift;

namespace {

long allocations_during(const std::function<void()>& f) {
  const long before = allocations.load();
  f();
  return allocations.load() - before;
}

}  // namespace

TEST(NoAllocation, TheCounterSeesAllocations) {
  std::vector<double>* volatile v = nullptr;
  EXPECT_GE(allocations_during([&] { v = new std::vector<double>(16); }), 2);
  delete v;
}

TEST(NoAllocation, IntegratorStepsWithConstantInputs) {
  const Model model = multilift::testing::heterogeneous_model(4);
  multilift::testing::ConstantInputs src{multilift::testing::busy_inputs(model)};
  for (const char* method : {"rkmk4", "rk4"}) {
    auto integ = make_integrator(method, model);
    State x = multilift::testing::spinning_state(4);
    integ->step(0.0, 1e-3, x, src);
    EXPECT_EQ(allocations_during([&] {
                for (int k = 1; k <= 100; ++k) integ->step(k * 1e-3, 1e-3, x, src);
              }),
              0)
        << method;
  }
}

TEST(NoAllocation, StepsUnderTheGeometricController) {
  const Scenario s =
      load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml");
  const Model model(model_parameters(s));
  ScenarioInputs inputs(s, model);
  auto integ = make_integrator("rkmk4", model);
  State x = initial_state(s);
  integ->step(0.0, 1e-3, x, inputs);
  EXPECT_EQ(allocations_during([&] {
              for (int k = 1; k <= 100; ++k) integ->step(k * 1e-3, 1e-3, x, inputs);
            }),
            0);
}

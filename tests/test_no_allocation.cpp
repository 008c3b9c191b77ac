// "No heap allocation inside a step": the global allocator is replaced by one that
// counts, and steps after the first must not call it, for both integrators, with
// constant inputs and with the full geometric controller (exact feedforward).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"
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
  multilift::testing::ConstantLoop src(model, multilift::testing::busy_inputs(model));
  for (const std::string& method : integrator_names()) {
    auto integ = make_integrator(method, model.space_ptr());
    State x = multilift::testing::spinning_state(4);
    integ->step(0.0, 1e-3, x, src.field);
    EXPECT_EQ(allocations_during([&] {
                for (int k = 1; k <= 100; ++k) integ->step(k * 1e-3, 1e-3, x, src.field);
              }),
              0)
        << method;
  }
}

// The Simulator of a shipped scenario: its steps, and its logged samples, allocate
// nothing after the first.
void expect_simulator_allocates_nothing(const std::string& name,
                                        const std::vector<std::string>& sets = {}) {
  const Scenario s =
      load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/" + name + ".yaml", sets);
  Simulator sim(s);
  sim.sample();
  ASSERT_TRUE(sim.step());
  EXPECT_EQ(allocations_during([&] {
              for (int k = 1; k <= 100; ++k) sim.step();
            }),
            0)
      << name;
  EXPECT_EQ(allocations_during([&] { sim.sample(); }), 0) << name;
  EXPECT_EQ(sim.status(), Status::running) << sim.error();
}

TEST(NoAllocation, SimulatorStepsUnderTheGeometricController) {
  expect_simulator_allocates_nothing("paper-relative-n4");
  expect_simulator_allocates_nothing("paper-inertial-n4-simplified", {"controller.rate=200"});
  expect_simulator_allocates_nothing("spinning-drop-n4", {"payload.external_force=[0.1, 0, 0]"});
  // The rigid-body load's law (docs/model.md §16) and its log channels.
  expect_simulator_allocates_nothing("rigid-triangle-n3");
  // The force allocation as a QP (docs/model.md §19), its bounds binding from the start
  // (tension.min 2.3 N, a cone of 30°: two inequalities active in these steps).
  expect_simulator_allocates_nothing(
      "rigid-box-n4-cables-tilt-qp",
      {"controller.allocation.tension.min=2.3", "controller.allocation.max_angle=30"});
  // The point load's (§19, "The point load"), softened (19.6) in these first steps.
  expect_simulator_allocates_nothing("paper-relative-n4-qp");
  // The barrier's allocation (docs/model.md (19.10)–(19.13)), its Newton steps and the
  // derivatives by the implicit function theorem, the bound binding in effect.
  expect_simulator_allocates_nothing("rigid-box-n4-cables-turn-qp");
  expect_simulator_allocates_nothing(
      "rigid-box-n4-cables-tilt-qp",
      {"controller.allocation.tension.min=2.3", "controller.allocation.max_angle=30",
       "controller.allocation.barrier=0.03"});
  // The point load's barrier (§19, "The barrier on the point load"), tautness binding in
  // effect on the inertial formation from its start, and with the planes (19.22).
  expect_simulator_allocates_nothing(
      "paper-inertial-n4",
      {"controller.allocation={method: qp, tension: {min: 0.5}, max_angle: 75, barrier: 0.01}"});
  expect_simulator_allocates_nothing(
      "paper-relative-n4-qp",
      {"controller.allocation={method: qp, tension: {min: 0.3}, max_angle: 80, barrier: 0.01, "
       "separation: 0.6}"});
}

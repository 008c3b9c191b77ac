// The Simulator: its time grid, what a sample holds column by column, failures, reset,
// a custom input source, the override and applied-force stages, and every entry of
// the controller and disturbance registries run through it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "multilift/control/open_loop.hpp"
#include "multilift/io/csv_writer.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "multilift/sim/diagnostics.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/typed_variant.hpp"
#include "scenario_run.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;

namespace {

Scenario scenario(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_scenario_file(scenario_path(name), sets);
}

// Collects rows.
struct Rows final : SampleSink {
  std::vector<std::vector<double>> rows;
  void write(std::span<const double> row) override { rows.emplace_back(row.begin(), row.end()); }
};

double col(const Simulator& sim, const std::vector<double>& row, const std::string& name) {
  const std::size_t c = sim.schema().column(name);
  EXPECT_LT(c, row.size()) << name;
  return row.at(c);
}

}  // namespace

TEST(Simulator, TheLastStepEndsAtTheDurationAndLaterStepsGoOn) {
  // 0.0105 s at h = 1e-3: ten steps of 1e-3 and a last one of 5e-4.
  Simulator sim(scenario("free-fall-check", {"duration=0.0105"}));
  EXPECT_EQ(sim.scenario_steps(), 11u);
  EXPECT_EQ(sim.time_at(10), 10 * 1e-3);
  EXPECT_EQ(sim.time_at(11), 0.0105);
  EXPECT_EQ(sim.time_at(12), 0.0105 + 1e-3);
  EXPECT_TRUE(sim.advance_to(0.0105));
  EXPECT_EQ(sim.steps(), 11u);
  EXPECT_EQ(sim.status(), Status::finished);
  EXPECT_TRUE(sim.step());
  EXPECT_EQ(sim.time(), 0.0105 + 1e-3);
}

TEST(Simulator, TooManyStepsAreRefusedNotWrapped) {
  // 1e20 steps do not fit a step counter's defined range: a clear error, not a run of 0.
  // The loader refuses it at `duration`; a Scenario filled in code meets the Simulator's check.
  EXPECT_THROW(scenario("free-fall-check", {"duration=1e10", "integrator.step=1e-10"}),
               ScenarioError);
  Scenario s = scenario("free-fall-check", {});
  s.duration = 1e10;
  s.integrator.step = 1e-10;
  EXPECT_THROW(Simulator{s}, std::invalid_argument);
  // A log interval beyond the run logs its first and last rows.
  Simulator sim(scenario("free-fall-check", {"duration=0.05", "log.every=1e300"}));
  Rows rows;
  EXPECT_TRUE(sim.run(&rows));
  EXPECT_EQ(rows.rows.size(), 2u);
}

// A Scenario filled in code with a step that is no positive finite number: a step of
// -1e-3 ran one 10 s step and reported finished; a NaN step one step to t = nan.
TEST(Simulator, AStepThatIsNotPositiveAndFiniteIsRefused) {
  for (const double h : {-1e-3, 0.0, std::nan(""), double(INFINITY)}) {
    EXPECT_THROW((void)step_count(1.0, h), std::invalid_argument) << h;
    Scenario s = scenario("free-fall-check", {});
    s.integrator.step = h;
    EXPECT_THROW(Simulator{s}, std::invalid_argument) << h;
  }
  EXPECT_EQ(step_count(1.0, 0.25), 4u);
}

// advance_to a time no run reaches stepped for ever; a NaN target returned at once.
TEST(Simulator, AdvanceToATimeNoRunReachesIsRefused) {
  Simulator sim(scenario("free-fall-check", {"duration=0.01"}));
  for (const double t : {double(INFINITY), std::nan(""), 1e300})
    EXPECT_THROW((void)sim.advance_to(t), std::invalid_argument) << t;
  EXPECT_EQ(sim.steps(), 0u);
  EXPECT_TRUE(sim.advance_to(0.005));
  EXPECT_EQ(sim.steps(), 5u);
  EXPECT_TRUE(sim.advance_to(0.001));  // already past: no step
  EXPECT_EQ(sim.steps(), 5u);
}

TEST(Simulator, SteppingByHandReachesTheStateOfRun) {
  const Scenario s = scenario("paper-relative-n4", {"duration=0.2"});
  Simulator a(s), b(s);
  Rows rows;
  ASSERT_TRUE(a.run(&rows));
  std::size_t hooks = 0;
  b.on_step([&](const Simulator&) { ++hooks; });
  b.step(b.scenario_steps());
  EXPECT_EQ(hooks, b.scenario_steps());
  ASSERT_EQ(a.state().size(), b.state().size());
  for (std::size_t k = 0; k < a.state().size(); ++k)
    ASSERT_EQ(a.state().data()[k], b.state().data()[k]) << k;
  // One row at t = 0, one every log stride (10 steps) and the last: 21 rows.
  EXPECT_EQ(rows.rows.size(), 21u);
  const auto last = b.sample();
  ASSERT_EQ(last.size(), rows.rows.back().size());
  for (std::size_t k = 0; k < last.size(); ++k) ASSERT_EQ(last[k], rows.rows.back()[k]) << k;
}

TEST(Simulator, EachColumnHoldsWhatItsNameSays) {
  // A state and inputs with every part non-zero; each column of the core schema is
  // compared with the quantity it names, computed here from the model.
  const Scenario s =
      scenario("free-fall-check",
               {"vehicles.1.link_rate=[0, 0.4, 0]", "vehicles.1.body_rate=[0.1, -0.2, 0.3]",
                "vehicles.1.attitude=[[0, -1, 0], [1, 0, 0], "
                "[0, 0, 1]]",
                "payload.velocity=[0.1, 0.2, -0.3]", "controller.moment=[[0.01, 0.02, 0.03]]",
                "payload.external_force=[0.5, 0, 0]"});
  Simulator sim(s);
  sim.step(7);
  const std::vector<double> row(sim.sample().begin(), sim.sample().end());
  const State& x = sim.state();
  const Model& m = sim.model();
  EXPECT_EQ(col(sim, row, "t"), 7e-3);
  for (int k = 0; k < 3; ++k) {
    const std::string a = std::string("_") + "xyz"[k];
    EXPECT_EQ(col(sim, row, "y" + a), x.y()[k]);
    EXPECT_EQ(col(sim, row, "v" + a), x.y_dot()[k]);
    EXPECT_EQ(col(sim, row, "yd" + a), s.payload.position[k]);  // open loop: hover at y(0)
    EXPECT_EQ(col(sim, row, "q1" + a), x.q(0)[k]);
    EXPECT_EQ(col(sim, row, "w1" + a), x.omega(0)[k]);
    EXPECT_EQ(col(sim, row, "W1" + a), x.Omega(0)[k]);
    EXPECT_EQ(col(sim, row, "M1" + a), std::get<OpenLoopSpec>(s.controller).moment[0][k]);
    EXPECT_EQ(col(sim, row, "x1" + a), vehicle_position(m, x, 0)[k]);
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(col(sim, row, "R1_" + std::to_string(k + 1) + std::to_string(c + 1)), x.R(0)(k, c));
  }
  EXPECT_EQ(col(sim, row, "f1"), 7.4);
  Accelerations a(1);
  Inputs u(1);
  u.vehicles[0].f = 7.4;
  u.vehicles[0].M = std::get<OpenLoopSpec>(s.controller).moment[0];
  ExternalForces F(1);
  F.load = Vec3(0.5, 0, 0);
  forward_dynamics(m, x, u, F, a);
  EXPECT_EQ(col(sim, row, "tension1"), a.tension[0]);
  EXPECT_EQ(col(sim, row, "energy"), energy(m, x).total());
  EXPECT_EQ(col(sim, row, "kinetic_internal"), internal_kinetic_energy(m, x));
  EXPECT_EQ(col(sim, row, "power"), input_power(m, x, u, F));
  EXPECT_NE(col(sim, row, "power"), input_power(m, x, u, ExternalForces(1)));  // the force counts
}

TEST(Simulator, AFailedStepKeepsTheStateAndNamesTheTime) {
  Simulator sim(scenario("free-fall-check", {"duration=5", "controller.moment=[[1e200, 0, 0]]"}));
  std::size_t taken = sim.step(5000);
  EXPECT_LT(taken, 5000u);
  EXPECT_EQ(sim.status(), Status::failed);
  EXPECT_NE(sim.error().find("non-finite in the step starting at t = "), std::string::npos)
      << sim.error();
  EXPECT_TRUE(sim.state().finite());
  EXPECT_EQ(sim.steps(), taken);
  Rows rows;
  Simulator again(scenario("free-fall-check", {"duration=5", "controller.moment=[[1e200, 0, 0]]"}));
  EXPECT_FALSE(again.run(&rows));
  EXPECT_EQ(again.outcome().t_final, again.time());
  for (const auto& r : rows.rows)
    for (double v : r) ASSERT_TRUE(std::isfinite(v));
}

TEST(Simulator, ResetStartsTheSameRunAgain) {
  Simulator sim(scenario("paper-relative-n4-simplified", {"controller.rate=200"}));
  sim.step(137);
  const std::vector<double> first(sim.state().data(), sim.state().data() + sim.state().size());
  sim.step(50);
  sim.reset();
  EXPECT_EQ(sim.time(), 0.0);
  sim.step(137);
  for (std::size_t k = 0; k < first.size(); ++k) ASSERT_EQ(sim.state().data()[k], first[k]) << k;
}

TEST(Simulator, AResetLibrarySimulatorSamplesItsHoldAnew) {
  // A Simulator built from an input source keeps that source across reset(); its hold,
  // which last sampled at t = 0.18 s (200 Hz, 185 steps of 1 ms taken), must sample again
  // at t = 0 rather than hold that sample until its next instant (0.185 s). The same run
  // to the bit after the reset.
  const Scenario s = scenario("paper-relative-n4-simplified", {"controller.rate=200"});
  const auto model = std::make_shared<Model>(model_parameters(s));
  ControllerParts parts = make_controller(s.controller, *model, make_reference(s.reference));
  Simulator sim(model, std::move(parts.inputs), initial_state(s), "rkmk4",
                {s.duration, s.integrator.step, 10});
  sim.step(137);
  const std::vector<double> first(sim.state().data(), sim.state().data() + sim.state().size());
  sim.step(48);
  sim.reset();
  sim.step(137);
  for (std::size_t k = 0; k < first.size(); ++k) ASSERT_EQ(sim.state().data()[k], first[k]) << k;
}

// Null parts and an infinite step through the library constructor: the null model
// crashed in the member initialisers, a null disturbance or channel source at their use,
// and a step of inf made a run whose time was nan.
TEST(Simulator, NullPartsAndAnInfiniteStepAreRefused) {
  const Scenario s = scenario("paper-relative-n4-simplified", {"duration=0.01"});
  const auto model = std::make_shared<Model>(model_parameters(s));
  const auto inputs = [&] {
    return make_controller(s.controller, *model, make_reference(s.reference)).inputs;
  };
  EXPECT_THROW(Simulator(nullptr, inputs(), initial_state(s), "rkmk4", {0.01, 1e-3, 1}),
               std::invalid_argument);
  EXPECT_THROW(Simulator(model, inputs(), initial_state(s), "rkmk4", {0.01, INFINITY, 1}),
               std::invalid_argument);
  Simulator sim(model, inputs(), initial_state(s), "rkmk4", {0.01, 1e-3, 1});
  EXPECT_THROW(sim.add_disturbance(nullptr), std::invalid_argument);
  EXPECT_THROW(sim.add_channels(nullptr), std::invalid_argument);
  EXPECT_TRUE(sim.run());
}

// A state off its manifold stepped on without an error: a q_i of 0 stayed 0 with the
// status running, R = 0 too. The constructors and set_state judge it within 1e-9.
TEST(Simulator, AStateOffItsManifoldIsRefused) {
  const Scenario s = scenario("paper-relative-n4-simplified", {"duration=0.01"});
  const auto model = std::make_shared<Model>(model_parameters(s));
  const auto inputs = [&] {
    return make_controller(s.controller, *model, make_reference(s.reference)).inputs;
  };
  const auto refused = [&](const State& x, const std::string& words) {
    try {
      Simulator sim(model, inputs(), x, "rkmk4", {0.01, 1e-3, 1});
      ADD_FAILURE() << "accepted: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  State x = initial_state(s);
  x.q(1).setZero();
  refused(x, "the initial state: vehicle 2's vehicles (q, omega, R, Omega) is off ");
  x = initial_state(s);
  x.R(0).setZero();
  refused(x, "vehicle 1's");
  x = initial_state(s);
  x.R(3) = -Mat3::Identity();  // a reflection: orthogonal, det -1
  refused(x, "vehicle 4's");
  // Within 1e-9, as the loader takes them: accepted.
  x = initial_state(s);
  x.q(2) *= 1.0 + 1e-12;
  Simulator sim(model, inputs(), x, "rkmk4", {0.01, 1e-3, 1});
  State y = x;
  y.q(0) = Vec3(0, 0, 2);
  EXPECT_THROW(sim.set_state(y), std::invalid_argument);
  EXPECT_NO_THROW(sim.set_state(x));
  // A Scenario filled in code meets the same check.
  Scenario z = s;
  z.vehicles[0].link_direction = Vec3::Zero();
  EXPECT_THROW(Simulator{z}, std::invalid_argument);
  EXPECT_TRUE(sim.run());
}

TEST(Simulator, ACustomInputSourceRunsLikeTheScenarioThatSaysTheSame) {
  // The library constructor with constant inputs against the open-loop scenario.
  const Scenario s = scenario("spinning-drop-n4", {"duration=0.5"});
  Simulator from_scenario(s);
  from_scenario.run();
  const auto model = std::make_shared<Model>(model_parameters(s));
  ControllerParts parts = make_controller(s.controller, *model, nullptr);
  Simulator custom(model, std::move(parts.inputs), initial_state(s), "rkmk4",
                   {s.duration, s.integrator.step, 10});
  custom.run();
  for (std::size_t k = 0; k < custom.state().size(); ++k)
    ASSERT_EQ(custom.state().data()[k], from_scenario.state().data()[k]) << k;
}

// A logged row asks the inputs at the state the next step starts from; that step's first
// stage takes them instead of asking again (ClosedLoop::evaluate_all keeps them with the
// instant): one call per step fewer, and the same run to the bit.
TEST(Simulator, TheFirstStageAfterALoggedRowTakesTheRowsInputs) {
  struct Counting final : InputSource {
    std::unique_ptr<InputSource> inner;
    std::size_t calls = 0;
    void evaluate(double t, const State& x, Inputs& u) override {
      ++calls;
      inner->evaluate(t, x, u);
    }
  };
  const Scenario s = scenario("paper-relative-n4", {"duration=0.05"});
  const auto model = std::make_shared<Model>(model_parameters(s));
  const auto make = [&](Counting*& counting) {
    auto c = std::make_unique<Counting>();
    c->inner = make_controller(s.controller, *model, make_reference(s.reference)).inputs;
    counting = c.get();
    return std::make_unique<Simulator>(model, std::move(c), initial_state(s), "rkmk4",
                                       RunClock{s.duration, s.integrator.step, 1});
  };
  Counting *bare_calls = nullptr, *logged_calls = nullptr;
  const auto bare = make(bare_calls), logged = make(logged_calls);
  ASSERT_TRUE(bare->run());
  Rows rows;
  ASSERT_TRUE(logged->run(&rows));
  const std::size_t N = bare->steps();
  ASSERT_EQ(N, 50u);
  EXPECT_EQ(bare_calls->calls, 4 * N);
  ASSERT_EQ(rows.rows.size(), N + 1);
  EXPECT_EQ(logged_calls->calls, 4 * N + 1);  // a call per row, one fewer per step
  for (std::size_t k = 0; k < bare->state().size(); ++k)
    ASSERT_EQ(logged->state().data()[k], bare->state().data()[k]) << k;
  // Stepping by hand logs nothing and takes nothing: four calls per step.
  logged_calls->calls = 0;
  logged->step();
  EXPECT_EQ(logged_calls->calls, 4u);
}

TEST(Simulator, OverrideAndAppliedForces) {
  const Scenario s = scenario("paper-relative-n4", {"duration=0.2"});
  Simulator plain(s), zero(s), pushed(s), replaced(s);
  zero.input_override().set(InputOverride::Mode::add, std::vector<double>(4, 0.0),
                            std::vector<Vec3>(4, Vec3::Zero()));
  pushed.applied_forces().set(Vec3(2.0, 0, 0), {});
  replaced.input_override().set(InputOverride::Mode::replace, std::vector<double>(4, 7.0),
                                std::vector<Vec3>(4, Vec3::Zero()));
  for (Simulator* sim : {&plain, &zero, &pushed, &replaced}) sim->step(100);
  for (std::size_t k = 0; k < plain.state().size(); ++k)
    ASSERT_EQ(plain.state().data()[k], zero.state().data()[k]) << k;
  EXPECT_GT(pushed.state().y().x(), plain.state().y().x());
  EXPECT_EQ(col(replaced, {replaced.sample().begin(), replaced.sample().end()}, "f3"), 7.0);
  EXPECT_THROW(pushed.applied_forces().set(Vec3::Zero(), std::vector<Vec3>(3)),
               std::invalid_argument);
  EXPECT_THROW(zero.input_override().set(InputOverride::Mode::add, {1.0}, {Vec3::Zero()}),
               std::invalid_argument);
}

// Zeros added between steps repeat the run to the bit, also where the law is asked at a
// step's end by the cable events' guard (which keeps its inputs for the next step) and
// its force allocation starts each solve from the last (smoothing, the barrier): a change
// of the override must not make the law solve twice at one instant. Without the kept
// inner inputs (InputOverride) the tilted box with smoothing 1 was 2e-16 off after one
// step and 3e-6 m after 1 s; the point load on cables 4e-4.
TEST(Simulator, ZerosAddedBetweenStepsRepeatTheRunWithAnAllocationsMemory) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"rigid-box-n4-cables-tilt-qp", {"duration=0.3", "controller.allocation.smoothing=1"}},
      {"rigid-box-n4-cables-turn-qp", {"duration=0.3"}},
      {"paper-relative-n4-qp",
       {"duration=0.3", "controller.allocation.smoothing=1", "vehicles.1.link.type=cable",
        "vehicles.2.link.type=cable", "vehicles.3.link.type=cable", "vehicles.4.link.type=cable"}}};
  for (const auto& [name, sets] : cases) {
    const Scenario s = scenario(name, sets);
    Simulator plain(s), zero(s), none(s);
    const std::size_t n = plain.state().n();
    for (int k = 0; k < 300; ++k) {
      zero.input_override().set(InputOverride::Mode::add, std::vector<double>(n, 0.0),
                                std::vector<Vec3>(n, Vec3::Zero()));
      none.input_override().set(InputOverride::Mode::none);
      ASSERT_TRUE(plain.step() && zero.step() && none.step()) << name << " step " << k;
    }
    for (std::size_t k = 0; k < plain.state().size(); ++k) {
      ASSERT_EQ(plain.state().data()[k], zero.state().data()[k]) << name << " " << k;
      ASSERT_EQ(plain.state().data()[k], none.state().data()[k]) << name << " " << k;
    }
  }
}

TEST(Simulator, EnergyChangesByTheWorkOfInputsAndExternalForces) {
  // Constant thrust, moment and external forces, no controller: E(T) - E(0) equals the
  // integral of the power column (Simpson over the logged rows, every step, 2 s):
  // both are 4th order in h = 1e-3, so they agree to ~1e-9 of the work's scale.
  const Scenario s = scenario("spinning-drop-n4", {"duration=2", "log.every=0.001",
                                                   "payload.external_force=[0.3, -0.2, 0.1]",
                                                   "vehicles.2.external_force=[0, 0.4, 0]"});
  Simulator sim(s);
  Rows rows;
  ASSERT_TRUE(sim.run(&rows));
  const std::size_t N = rows.rows.size() - 1, P = sim.schema().column("power"),
                    E = sim.schema().column("energy");
  ASSERT_EQ(N % 2, 0u);
  double W = rows.rows[0][P] + rows.rows[N][P], scale = 0.0;
  for (std::size_t k = 1; k < N; ++k) W += (k % 2 ? 4.0 : 2.0) * rows.rows[k][P];
  W *= 1e-3 / 3.0;
  for (const auto& r : rows.rows) scale += std::abs(r[P]) * 1e-3;
  const double dE = rows.rows[N][E] - rows.rows[0][E];
  EXPECT_GT(std::abs(dE), 0.1);
  EXPECT_NEAR(dE, W, 1e-9 * scale);
}

// ---- every entry of the registries ----------------------------------------------------

namespace {

template <class... Ts, class F>
void for_each_controller(std::variant<Ts...>*, F f) {
  (f(Ts::type_name, [](std::size_t n) { return ControllerSpec(Ts::example(n)); }), ...);
}

}  // namespace

TEST(Registries, EveryControllerTypeRunsReadsBackAndLogsItsChannels) {
  std::size_t types = 0;
  for_each_controller(static_cast<ControllerSpec*>(nullptr), [&](const char* name, auto example) {
    // The rigid-body controller needs a rigid-body load with attachments spanning a plane.
    const bool rigid = std::string(name) == RigidBodySpec::type_name;
    Scenario s = rigid ? scenario("rigid-triangle-n3", {"duration=0.05"})
                       : scenario("paper-relative-n4", {"duration=0.05"});
    s.controller = example(s.vehicles.size());
    ASSERT_EQ(type_name_of(s.controller), name);
    // The resolved JSON loads back to the same text.
    const std::string json = scenario_json(s);
    EXPECT_EQ(scenario_json(parse_scenario(json, "again.json")), json) << name;
    Simulator sim(s);
    Rows rows;
    EXPECT_TRUE(sim.run(&rows)) << name << ": " << sim.error();
    ASSERT_FALSE(rows.rows.empty());
    EXPECT_EQ(rows.rows[0].size(), sim.schema().width()) << name;
    for (double v : rows.rows.back()) EXPECT_TRUE(std::isfinite(v)) << name;
    ++types;
  });
  EXPECT_EQ(types, std::variant_size_v<ControllerSpec>);
}

TEST(Registries, DisturbancesAreBuiltOnlyWhenAsked) {
  const Scenario quiet = scenario("paper-relative-n4");
  const Scenario pushed = scenario("paper-relative-n4", {"payload.external_force=[1, 0, 0]"});
  const Model model(model_parameters(quiet));
  for (const DisturbanceType& t : disturbance_types()) {
    EXPECT_NE(std::string(t.name), "");
    EXPECT_NE(std::string(t.doc), "");
    EXPECT_EQ(t.make(quiet, model), nullptr) << t.name;
  }
  EXPECT_FALSE(make_disturbances(pushed, model).empty());
  ExternalForces F(4);
  make_disturbances(pushed, model).evaluate(0.0, initial_state(pushed), F);
  EXPECT_EQ(F.load, Vec3(1, 0, 0));
  EXPECT_EQ(F.vehicles[3], Vec3::Zero());
}

// The inputs a sample kept are dropped when the override changes before the next step:
// the step then acts with the new override, exactly as a simulator that never sampled.
TEST(Simulator, AnOverrideSetAfterASampleActsInTheNextStep) {
  const Scenario s = scenario("paper-relative-n4", {"duration=0.05"});
  Simulator sampled(s), fresh(s);
  sampled.sample();
  const std::vector<double> f(4, 3.0);
  sampled.input_override().set(InputOverride::Mode::replace, f,
                               std::vector<Vec3>(4, Vec3(0.01, 0, 0)));
  fresh.input_override().set(InputOverride::Mode::replace, f,
                             std::vector<Vec3>(4, Vec3(0.01, 0, 0)));
  ASSERT_TRUE(sampled.step());
  ASSERT_TRUE(fresh.step());
  for (std::size_t k = 0; k < fresh.state().size(); ++k)
    ASSERT_EQ(sampled.state().data()[k], fresh.state().data()[k]) << k;
}

namespace {

double warned_figure(const RunOutcome& o, const std::string& name) {
  for (const auto& [k, v] : o.diagnostics)
    if (k == name) return v;
  ADD_FAILURE() << "no figure " << name;
  return 0.0;
}

bool has_warning(const std::vector<std::string>& lines, const std::string& line) {
  for (const std::string& l : lines)
    if (l == line) return true;
  return false;
}

}  // namespace

TEST(RunWarnings, LightVehiclesOnTheDefaultGainsSaturateAndSaySo) {
  // tests/data/light-rotors-n3.yaml: J = 0.012 kg m² vehicles on 0.2-9 N rotors with
  // the default attitude gains (225 N m/rad, 15 N m s/rad) ask for up to ~60 N m of
  // the 1.87 N m the rotors make, and a rotor stays at a limit for 11-24 % of the run,
  // above the 5 % that warns (saturation_warning_share). Each line carries its numbers.
  const Scenario s =
      load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/tests/data/light-rotors-n3.yaml");
  Simulator sim(s);
  ASSERT_TRUE(sim.run(nullptr));
  const RunOutcome o = sim.outcome();
  const double duration = o.t_final;
  ASSERT_NEAR(duration, 5.0, 1e-9);
  char line[256];
  for (std::size_t i = 1; i <= 3; ++i) {
    const std::string k = std::to_string(i);
    const double saturated = warned_figure(o, "saturation_time" + k);
    EXPECT_GT(saturated, 0.05 * duration) << "vehicle " << i;
    std::snprintf(line, sizeof line,
                  "vehicle %zu: a rotor at its limit for %.4g s of %.4g s (%.1f %%)", i, saturated,
                  duration, 100.0 * saturated / duration);
    EXPECT_TRUE(has_warning(o.warnings, line)) << line;
    const double commanded = warned_figure(o, "peak_M_command" + k);
    const double can = sim.model().rotors(i - 1)->largest_moment();
    EXPECT_GT(commanded, 10.0 * can);
    EXPECT_LE(warned_figure(o, "peak_M" + k), can * (1.0 + 1e-12));  // what acted stays within
    std::snprintf(line, sizeof line,
                  "vehicle %zu: moment commanded up to |M| = %.4g N m, above the %.4g N m its "
                  "rotors make at most (largest |M| with every rotor within its limits)",
                  i, commanded, can);
    EXPECT_TRUE(has_warning(o.warnings, line)) << line;
  }
}

// A run whose allocation had to be softened (docs/model.md (19.6)) says so: six vehicles
// each held to 3 N up can not give the circle's wrench (the load weighs less than 18 N),
// so every solve is softened, held off by that bound (named); the tilted box's bounds
// are met at every solve, and no such warning is given. The count is the loop's own (its
// solves, not the log's twin).
// Bounds that contradict each other, whatever the wrench: a separation of 1.2 m between
// the paper's vehicles on links of 0.6 and 0.8 m, each link inside a 45° cone and pulling
// up by at least 0.8 N, leaves no link forces at all. The first solve stops the run and names the
// keys; before, it said only "ended infeasible: no link forces found".
// peak_W<i> is over every state the run passed through, its last included: one step of
// the paper's run from rest (Ω_i(0) = 0) peaks at the Ω_i it reached, exactly; before,
// it said 0, and a flight lost on the step its rate peaks reported the peak too low.
TEST(RunWarnings, PeakBodyRatesIncludeTheLastState) {
  Simulator sim(scenario("paper-relative-n4", {"duration=0.001"}));
  ASSERT_TRUE(sim.run());
  const RunOutcome o = sim.outcome();
  for (std::size_t i = 0; i < 4; ++i) {
    const double reached = sim.state().Omega(i).norm();
    EXPECT_GT(reached, 0.0);
    EXPECT_EQ(warned_figure(o, "peak_W" + std::to_string(i + 1)), reached) << i;
  }
}

// A diverged run's body rate in the warning: before, "%.0f" wrote 1e45 rad/s as 48 digits
// of degrees per second.
TEST(RunWarnings, ADivergedBodyRateIsWrittenInFewDigits) {
  Simulator sim(scenario("paper-relative-n4", {"duration=0.001"}));
  RunDiagnostics d(sim.model().n());
  State x = sim.state();
  for (const double w : {300.0, 1e45}) {
    x.Omega(0) = Vec3(w, 0.0, 0.0);
    const std::size_t n = sim.model().n();
    d.add(1e-3, x, std::vector<double>(n, 10.0), std::vector<double>(n, 0.0),
          std::vector<double>(n, 1.0), std::vector<char>(n, 0), std::vector<double>(n, 0.0));
    std::string said;
    for (const std::string& line : d.warnings(sim.model(), {}))
      if (line.rfind("vehicle 1: body rate up to", 0) == 0) said = line;
    char deg[32];
    std::snprintf(deg, sizeof deg, w < 1e6 ? "(%.0f deg/s)" : "(%.4g deg/s)",
                  w * 180.0 / std::numbers::pi);
    EXPECT_NE(said.find(deg), std::string::npos) << said;
    EXPECT_LT(said.size(), 160u) << said;
  }
}

// The tossed load starts with its cables slack; a run that fails at its first evaluation
// (a reference 1e300 m off makes F_d overflow) said of each "slack for 0 s in 1 interval:
// [0, 0] s". A cable slack for no time is no warning.
TEST(RunWarnings, ACableSlackForNoTimeIsNotSaid) {
  Simulator sim(
      scenario("tossed-load-n3-cables", {"reference={type: hover, point: [1e300, 0, 0]}"}));
  EXPECT_FALSE(sim.run());
  ASSERT_EQ(sim.time(), 0.0) << sim.error();
  for (const std::string& w : sim.outcome().warnings)
    EXPECT_EQ(w.find("was slack for"), std::string::npos) << w;
  // A run that flies keeps them: the same toss to 1 s, slack on its way up.
  Simulator flies(scenario("tossed-load-n3-cables", {"duration=1"}));
  ASSERT_TRUE(flies.run());
  std::size_t said = 0;
  for (const std::string& w : flies.outcome().warnings)
    said += w.rfind("cable ", 0) == 0 && w.find(" was slack for ") != std::string::npos;
  EXPECT_GT(said, 0u);
}

TEST(RunWarnings, AllocationBoundsThatContradictEachOtherAreNamed) {
  Simulator sim(scenario("paper-relative-n4-qp", {"controller.allocation.separation=1.2"}));
  EXPECT_FALSE(sim.step());
  EXPECT_NE(sim.error().find("ended infeasible: no link forces meet its bounds at all, whatever "
                             "the wrench (controller.allocation.tension.min, "
                             "controller.allocation.max_angle and "
                             "controller.allocation.separation contradict each other)"),
            std::string::npos)
      << sim.error();
}

TEST(RunWarnings, ASoftenedAllocationIsSaid) {
  const auto softened_warning = [](const RunOutcome& o) {
    for (const std::string& w : o.warnings)
      if (w.rfind("the force allocation was softened in ", 0) == 0) return w;
    return std::string();
  };
  Simulator beyond(
      scenario("rigid-box-n6-cables-circle",
               {"duration=0.2", "controller.allocation={method: qp, tension: {min: 3}}"}));
  ASSERT_TRUE(beyond.run());
  const RunOutcome o = beyond.outcome();
  ASSERT_TRUE(o.allocation_times);
  EXPECT_EQ(o.allocation_times->softened(), o.allocation_times->count());
  EXPECT_GT(o.allocation_times->max_residual(), 1.0);
  const std::string w = softened_warning(o);
  EXPECT_EQ(w.rfind("the force allocation was softened in " +
                        std::to_string(o.allocation_times->count()) + " of its " +
                        std::to_string(o.allocation_times->count()) + " solves",
                    0),
            0u)
      << w;
  // What kept the forces off the wrench: the tautness bound, the only one given.
  EXPECT_NE(w.find("), held off it by controller.allocation.tension.min: the load does not "
                   "track as the law intends there"),
            std::string::npos)
      << w;
  Simulator within(scenario("rigid-box-n4-cables-tilt-qp", {"duration=0.2"}));
  ASSERT_TRUE(within.run());
  ASSERT_TRUE(within.outcome().allocation_times);
  EXPECT_EQ(within.outcome().allocation_times->softened(), 0u);
  EXPECT_EQ(softened_warning(within.outcome()), "");
}

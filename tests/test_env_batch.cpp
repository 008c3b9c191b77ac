// The WorkerPool and EnvBatch behind multilift.VectorEnv: every item once whatever the
// threads, exceptions and polls, and environments whose results do not depend on the
// batch or the number of threads, bit for bit (docs/python.md, "VectorEnv").
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/env_batch.hpp"
#include "multilift/sim/worker_pool.hpp"
#include "scenario_run.hpp"

using namespace multilift;

namespace {

Scenario scenario(const std::string& name, double duration) {
  Scenario s = load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/" + name);
  s.duration = duration;
  return s;
}

}  // namespace

TEST(WorkerPool, RunsEveryItemOnceForAnyCountAndThreads) {
  for (unsigned threads : {1u, 2u, 3u}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    // Many calls in a row: a worker waking late for one call must not take the next's.
    for (std::size_t count = 0; count < 300; ++count) {
      std::vector<std::atomic<int>> hits(count);
      pool.run(count, [&](std::size_t i) { hits[i].fetch_add(1); });
      for (std::size_t i = 0; i < count; ++i)
        ASSERT_EQ(hits[i].load(), 1) << threads << " " << count;
    }
  }
}

TEST(WorkerPool, ItemsRunOnTheOtherThreadsToo) {
  WorkerPool pool(2);
  std::atomic<int> elsewhere{0};
  const auto caller = std::this_thread::get_id();
  pool.run(64, [&](std::size_t) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    if (std::this_thread::get_id() != caller) ++elsewhere;
  });
  EXPECT_GT(elsewhere.load(), 0);
}

TEST(WorkerPool, AnExceptionIsRethrownAfterEveryItemRan) {
  WorkerPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.run(40,
                        [&](std::size_t i) {
                          ++ran;
                          if (i % 7 == 3) throw std::runtime_error("item " + std::to_string(i));
                        }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 40);
  pool.run(5, [&](std::size_t) { ++ran; });  // still usable
  EXPECT_EQ(ran.load(), 45);
}

TEST(WorkerPool, TheCallerPollsWhileItWaits) {
  WorkerPool pool(2);
  std::atomic<int> polls{0};
  std::atomic<bool> started{false};
  // Item 0 (the caller's) waits until the worker has taken item 1, which takes 200 ms;
  // the caller then waits, polling about every 10 ms: at least 5 polls allow for a
  // loaded machine.
  pool.run(
      2,
      [&](std::size_t i) {
        if (i == 1) {
          started = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(200));
        } else {
          while (!started) std::this_thread::yield();
        }
      },
      [&] { ++polls; });
  EXPECT_GE(polls.load(), 5);
}

class Batch : public ::testing::Test {
 protected:
  // Six environments of the paper's system, each from its own initial state (the load
  // moved by 5 cm per environment) so that they differ.
  static std::vector<std::shared_ptr<Simulator>> simulators(const Scenario& s, std::size_t N) {
    std::vector<std::shared_ptr<Simulator>> sims;
    for (std::size_t i = 0; i < N; ++i) {
      Scenario si = s;
      si.payload.position.x() += 0.05 * static_cast<double>(i);
      sims.push_back(std::make_shared<Simulator>(si));
    }
    return sims;
  }
};

TEST_F(Batch, ResultsDoNotDependOnThreadsOrBatch) {
  const Scenario s = scenario("paper-relative-n4.yaml", 0.1);
  const std::size_t N = 6, steps = 12;
  EnvTask task;
  task.substeps = 10;
  struct Out {
    std::vector<double> obs, reward;
    std::vector<unsigned char> term, trunc;
  };
  auto run = [&](unsigned threads, std::size_t first, std::size_t count) {
    auto sims = simulators(s, first + count);
    sims.erase(sims.begin(), sims.begin() + static_cast<long>(first));
    EnvBatch b(sims, std::vector<Scenario>(count, s), task, threads);
    Out o{std::vector<double>(count * b.observation_size()), std::vector<double>(count),
          std::vector<unsigned char>(count), std::vector<unsigned char>(count)};
    std::vector<Out> all;
    std::vector<double> a(count * b.action_size());
    for (std::size_t k = 0; k < steps; ++k) {
      for (std::size_t j = 0; j < a.size(); ++j)  // small corrections, varying
        a[j] = 0.01 * std::sin(0.7 * static_cast<double>(k) +
                               static_cast<double>(j + first * b.action_size()));
      b.step(a.data(), nullptr, o.obs.data(), o.reward.data(), o.term.data(), o.trunc.data());
      all.push_back(o);
    }
    return all;
  };
  const auto one = run(1, 0, N), two = run(2, 0, N), part = run(2, 2, 3);
  const std::size_t D = one[0].obs.size() / N;
  for (std::size_t k = 0; k < steps; ++k) {
    EXPECT_EQ(one[k].obs, two[k].obs) << k;
    EXPECT_EQ(one[k].reward, two[k].reward) << k;
    EXPECT_EQ(one[k].trunc, two[k].trunc) << k;
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t d = 0; d < D; ++d)
        ASSERT_EQ(part[k].obs[i * D + d], one[k].obs[(i + 2) * D + d]);
      EXPECT_EQ(part[k].reward[i], one[k].reward[i + 2]);
    }
  }
  // 12 steps of 10 ms: the duration of 0.1 s ends at the 10th
  EXPECT_EQ(one[9].trunc, std::vector<unsigned char>(N, 1));
}

TEST_F(Batch, InactiveEnvironmentsAreNotSteppedNorWritten) {
  const Scenario s = scenario("paper-relative-n4.yaml", 1.0);
  EnvTask task;
  task.substeps = 5;
  auto sims = simulators(s, 3);
  EnvBatch b(sims, std::vector<Scenario>(3, s), task, 2);
  std::vector<double> obs(3 * b.observation_size(), -7.0), reward(3, -7.0);
  std::vector<unsigned char> term(3, 9), trunc(3, 9);
  const unsigned char active[3] = {1, 0, 1};
  b.step(nullptr, active, obs.data(), reward.data(), term.data(), trunc.data());
  EXPECT_EQ(sims[0]->steps(), 5u);
  EXPECT_EQ(sims[1]->steps(), 0u);
  EXPECT_EQ(sims[2]->steps(), 5u);
  EXPECT_EQ(reward[1], -7.0);
  EXPECT_EQ(term[1], 9);
  EXPECT_EQ(obs[b.observation_size()], -7.0);
  EXPECT_EQ(term[0], 0);
}

TEST_F(Batch, TheStateObservationIsTheStateInItsLayout) {
  const Scenario s = scenario("paper-relative-n4.yaml", 1.0);
  EnvTask task;
  using P = EnvTask::Part;
  task.observation = {P::t, P::y, P::q, P::R};
  auto sims = simulators(s, 1);
  EnvBatch b(sims, {s}, task, 1);
  ASSERT_EQ(b.observation_size(), 1 + 3 + 4 * 12u);
  std::vector<double> obs(b.observation_size()), reward(1);
  std::vector<unsigned char> term(1), trunc(1);
  b.step(nullptr, nullptr, obs.data(), reward.data(), term.data(), trunc.data());
  const State& x = sims[0]->state();
  EXPECT_EQ(obs[0], sims[0]->time());
  for (int c = 0; c < 3; ++c) EXPECT_EQ(obs[1 + c], x.y()(c));
  for (std::size_t i = 0; i < 4; ++i) {
    const double* v = obs.data() + 4 + 12 * i;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(v[c], x.q(i)(c));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(v[3 + 3 * r + c], x.R(i)(r, c));
  }
}

TEST_F(Batch, AStepHoldsTheBatchAndEverySimulatorForItsWholeLength) {
  // From inside the step (each simulator's step hook, on the pool's threads), another
  // thread asks for the batch and for each simulator: every call is refused, while the
  // pool's threads, which work in the caller's name, step on.
  const Scenario s = scenario("paper-relative-n4.yaml", 1.0);
  EnvTask task;
  task.substeps = 3;
  auto sims = simulators(s, 2);
  EnvBatch b(sims, std::vector<Scenario>(2, s), task, 2);
  std::vector<double> obs(2 * b.observation_size()), reward(2);
  std::vector<unsigned char> term(2), trunc(2);
  std::atomic<int> refused{0}, let_in{0};
  for (std::size_t i = 0; i < 2; ++i)
    sims[i]->on_step([&, i](const Simulator& sim) {
      if (sim.steps() != 1) return;
      std::thread other([&] {
        const std::vector<std::function<void()>> calls = {
            [&] { (void)b.observe(i, obs.data()); }, [&] { sims[i]->reset(); },
            [&] { (void)sims[1 - i]->claim(); }, [&] { const EnvBatch::Claim whole(b); }};
        for (const auto& call : calls) {
          try {
            call();
            ++let_in;
          } catch (const std::logic_error& e) {
            if (std::string(e.what()).find("two threads at once") != std::string::npos) ++refused;
          }
        }
      });
      other.join();
    });
  b.step(nullptr, nullptr, obs.data(), reward.data(), term.data(), trunc.data());
  EXPECT_EQ(refused.load(), 8);
  EXPECT_EQ(let_in.load(), 0);
  EXPECT_EQ(sims[0]->steps(), 3u);
  EXPECT_EQ(sims[1]->steps(), 3u);
  EXPECT_EQ(term, std::vector<unsigned char>(2, 0));
  // Once the step is over, another thread may use them.
  std::thread later([&] { EXPECT_TRUE(b.observe(0, obs.data())); });
  later.join();
}

TEST_F(Batch, ASimulatorServesOneEnvironmentOnly) {
  const Scenario s = scenario("paper-relative-n4.yaml", 1.0);
  auto sims = simulators(s, 1);
  sims.push_back(sims[0]);
  EXPECT_THROW(EnvBatch(sims, std::vector<Scenario>(2, s), EnvTask{}, 1), std::invalid_argument);
}

TEST_F(Batch, ErrorPartsNeedAGeometricLawAndPartsAreNamed) {
  const Scenario s = scenario("free-fall-check.yaml", 1.0);
  EXPECT_THROW(EnvBatch(simulators(s, 1), {s}, EnvTask{}, 1), std::invalid_argument);
  EXPECT_EQ(observation_part("e_Omega"), EnvTask::Part::e_Omega);
  try {
    observation_part("e_z");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("e_z"), std::string::npos);
  }
}

// The observation shows the law in the loop's numbers, as the log's rows do (docs/model.md
// §19, "What the log shows"): with a force allocation that smooths toward its last solution, the
// errors observed after each environment step are those of the row logged at that
// instant by a run of the same scenario, to the bit. An observation law of its own,
// smoothing toward its own last observation, shows others.
TEST_F(Batch, TheObservationShowsTheLawInTheLoopsAllocation) {
  const Scenario s =
      load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4-qp.yaml",
                         {"duration=0.3", "controller.allocation.smoothing=10", "log.every=0.01"});
  const multilift::testing::ScenarioRun run = multilift::testing::run_scenario(s);
  ASSERT_TRUE(run.outcome.ok) << run.outcome.error;
  EnvTask task;
  task.substeps = 10;  // 10 ms, a logged row
  std::vector<std::shared_ptr<Simulator>> sims{std::make_shared<Simulator>(s)};
  EnvBatch b(sims, {s}, task, 1);
  std::vector<double> obs(b.observation_size()), reward(1);
  std::vector<unsigned char> term(1), trunc(1);
  for (std::size_t k = 1; k <= 20; ++k) {
    b.step(nullptr, nullptr, obs.data(), reward.data(), term.data(), trunc.data());
    ASSERT_EQ(run.t(k), sims[0]->time());
    for (std::size_t i = 0; i < 4; ++i) {
      // e_y, e_ydot, then per vehicle e_q, e_omega, e_R, e_Omega (EnvTask's default).
      const double* v = obs.data() + 6 + 12 * i;
      const std::string n = std::to_string(i + 1);
      EXPECT_EQ(Vec3(v[0], v[1], v[2]).norm(), run.at(k, "e_q" + n)) << k << " " << i;
      EXPECT_EQ(Vec3(v[6], v[7], v[8]).norm(), run.at(k, "e_R" + n)) << k << " " << i;
    }
  }
}

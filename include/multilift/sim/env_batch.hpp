#pragma once
// Environments for learning loops: each wraps a Simulator, takes an action every
// `substeps` steps, and says what it observes, its reward and whether the episode
// ended. A batch steps many on a WorkerPool in one call, so that Python's Env and
// VectorEnv pay one crossing into C++ per step of every environment together
// (docs/python.md, "Env" and "VectorEnv"). An environment's results depend on its own
// simulator alone, never on the batch size or the number of threads.
#include <atomic>
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/sim/in_use.hpp"
#include "multilift/sim/input_override.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/sim/worker_pool.hpp"

namespace multilift {

// What an environment observes, how it is rewarded and when an episode ends.
struct EnvTask {
  // Observation parts. The errors are those of the scenario's geometric law (15), (23),
  // (31) evaluated on the true state at the current time, whatever the action mode;
  // e_R and e_Omega are zero in the simplified model.
  enum class Part {
    e_y, e_ydot, e_q, e_omega, e_R, e_Omega, y, y_dot, y_d, q, omega, R, Omega, t, R0, Omega0,
    e_R0, e_Omega0
  };
  // Laid out as: the load's parts (e_y, e_ydot, y, y_dot, y_d, t, a rigid-body load's
  // R0, Omega0, and the rigid-body law's e_R0, e_Omega0) in the order given,
  // then for each vehicle its parts (e_q, e_omega, e_R, e_Omega, q, omega, R, Omega)
  // in the order given. R is row-major.
  std::vector<Part> observation{Part::e_y,     Part::e_ydot, Part::e_q,
                                Part::e_omega, Part::e_R,    Part::e_Omega};
  std::size_t substeps = 1;  // integrator steps per environment step
  // add: the action is added to the scenario's inputs; replace: it is the inputs.
  InputOverride::Mode mode = InputOverride::Mode::add;
  // reward = -w_e_y |y - y_d| - w_e_ydot |ẏ - ẏ_d| - w_effort Σ a_k² at the new time.
  double weight_e_y = 1.0, weight_e_ydot = 0.0, weight_effort = 0.0;
  // The episode ends (terminated) when the load or a vehicle leaves the box
  // [box_low, box_high] (inertial frame, checked after each environment step), when a
  // link's tension falls below -max_compression (checked at the start of every
  // integrator step), or when a step fails.
  Vec3 box_low = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 box_high = Vec3::Constant(std::numeric_limits<double>::infinity());
  double max_compression = std::numeric_limits<double>::infinity();  // [N]
};

// "e_y", "q", ...; throws std::invalid_argument naming the known parts.
EnvTask::Part observation_part(const std::string& name);
const char* observation_part_name(EnvTask::Part p);
bool is_vehicle_part(EnvTask::Part p);
// Numbers of the part: 3, or 9 for R and R0, 1 for t.
std::size_t observation_part_size(EnvTask::Part p);

// Used by one thread at a time, as a Simulator is: step() and observe() claim the
// batch and the simulators they use (a step all of them, for all of its length, its
// pool's threads acting for the caller), so that another thread's call of the batch or
// of one of its simulators meanwhile gets std::logic_error ("used from two threads at
// once"). The getters take no claim: code sharing a batch across threads holds a Claim.
class EnvBatch {
 public:
  // One environment per simulator, each with its scenario (for its law's errors).
  // Throws std::invalid_argument for an empty batch, a simulator given twice, vehicles
  // counts that differ, or an error part asked of a scenario without a geometric
  // controller.
  EnvBatch(std::vector<std::shared_ptr<Simulator>> sims, const std::vector<Scenario>& scenarios,
           EnvTask task, unsigned threads);
  ~EnvBatch();

  std::size_t size() const { return envs_.size(); }
  std::size_t n() const { return n_; }
  std::size_t observation_size() const { return obs_size_; }
  std::size_t action_size() const { return 4 * n_; }  // (f_i, M_i) per vehicle
  const EnvTask& task() const { return task_; }
  unsigned threads() const { return pool_.threads(); }
  Simulator& simulator(std::size_t i) { return *envs_[i].sim; }

  // The observation of environment i now (after a reset or a change of state). False
  // (the error parts zero, error(i) saying why) where the law cannot be evaluated.
  bool observe(std::size_t i, double* obs);

  // One environment step of each environment i with active[i] != 0 (all when `active`
  // is null): its action (row i of `actions`, action_size() numbers; null: the
  // scenario's inputs alone) for `substeps` steps, then its observation, reward and
  // flags into row i of the outputs. Rows of inactive environments are left alone.
  // `interrupt` (a pending Ctrl-C) is asked by the calling thread every 8 steps of the
  // environments it steps, and about every 10 ms while it waits for the others (so it
  // must be cheap: Python's asks the signal handlers at most every 5 ms); true ends
  // every environment's step early (interrupted()).
  void step(const double* actions, const unsigned char* active, double* obs, double* reward,
            unsigned char* terminated, unsigned char* truncated,
            const std::function<bool()>& interrupt = {});
  bool interrupted() const { return stop_; }

  // The batch and every simulator of it (or only environment i's) marked as in use by
  // the calling thread (InUse) until the Claim is gone; this thread's calls nest in it.
  class Claim {
   public:
    explicit Claim(const EnvBatch& batch);
    Claim(const EnvBatch& batch, std::size_t i);
    Claim(const Claim&) = delete;
    Claim& operator=(const Claim&) = delete;

   private:
    InUse batch_;
    std::vector<std::unique_ptr<InUse>> sims_;
  };

  // |y - y_d| [m] at environment i's last observation.
  double load_error(std::size_t i) const { return envs_[i].e_y; }
  // Why environment i's last step terminated it ("" if it did not).
  const std::string& error(std::size_t i) const { return envs_[i].error; }
  // When that happened, as error(i) says it: the start of the step whose tension broke
  // max_compression, the end of the step that left the box, and the simulator's time
  // where the simulator ended or failed the flight (its outcome's own time).
  double error_time(std::size_t i) const { return envs_[i].error_t; }

 private:
  struct Env {
    std::shared_ptr<Simulator> sim;
    std::unique_ptr<GeometricController> law;  // for the error parts; null without them
    ControlOutput out;
    State view;  // the state as the controller and the log see it (link_view), sized once
    std::vector<double> f;
    std::vector<Vec3> M;
    std::string error;
    double error_t = 0.0;            // error_time
    double e_y = 0.0, e_ydot = 0.0;  // |y - y_d|, |ẏ - ẏ_d| at the last observation
  };
  void step_one(std::size_t i, const double* action, double* obs, double* reward,
                unsigned char* terminated, unsigned char* truncated, bool caller);

  std::vector<Env> envs_;
  mutable UserSlot user_{};
  EnvTask task_;
  std::size_t n_ = 0, obs_size_ = 0;
  bool needs_law_ = false;
  WorkerPool pool_;
  std::atomic<bool> stop_{false};
  bool asked_to_stop();  // the interrupt, asked by the calling thread
  std::function<bool()> interrupt_;
};

}  // namespace multilift

// Environments for learning loops and their batch (docs/python.md, "Env").
#include "multilift/sim/env_batch.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <thread>
#include <utility>

#include "multilift/control/controllers.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/reference/reference_spec.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

namespace {

using ObsPart = EnvTask::Part;

constexpr std::array<std::pair<ObsPart, const char*>, 18> part_names{{
    {ObsPart::e_y, "e_y"},
    {ObsPart::e_ydot, "e_ydot"},
    {ObsPart::e_q, "e_q"},
    {ObsPart::e_omega, "e_omega"},
    {ObsPart::e_R, "e_R"},
    {ObsPart::e_Omega, "e_Omega"},
    {ObsPart::y, "y"},
    {ObsPart::y_dot, "y_dot"},
    {ObsPart::y_d, "y_d"},
    {ObsPart::q, "q"},
    {ObsPart::omega, "omega"},
    {ObsPart::R, "R"},
    {ObsPart::Omega, "Omega"},
    {ObsPart::t, "t"},
    {ObsPart::R0, "R0"},
    {ObsPart::Omega0, "Omega0"},
    {ObsPart::e_R0, "e_R0"},
    {ObsPart::e_Omega0, "e_Omega0"},
}};

bool is_error_part(ObsPart p) {
  return p == ObsPart::e_y || p == ObsPart::e_ydot || p == ObsPart::e_q || p == ObsPart::e_omega ||
         p == ObsPart::e_R || p == ObsPart::e_Omega || p == ObsPart::e_R0 ||
         p == ObsPart::e_Omega0;
}

double* put(double* out, const Eigen::Ref<const Vec3>& v) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
  return out + 3;
}

}  // namespace

EnvTask::Part observation_part(const std::string& name) {
  for (const auto& [p, text] : part_names)
    if (name == text) return p;
  std::string known;
  for (const auto& [p, text] : part_names) known += std::string(known.empty() ? "" : ", ") + text;
  throw std::invalid_argument("observation: unknown part '" + name + "'; expected one of " + known);
}

const char* observation_part_name(EnvTask::Part p) {
  for (const auto& [q, text] : part_names)
    if (p == q) return text;
  return "?";
}

bool is_vehicle_part(EnvTask::Part p) {
  return p == ObsPart::e_q || p == ObsPart::e_omega || p == ObsPart::e_R || p == ObsPart::e_Omega ||
         p == ObsPart::q || p == ObsPart::omega || p == ObsPart::R || p == ObsPart::Omega;
}

std::size_t observation_part_size(EnvTask::Part p) {
  return p == ObsPart::R || p == ObsPart::R0 ? 9 : p == ObsPart::t ? 1 : 3;
}

EnvBatch::EnvBatch(std::vector<std::shared_ptr<Simulator>> sims,
                   const std::vector<Scenario>& scenarios, EnvTask task, unsigned threads)
    : task_(std::move(task)), pool_(threads) {
  if (sims.empty())
    throw std::invalid_argument("an environment batch needs at least one simulator");
  if (scenarios.size() != sims.size())
    throw std::invalid_argument("an environment batch needs one scenario per simulator");
  if (task_.substeps < 1) throw std::invalid_argument("substeps must be >= 1");
  if (task_.observation.empty()) throw std::invalid_argument("observation: no part given");
  n_ = sims.front()->model().n();
  for (ObsPart p : task_.observation) {
    obs_size_ += observation_part_size(p) * (is_vehicle_part(p) ? n_ : 1);
    needs_law_ = needs_law_ || is_error_part(p);
  }
  for (std::size_t i = 0; i < sims.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (sims[i] == sims[j])
        throw std::invalid_argument(
            "an environment batch needs a simulator of its own per environment: environments " +
            std::to_string(j) + " and " + std::to_string(i) + " share one");
  envs_.resize(sims.size());
  for (std::size_t i = 0; i < sims.size(); ++i) {
    Env& e = envs_[i];
    e.sim = std::move(sims[i]);
    if (e.sim->model().n() != n_)
      throw std::invalid_argument(
          "every environment of a batch needs the same number of vehicles (" + std::to_string(n_) +
          "); environment " + std::to_string(i) + " has " + std::to_string(e.sim->model().n()));
    e.f.assign(n_, 0.0);
    e.M.assign(n_, Vec3::Zero());
    e.view = e.sim->state();
    for (ObsPart p : task_.observation)
      if ((p == ObsPart::R0 || p == ObsPart::Omega0) && !e.sim->model().rigid_body())
        throw std::invalid_argument(std::string("observation: ") + observation_part_name(p) +
                                    " is the attitude of a rigid-body load, but environment " +
                                    std::to_string(i) +
                                    " carries a point load (payload.type: point)");
    for (ObsPart p : task_.observation)
      if ((p == ObsPart::e_R0 || p == ObsPart::e_Omega0) &&
          !std::holds_alternative<RigidBodySpec>(scenarios[i].controller))
        throw std::invalid_argument(std::string("observation: ") + observation_part_name(p) +
                                    " is an error of the rigid-body law (docs/model.md §16), "
                                    "but environment " + std::to_string(i) +
                                    " has another controller");
    if (!needs_law_) continue;
    const ControllerConfig* config = geometric_config(scenarios[i].controller);
    if (!config) {
      std::string asked;
      for (ObsPart p : task_.observation)
        if (is_error_part(p))
          asked += std::string(asked.empty() ? "" : ", ") + observation_part_name(p);
      throw std::invalid_argument(
          "observation: " + asked + " are errors of the geometric law, but " +
          (scenarios[i].source.empty() ? std::string("the scenario") : scenarios[i].source) +
          " has no geometric controller (controller.type relative, inertial or rigid-body); "
          "observe the state instead (y, y_dot, y_d, q, omega, R, Omega, t)");
    }
    e.law = std::make_unique<GeometricController>(
        e.sim->model(), *config,
        std::shared_ptr<const Reference>(make_reference(scenarios[i].reference)));
    e.out.vehicles.resize(n_);
  }
}

EnvBatch::~EnvBatch() = default;

bool EnvBatch::observe(std::size_t i, double* obs) {
  const Claim use(*this, i);
  Env& e = envs_[i];
  const Simulator& sim = *e.sim;
  // A slack cable's (q_i, ω_i) as the law and the log take them, from y − x_i and its
  // rate (docs/model.md §13): the state holds the last held ω_i, 0 (before, the
  // observation showed that, and the errors made from it).
  const State& x = link_view(sim.model(), sim.state(), e.view);
  const double t = sim.time();
  bool ok = true;
  if (e.law) {
    try {
      // The force allocation's memory of the law in the loop as it is now (docs/model.md
      // §19, "What the log shows"): the observation shows what that law gives when it is next
      // evaluated here, at the start of the next step, as the log's row of this instant.
      if (const GeometricController* flying = sim.geometric_law())
        e.law->recall_allocation(*flying, false);
      e.law->compute(t, x, e.out);
    } catch (const std::exception& ex) {
      ok = false;
      e.error = std::string("the law's errors cannot be evaluated: ") + ex.what();
      e.out.e_y.setZero();
      e.out.e_ydot.setZero();
      for (VehicleControl& v : e.out.vehicles) {
        v.e_q.setZero();
        v.e_omega.setZero();
        v.e_R.setZero();
        v.e_Omega.setZero();
      }
    }
  }
  Vec3 y_d[2];
  sim.reference().evaluate(t, 1, y_d);
  const Vec3 d = x.y() - y_d[0], d_dot = x.y_dot() - y_d[1];
  e.e_y = std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
  e.e_ydot = std::sqrt(d_dot.x() * d_dot.x() + d_dot.y() * d_dot.y() + d_dot.z() * d_dot.z());
  double* out = obs;
  for (ObsPart p : task_.observation) {
    switch (p) {
      case ObsPart::e_y:
        out = put(out, e.out.e_y);
        break;
      case ObsPart::e_ydot:
        out = put(out, e.out.e_ydot);
        break;
      case ObsPart::y:
        out = put(out, x.y());
        break;
      case ObsPart::y_dot:
        out = put(out, x.y_dot());
        break;
      case ObsPart::y_d:
        out = put(out, y_d[0]);
        break;
      case ObsPart::t:
        *out++ = t;
        break;
      case ObsPart::R0:
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) *out++ = x.R0()(r, c);
        break;
      case ObsPart::Omega0:
        out = put(out, x.Omega0());
        break;
      case ObsPart::e_R0:
        out = put(out, e.out.e_R0);
        break;
      case ObsPart::e_Omega0:
        out = put(out, e.out.e_Omega0);
        break;
      default:
        break;
    }
  }
  for (std::size_t k = 0; k < n_; ++k) {
    const VehicleControl* v = e.law ? &e.out.vehicles[k] : nullptr;
    for (ObsPart p : task_.observation) {
      switch (p) {
        case ObsPart::e_q:
          out = put(out, v->e_q);
          break;
        case ObsPart::e_omega:
          out = put(out, v->e_omega);
          break;
        case ObsPart::e_R:
          out = put(out, v->e_R);
          break;
        case ObsPart::e_Omega:
          out = put(out, v->e_Omega);
          break;
        case ObsPart::q:
          out = put(out, x.q(k));
          break;
        case ObsPart::omega:
          out = put(out, x.omega(k));
          break;
        case ObsPart::Omega:
          out = put(out, x.Omega(k));
          break;
        case ObsPart::R:
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) *out++ = x.R(k)(r, c);
          break;
        default:
          break;
      }
    }
  }
  return ok;
}

void EnvBatch::step_one(std::size_t i, const double* action, double* obs, double* reward,
                        unsigned char* terminated, unsigned char* truncated, bool caller) {
  Env& e = envs_[i];
  Simulator& sim = *e.sim;
  e.error.clear();
  double effort = 0.0;
  if (action) {
    for (std::size_t k = 0; k < n_; ++k) {
      const double* a = action + 4 * k;
      e.f[k] = a[0];
      e.M[k] = Vec3(a[1], a[2], a[3]);
      effort += a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3];
    }
    sim.input_override().set(task_.mode, e.f, e.M);
  } else {
    sim.input_override().set(InputOverride::Mode::none);
  }
  bool failed = false;
  // The episode ends at the scenario's duration: its last step may be shorter. Before,
  // it ran on past it (10 s of a 1 s scenario with substeps 10000), and without bound.
  for (std::size_t s = 0; s < task_.substeps && !failed && sim.steps() < sim.scenario_steps();
       ++s) {
    if ((s & 7) == 7 && (stop_ || (caller && asked_to_stop()))) {
      stop_ = true;
      break;
    }
    if (!sim.step()) {
      e.error = sim.error();
      e.error_t = sim.time();
      failed = true;
      break;
    }
    if (sim.status() == Status::ended) {  // lost or crashed: the scenario's termination
      const FlightOutcome f = sim.flight();
      e.error = std::string(flight_result_name(f.result)) + ": " + f.reason;
      e.error_t = f.t;
      failed = true;
      break;
    }
    for (std::size_t k = 0; k < sim.step_tensions().size(); ++k)
      if (sim.step_tensions()[k] < -task_.max_compression) {
        e.error = "link " + std::to_string(k + 1) + " in compression: tension " +
                  number_text(sim.step_tensions()[k]) + " N, below -" +
                  number_text(task_.max_compression) +
                  " N (max_compression), at t = " + number_text(sim.time_at(sim.steps() - 1)) +
                  " s";
        e.error_t = sim.time_at(sim.steps() - 1);
        failed = true;
        break;
      }
  }
  const bool observed = observe(i, obs);
  failed = failed || !observed;
  const State& x = sim.state();
  const double t = sim.time();
  if (!failed) {
    auto outside = [&](const Vec3& p) {
      return !((p.array() >= task_.box_low.array()).all() &&
               (p.array() <= task_.box_high.array()).all());
    };
    const Vec3 y = x.y();
    std::string who;
    if (outside(y)) who = "the load";
    for (std::size_t k = 0; k < n_ && who.empty(); ++k)
      if (outside(vehicle_position(sim.model(), x, k))) who = "vehicle " + std::to_string(k + 1);
    if (!who.empty()) {
      e.error = who + " left the box (bounds) at t = " + number_text(t) + " s";
      e.error_t = t;
      failed = true;
    }
  }
  // A weight of 0 leaves its term out: 0 times an effort that overflowed is not a number.
  double r = -task_.weight_e_y * e.e_y;
  if (task_.weight_effort != 0.0) r -= task_.weight_effort * effort;
  if (task_.weight_e_ydot != 0.0) r -= task_.weight_e_ydot * e.e_ydot;
  *reward = std::isfinite(r) ? r : -std::numeric_limits<double>::infinity();
  *terminated = failed ? 1 : 0;
  *truncated = !failed && sim.steps() >= sim.scenario_steps() ? 1 : 0;
}

bool EnvBatch::asked_to_stop() {
  return interrupt_ && interrupt_();
}

void EnvBatch::step(const double* actions, const unsigned char* active, double* obs, double* reward,
                    unsigned char* terminated, unsigned char* truncated,
                    const std::function<bool()>& interrupt) {
  const Claim use(*this);
  stop_ = false;
  interrupt_ = interrupt;
  const std::thread::id caller = std::this_thread::get_id();
  const std::size_t A = action_size();
  auto one = [&](std::size_t i) {
    if (active && !active[i]) return;
    if (stop_) return;
    const ActingFor as(caller);  // the simulators are the caller's, claimed above
    step_one(i, actions ? actions + i * A : nullptr, obs + i * obs_size_, reward + i,
             terminated + i, truncated + i, std::this_thread::get_id() == caller);
  };
  pool_.run(envs_.size(), one, [&] {
    if (asked_to_stop()) stop_ = true;
  });
  interrupt_ = nullptr;
}

EnvBatch::Claim::Claim(const EnvBatch& batch) : batch_(batch.user_, "environment") {
  sims_.reserve(batch.envs_.size());
  for (const Env& e : batch.envs_)
    sims_.push_back(std::unique_ptr<InUse>(new InUse(e.sim->claim())));
}

EnvBatch::Claim::Claim(const EnvBatch& batch, std::size_t i) : batch_(batch.user_, "environment") {
  sims_.push_back(std::unique_ptr<InUse>(new InUse(batch.envs_.at(i).sim->claim())));
}

}  // namespace multilift

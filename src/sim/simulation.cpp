#include "multilift/sim/simulation.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>

namespace multilift {
namespace {

// One sum over every coordinate: NaN and ±Inf survive summation, so a non-finite sum
// flags a non-finite coordinate without a branch per entry.
bool all_finite(const State& x) {
  double s = x.y.sum() + x.y_dot.sum();
  for (const VehicleState& v : x.vehicles)
    s += v.q.sum() + v.omega.sum() + v.R.sum() + v.Omega.sum();
  return std::isfinite(s);
}

std::string at_time(const std::string& what, double t) {
  std::ostringstream os;
  os.precision(6);
  os << what << " at t = " << t << " s";
  return os.str();
}

}  // namespace

std::size_t step_count(double duration, double h) {
  return static_cast<std::size_t>(std::ceil(duration / h - 1e-9));
}

SimulationOutcome simulate(const Model& model, const State& x0, InputSource& inputs,
                           const Reference& reference, const SimulationConfig& config,
                           SampleSink& sink, std::atomic<double>* progress, Channels* channels,
                           const std::atomic<bool>* stop) {
  SimulationOutcome out;
  const auto integrator = make_integrator(config.method, model);
  const std::size_t n = model.n(), N = step_count(config.duration, config.step);
  const std::size_t stride = config.log_stride == 0 ? 1 : config.log_stride;
  State x = x0, x_prev = x0;
  Inputs u(n);
  Accelerations a(n);
  Vec3 y_d;
  std::vector<double> extra(channels ? channels->names().size() : 0);

  const auto write_sample = [&](double t) {
    inputs.evaluate(t, x, u);
    forward_dynamics(model, x, u, a);
    y_d = reference.position(t);
    if (channels) channels->evaluate(t, x, extra.data());
    sink.write(Sample{t, x, u, a, y_d, energy(model, x), internal_kinetic_energy(model, x),
                      input_power(model, x, u), extra});
  };

  const auto start = std::chrono::steady_clock::now();
  double t = 0.0;
  try {
    write_sample(0.0);
    for (std::size_t k = 0; k < N; ++k) {
      t = static_cast<double>(k) * config.step;  // from the count, so no drift
      const double t_next = k + 1 == N ? config.duration : static_cast<double>(k + 1) * config.step;
      x_prev = x;
      integrator->step(t, t_next - t, x, inputs);
      if (!all_finite(x)) {
        out.ok = false;
        out.error = at_time("the state became non-finite in the step starting", t);
        x = x_prev;
        break;
      }
      ++out.steps;
      t = t_next;
      if ((k + 1) % stride == 0 || k + 1 == N) write_sample(t);
      if (progress && (k & 1023) == 0) progress->store(static_cast<double>(k) / N);
      if (stop && (k & 63) == 0 && stop->load(std::memory_order_relaxed)) {
        if ((k + 1) % stride != 0 && k + 1 != N) write_sample(t);  // the last state reached
        out.ok = false;
        out.error = at_time("interrupted", t);
        break;
      }
    }
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = at_time(e.what(), t);
  }
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.t_final = t;
  out.final_state = x;
  if (progress) progress->store(1.0);
  return out;
}

}  // namespace multilift

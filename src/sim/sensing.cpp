#include "multilift/sim/sensing.hpp"

#include <algorithm>
#include <cmath>

#include "multilift/geometry/so3.hpp"
#include "multilift/sim/random.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {
namespace {

// Streams of the draws: one per part, vehicle and axis, so that no two quantities
// share a draw.
// New parts go last, so that the draws of the others stay what they were.
enum Part : std::uint64_t { part_y, part_y_dot, part_q, part_omega, part_R, part_Omega, part_R0, part_Omega0 };

Vec3 draws(std::uint64_t seed, Part part, std::uint64_t vehicle, std::uint64_t k) {
  const std::uint64_t base = (vehicle * 8 + part) * 4;
  return {normal_draw(seed, base, k), normal_draw(seed, base + 1, k),
          normal_draw(seed, base + 2, k)};
}

}  // namespace

void SensingSpec::describe(Archive& a, double step, double rate) {
  a.section({.key = "noise",
             .doc = "standard deviations of the measurement noise, drawn once per control "
                    "update; q and R as rotation angles"},
            [&](Archive& s) {
              s.number({.key = "y", .doc = "σ of the load position", .unit = "m"}, noise.y,
                       Bound::non_negative);
              s.number({.key = "y_dot", .doc = "σ of the load velocity", .unit = "m/s"},
                       noise.y_dot, Bound::non_negative);
              s.number({.key = "q",
                        .doc = "σ of each of the two angles that turn a link direction",
                        .unit = "rad"},
                       noise.q, Bound::non_negative);
              s.number({.key = "omega", .doc = "σ of the link angular velocity", .unit = "rad/s"},
                       noise.omega, Bound::non_negative);
              s.number({.key = "R",
                        .doc = "σ of each of the three body-frame angles that turn an attitude",
                        .unit = "rad"},
                       noise.R, Bound::non_negative);
              s.number({.key = "Omega", .doc = "σ of the body angular velocity", .unit = "rad/s"},
                       noise.Omega, Bound::non_negative);
              s.number({.key = "R0",
                        .doc = "σ of each of the three body-frame angles that turn a rigid-body "
                               "load's attitude R_0",
                        .unit = "rad"},
                       noise.R0, Bound::non_negative);
              s.number({.key = "Omega0",
                        .doc = "σ of a rigid-body load's body angular velocity Ω_0",
                        .unit = "rad/s"},
                       noise.Omega0, Bound::non_negative);
            });
  a.number({.key = "delay",
            .doc = "the age of the state the controller sees, a whole number of integrator "
                   "steps",
            .unit = "s"},
           delay, Bound::non_negative);
  a.check([&] {
    if (delay > 0.0 && step > 0.0) {
      const double steps = delay / step;
      if (std::abs(steps - std::round(steps)) > 1e-9 * std::max(1.0, steps))
        throw SpecError("delay", "must be a whole number of integrator steps (" +
                                     number_text(step) + " s), found " + number_text(delay) +
                                     " s = " + number_text(steps) + " steps");
      if (steps > 1e6)
        throw SpecError("delay", "is at most 1e6 integrator steps, found " + number_text(steps));
    }
  });
  seed_field(a,
             {.key = "seed",
              .doc = "the seed of the noise: the same seed gives the same run",
              .default_doc = "0"},
             seed);
  a.check([&] {
    if (rate > 0.0) return;
    if (noise.any())
      throw SpecError("noise",
                      "needs controller.rate > 0: noise is drawn once per control "
                      "update, and a controller without a rate updates at every "
                      "integrator stage");
    if (delay > 0.0)
      throw SpecError("delay",
                      "needs controller.rate > 0 (a delayed state is read at each "
                      "control update)");
  });
}

StateHistory::StateHistory(std::size_t steps, const State& x0)
    : states_(steps + 1, x0), times_(steps + 1, 0.0) {
  clear(0.0, x0);
}

void StateHistory::clear(double t, const State& x) {
  next_ = 0;
  size_ = 0;
  push(t, x);
}

void StateHistory::push(double t, const State& x) {
  states_[next_] = x;
  times_[next_] = t;
  next_ = (next_ + 1) % states_.size();
  if (size_ < states_.size()) ++size_;
}

const State& StateHistory::at(double t, double h) const {
  // Newest first: a delay of m steps is m entries back.
  std::size_t oldest = next_;
  for (std::size_t j = 1; j <= size_; ++j) {
    const std::size_t e = (next_ + states_.size() - j) % states_.size();
    if (std::abs(times_[e] - t) <= 1e-6 * h) return states_[e];
    oldest = e;
  }
  return states_[oldest];
}

Sensor::Sensor(std::unique_ptr<InputSource> law, const SensingSpec& spec, double rate, double step,
               const StateHistory* history)
    : law_(std::move(law)), spec_(spec), rate_(rate), step_(step), history_(history) {}

void Sensor::evaluate(double t, const State& x, Inputs& u) {
  const State& seen = history_ && spec_.delay > 0.0 ? history_->at(t - spec_.delay, step_) : x;
  measured_ = seen;
  // The law's own states (its integral terms) are not measured: it has them now, exactly.
  const StateSpace& space = x.space();
  if (space.has_controller_states())
    std::copy(x.data() + space.controller_x(), x.data() + space.coordinates(),
              measured_.data() + space.controller_x());
  const SensingSpec::Noise& s = spec_.noise;
  if (s.any()) {
    const auto k = static_cast<std::uint64_t>(std::llround(t * rate_));
    const std::uint64_t seed = spec_.seed;
    measured_.y() += s.y * draws(seed, part_y, 0, k);
    measured_.y_dot() += s.y_dot * draws(seed, part_y_dot, 0, k);
    for (std::size_t i = 0; i < x.n(); ++i) {
      const std::uint64_t v = i + 1;
      if (s.q > 0.0) {
        const Vec3 q = measured_.q(i);
        const Vec3 n = draws(seed, part_q, v, k);
        measured_.q(i) = rotate_exp(s.q * (n - n.dot(q) * q), q);
      }
      const Vec3 w = measured_.omega(i) + s.omega * draws(seed, part_omega, v, k);
      const Vec3 q = measured_.q(i);
      measured_.omega(i) = w - w.dot(q) * q;
      if (s.R > 0.0) measured_.R(i) = measured_.R(i) * exp_so3(s.R * draws(seed, part_R, v, k));
      measured_.Omega(i) += s.Omega * draws(seed, part_Omega, v, k);
    }
    if (space.rigid_body()) {
      if (s.R0 > 0.0) measured_.R0() = measured_.R0() * exp_so3(s.R0 * draws(seed, part_R0, 0, k));
      measured_.Omega0() += s.Omega0 * draws(seed, part_Omega0, 0, k);
    }
  }
  law_->evaluate(t, measured_, u);
}

}  // namespace multilift

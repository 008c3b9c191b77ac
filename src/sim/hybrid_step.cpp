// The hybrid step (hybrid_step.hpp): events located inside the step, the switches of
// the links' modes, the impulse of cables snapping taut (docs/model.md §13–14).
#include "multilift/sim/hybrid_step.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "crossing_root.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/model/link_problems.hpp"

namespace multilift {

namespace {

// More events than this in one step means the links chatter: the run stops rather
// than creep.
constexpr int max_events_per_step = 1024;
// A Zeno sequence (events accumulating at an instant, each switch undone by the next)
// shows as events ever closer together: this many within zeno_window stop the run at
// once. Real bounces cannot come so close: a cable stays taut below 0.1 mm/s, and 64
// bounces of a sequence from there, each e times shorter, fit in 1e-6 s only under an
// acceleration above 1e5 g; docs/model.md §13.
constexpr std::size_t zeno_events = 64;
constexpr double zeno_window = 1e-6;  // [s]
// The root finding on the step length ends below this width: far inside 1e-10 s.
constexpr double event_tolerance = 1e-13;  // [s]
// Trials of the root finder per event before it goes on by halving.
constexpr int root_trials = 64;

bool unilateral(const Model& m, std::size_t i) {
  return m.free_flight(i) && m.link(i).contact() == LinkContact::unilateral;
}

// The held direction of each free link follows r (while it is defined), so that the
// state's q_i is the direction at the end of the last step.
void hold_directions(const Model& m, State& x) {
  for (std::size_t i = 0; i < m.n(); ++i) {
    if (!link_free(m, x, i)) continue;
    const Vec3 r = free_r(m, x, i);
    const double d = r.norm();
    if (d > 1e-12 * m.l(i)) x.q(i) = r / d;
  }
}

}  // namespace

HybridStep::HybridStep(const Model& model, Integrator& integrator, ClosedLoop& loop)
    : model_(model),
      integrator_(integrator),
      loop_(loop),
      a_(model.n()),
      crossing_(model.n(), 0),
      margin_(model.n(), 0.0),
      g_{margin_, margin_, margin_},
      start_(model.space_ptr()),
      trial_(model.space_ptr()) {}

double HybridStep::guards(double t, const State& x) {
  const Model& m = model_;
  // The tensions, for the guards of held unilateral links (their taut dynamics would push).
  bool any_held = false;
  for (std::size_t i = 0; i < m.n(); ++i) any_held |= unilateral(m, i) && !link_free(m, x, i);
  const std::vector<double>* tension =
      any_held ? &loop_.evaluate_all(t, x).accelerations.tension : nullptr;
  double margin = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m.n(); ++i) {
    crossing_[i] = 0;
    margin_[i] = -std::numeric_limits<double>::infinity();
    if (!m.free_flight(i)) continue;
    const double held_tension = tension && !link_free(m, x, i) ? (*tension)[i] : 0.0;
    const double g = m.link(i).margin(link_sense(m, x, i, held_tension));
    crossing_[i] = g > 0.0;
    margin_[i] = g;
    if (g > margin) margin = g;  // a NaN crosses nothing
  }
  if (ground_) {
    // Reached when z >= z_ground: e3 points down, so the ground is below at larger z.
    double* g = margin_.data() + m.n();
    g[0] = contact_.reached ? -std::numeric_limits<double>::infinity() : x.y().z() - ground_z_;
    if (!contact_.reached && !load_points_.empty()) {
      // The lowest point of the body (the largest z): the max of smooth margins is
      // continuous, which is all the bracketing root finder needs.
      const auto R0 = x.R0();
      for (const Vec3& p : load_points_) g[0] = std::max(g[0], x.y().z() + R0.row(2).dot(p) - ground_z_);
    }
    for (std::size_t i = 0; i < m.n(); ++i)
      g[1 + i] = contact_.reached ? -std::numeric_limits<double>::infinity()
                                  : vehicle_position(m, x, i).z() - ground_z_;
    for (std::size_t b = 0; b <= m.n(); ++b)
      if (g[b] > margin) margin = g[b];
  }
  return margin;
}

void HybridStep::set_ground(double z, bool stop, std::vector<Vec3> load_points) {
  ground_ = true;
  load_points_ = std::move(load_points);
  ground_z_ = z;
  ground_stop_ = stop;
  const std::size_t size = 2 * model_.n() + 1;  // the links', the load's, the vehicles'
  margin_.assign(size, 0.0);
  for (auto& g : g_) g.assign(size, 0.0);
}

void HybridStep::switch_links(double t, State& x) {
  const Model& m = model_;
  const std::size_t n = m.n();
  std::vector<char> boundary(n, 0), snaps(n, 0);
  bool any_snap = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!crossing_[i]) continue;
    ++switches_;
    if (!unilateral(m, i)) {  // a change of the force law only (an elastic cable)
      const std::size_t k = m.link_mode(i);
      x.set_mode(k, m.link(i).crossed(x.mode(k)));
      continue;
    }
    if (link_free(m, x, i)) {
      snaps[i] = 1;
      any_snap = true;
      continue;
    }
    let_go(m, x, i);
    boundary[i] = 1;
    events_.push_back({t, i, false, 0.0});
  }
  if (any_snap) {
    std::vector<char> was_slack(n, 0);
    for (std::size_t i = 0; i < n; ++i) was_slack[i] = link_free(m, x, i);
    const Tautening r = apply_tautening(m, x, snaps);
    for (std::size_t i = 0; i < n; ++i) {
      if (snaps[i]) events_.push_back({t, i, true, r.impulse[i]});
      // A bounce (e > 0) or a taut cable that the impulse lets go.
      if (unilateral(m, i) && r.slack[i] && (snaps[i] || !was_slack[i]))
        events_.push_back({t, i, false, 0.0});
    }
  }
  settle(t, x, boundary);
}

void HybridStep::settle(double t, State& x, const std::vector<char>& let_go_now) {
  // The cables at their length with no lengthening rate (taut, or let go at this
  // instant) take the tensions of an acceleration-level complementarity problem
  // (held_tensions): one link's rule "tension < 0: slack" alone can chatter when links
  // are coupled.
  const Model& m = model_;
  const std::size_t n = m.n();
  std::vector<std::size_t> at;  // taut, or let go at this instant by the tension rule
  for (std::size_t i = 0; i < n; ++i)
    if (unilateral(m, i) && (!link_free(m, x, i) || (i < let_go_now.size() && let_go_now[i])))
      at.push_back(i);
  if (at.empty()) return;
  std::vector<char> was_slack(n, 0);
  for (std::size_t i : at) was_slack[i] = link_free(m, x, i);
  const ClosedLoop::Evaluation& e = loop_.evaluate_all(t, x);
  trial_ = x;
  for (std::size_t i : at)
    if (!link_free(m, trial_, i)) let_go(m, trial_, i);
  double tol = 0.0;
  const Eigen::VectorXd tension = held_tensions(m, trial_, *e.acting, e.forces, at, a_, tol);
  for (Eigen::Index r = 0; r < tension.size(); ++r) {
    const std::size_t i = at[r];
    const bool now_slack = !(tension(r) > tol);
    if (now_slack == static_cast<bool>(was_slack[i])) continue;
    if (now_slack)
      let_go(m, x, i);
    else
      take_up(m, x, i);
    ++switches_;
    events_.push_back({t, i, !now_slack, 0.0});
  }
}

double HybridStep::first_crossing(double t0, double rem) {
  // Each trial is a step from the same start (the integrator's own interpolant).
  const auto margins = [&](double s, std::vector<double>& g) {
    trial_ = start_;
    integrator_.step(t0, s, trial_, loop_);
    guards(t0 + s, trial_);
    g = margin_;
  };
  CrossingBracket w{0.0, rem, g_[0], g_[1], g_[2]};
  w.g_b = margin_;  // the whole step's, from step()
  guards(t0, start_);
  w.g_a = margin_;
  for (double& g : w.g_a) g = std::fmin(g, 0.0);  // nothing has crossed at the start
  bracket_crossing(margins, w, event_tolerance, root_trials);
  // Links crossing within the tolerance of the first are one event: the switch comes
  // that much after the first crossing, so that links that cross together (a mirror pair,
  // whose instants differ only by rounding) take their impulse together; unless no link
  // is crossed there (a margin at 0 to rounding can turn back), then at b, where one is.
  const double later = std::fmin(rem, w.b + event_tolerance);
  trial_ = start_;
  integrator_.step(t0, later, trial_, loop_);
  if (guards(t0 + later, trial_) > 0.0) return later;
  trial_ = start_;
  integrator_.step(t0, w.b, trial_, loop_);
  guards(t0 + w.b, trial_);
  return w.b;
}

void HybridStep::step(double t, double h, State& x) {
  double t0 = t, rem = h;
  stopped_ = false;
  std::array<double, zeno_events> last{};  // the latest event times, a ring
  for (int events = 0;; ++events) {
    start_ = x;
    trial_ = x;
    integrator_.step(t0, rem, trial_, loop_);
    if (!(guards(t0 + rem, trial_) > 0.0)) {
      x = trial_;
      hold_directions(model_, x);
      return;
    }
    if (events >= max_events_per_step)
      throw std::runtime_error(
          "more than 1024 cable events in one step: the cables chatter between slack and taut");
    const double hi = first_crossing(t0, rem);
    const std::size_t k = static_cast<std::size_t>(events);
    last[k % zeno_events] = t0 + hi;
    // The span of this event and the zeno_events - 1 before it in the step.
    if (k + 1 >= zeno_events && t0 + hi - last[(k + 1) % zeno_events] < zeno_window) {
      char what[200];
      std::snprintf(what, sizeof what,
                    "the cables chatter between slack and taut (a Zeno sequence: %zu events "
                    "within 1e-6 s, the last at t = %.9g s) in the step starting",
                    zeno_events, t0 + hi);
      throw std::runtime_error(what);
    }
    x = trial_;  // at the event, its crossings flagged (first_crossing)
    t0 += hi;
    rem -= hi;
    bool links = false;
    for (const char c : crossing_) links |= c != 0;
    if (links) switch_links(t0, x);
    hold_directions(model_, x);
    if (ground_ && !contact_.reached) {
      const double* g = margin_.data() + model_.n();
      for (std::size_t b = 0; b <= model_.n(); ++b)
        if (g[b] > 0.0) {
          contact_ = {true, t0, b};  // the first body, in the order load, 1, 2, ...
          break;
        }
      if (contact_.reached && ground_stop_) {
        stopped_ = true;
        return;
      }
    }
    if (rem <= event_tolerance) return;
  }
}

void HybridStep::start(double t, State& x) {
  events_.clear();
  switches_ = 0;
  contact_ = {};
  stopped_ = false;
  const Model& m = model_;
  if (!m.any_free_flight()) return;
  for (std::size_t i = 0; i < m.n(); ++i)  // given slack (link.distance < link_length)
    if (unilateral(m, i) && link_free(m, x, i)) events_.push_back({t, i, false, 0.0});
  try {
    settle(t, x, {});  // a cable whose tension would be negative starts slack
  } catch (const std::exception&) {
    events_.clear();  // the law fails at t = 0: the first step says so
  }
}

}  // namespace multilift

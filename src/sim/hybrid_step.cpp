// The Simulator's step for a model with cables: events located inside the step, the
// switch between taut and slack, and the impulse of cables snapping taut
// (docs/model.md §13).
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>

#include "crossing_root.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/model/tautening.hpp"
#include "multilift/sim/simulator.hpp"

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
// A slack cable snaps taut when |r| exceeds l_i by this fraction: 1e-13 m on 1 m, far
// below what the model resolves, far above the rounding of |l_i q_i|.
constexpr double span_margin = 1e-13;

// Taut -> slack: the free vehicle at y - l_i q_i moving at ẏ - l_i ω_i × q_i, relative
// to the load r = l_i q_i, ṙ = l_i ω_i × q_i; the direction is held in (q_i, 0).
void let_go(const Model& m, State& x, std::size_t i) {
  double* c = x.data() + m.cable_x(i);
  const Vec3 q = x.q(i);
  Eigen::Map<Vec3>{c} = m.l(i) * q;
  Eigen::Map<Vec3>{c + 3} = m.l(i) * Vec3(x.omega(i)).cross(q);
  c[6] = 1.0;
  x.omega(i).setZero();
}

// Slack at its length with no lengthening rate -> taut: q_i = r/|r|, ω_i from ṙ across.
void take_up(const Model& m, State& x, std::size_t i) {
  double* c = x.data() + m.cable_x(i);
  const Vec3 r = Eigen::Map<const Vec3>(c), r_dot = Eigen::Map<const Vec3>(c + 3);
  const Vec3 q = r.normalized();
  x.q(i) = q;
  x.omega(i) = q.cross(r_dot) / m.l(i);
  c[6] = 0.0;
}

// The held direction of each slack cable follows r (while it is defined), so that the
// state's q_i is the direction at the end of the last step.
void hold_directions(const Model& m, State& x) {
  for (std::size_t i = 0; i < m.n(); ++i) {
    if (!slack(m, x, i)) continue;
    const Vec3 r = cable_r(m, x, i);
    const double d = r.norm();
    if (d > 1e-12 * m.l(i)) x.q(i) = r / d;
  }
}

}  // namespace

std::vector<std::vector<std::pair<double, double>>> slack_intervals(
    const std::vector<CableEvent>& events, std::size_t n, double t_end) {
  std::vector<std::vector<std::pair<double, double>>> out(n);
  std::vector<double> since(n, -1.0);
  for (const CableEvent& e : events) {
    if (e.link >= n) continue;
    if (!e.taut && since[e.link] < 0) since[e.link] = e.t;
    if (e.taut && since[e.link] >= 0) {
      out[e.link].push_back({since[e.link], e.t});
      since[e.link] = -1.0;
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (since[i] >= 0) out[i].push_back({since[i], t_end});
  return out;
}

const std::vector<double>& Simulator::tensions_at(double t, const State& x) {
  const Inputs& ua =
      acting_at(t, x, link_view(*model_, x, cable_view_), cable_u_, cable_F_, cable_act_);
  forward_dynamics(*model_, x, ua, cable_F_, cable_a_);
  return cable_a_.tension;
}

double Simulator::crossings(double t, const State& x, std::vector<char>& slackens,
                            std::vector<char>& snaps) {
  const Model& m = *model_;
  bool any_taut = false;
  for (std::size_t i = 0; i < m.n(); ++i) any_taut |= m.cable(i) && !slack(m, x, i);
  const std::vector<double>& tension = any_taut ? tensions_at(t, x) : cable_a_.tension;
  double margin = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m.n(); ++i) {
    slackens[i] = snaps[i] = 0;
    cable_margin_[i] = -std::numeric_limits<double>::infinity();
    if (!m.cable(i)) continue;
    // Reaching l_i while lengthening; the margin keeps a cable just let go (|r| = l_i
    // to rounding) from snapping back at once. For doubles a > b exactly when a - b > 0,
    // so the flags and the margin agree.
    const double g = slack(m, x, i) ? cable_r(m, x, i).norm() - m.l(i) * (1.0 + span_margin)
                                    : -tension[i];  // the taut dynamics would push
    (slack(m, x, i) ? snaps : slackens)[i] = g > 0.0;
    cable_margin_[i] = g;
    if (g > margin) margin = g;  // a NaN crosses nothing
  }
  return margin;
}

void Simulator::switch_links(double t, const std::vector<char>& slackens,
                             const std::vector<char>& snaps) {
  const Model& m = *model_;
  const std::size_t n = m.n();
  std::vector<char> boundary(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (slackens[i]) {
      let_go(m, x_, i);
      boundary[i] = 1;
      cable_events_.push_back({t, i, false, 0.0});
    }
  bool any_snap = false;
  for (std::size_t i = 0; i < n; ++i) any_snap |= snaps[i] != 0;
  if (any_snap) {
    std::vector<char> was_slack(n, 0);
    for (std::size_t i = 0; i < n; ++i) was_slack[i] = slack(m, x_, i);
    const Tautening r = apply_tautening(m, x_, snaps);
    for (std::size_t i = 0; i < n; ++i) {
      if (snaps[i]) cable_events_.push_back({t, i, true, r.impulse[i]});
      // A bounce (e > 0) or a taut cable that the impulse lets go.
      if (m.cable(i) && r.slack[i] && (snaps[i] || !was_slack[i]))
        cable_events_.push_back({t, i, false, 0.0});
    }
  }
  settle_links(t, boundary);
}

void Simulator::settle_links(double t, const std::vector<char>& let_go_now) {
  // The cables at their length with no lengthening rate (taut, or let go at this
  // instant) take the tensions of an acceleration-level complementarity problem:
  // t_j >= 0, ℓ̈_j <= 0, t_j ℓ̈_j = 0, with ℓ̈ = ℓ̈_free - A t and A the response of ℓ̈ to
  // unit tension pairs (rigid links keep their constraint in every evaluation). One
  // link's rule "tension < 0: slack" alone can chatter when links are coupled.
  const Model& m = *model_;
  const std::size_t n = m.n();
  std::vector<std::size_t> at;  // taut, or let go at this instant by the tension rule
  for (std::size_t i = 0; i < n; ++i)
    if (m.cable(i) && (!slack(m, x_, i) || (i < let_go_now.size() && let_go_now[i])))
      at.push_back(i);
  if (at.empty()) return;
  std::vector<char> was_slack(n, 0);
  for (std::size_t i : at) was_slack[i] = slack(m, x_, i);
  const Inputs& ua =
      acting_at(t, x_, link_view(m, x_, cable_view_), cable_u_, cable_F_, cable_act_);
  cable_trial_ = x_;
  for (std::size_t i : at)
    if (!slack(m, cable_trial_, i)) let_go(m, cable_trial_, i);
  const Eigen::Index k = static_cast<Eigen::Index>(at.size());
  Eigen::VectorXd b(k);
  Eigen::MatrixXd A(k, k);
  forward_dynamics(m, cable_trial_, ua, cable_F_, cable_a_);
  for (Eigen::Index r = 0; r < k; ++r) b(r) = cable_a_.distance_ddot[at[r]];
  ExternalForces pair = cable_F_;
  for (Eigen::Index c = 0; c < k; ++c) {
    const std::size_t j = at[c];
    pair = cable_F_;
    const Vec3 q = cable_r(m, cable_trial_, j).normalized();
    pair.load -= q;  // a unit tension pulls the load toward the vehicle
    pair.vehicles[j] += q;
    forward_dynamics(m, cable_trial_, ua, pair, cable_a_);
    for (Eigen::Index r = 0; r < k; ++r) A(r, c) = b(r) - cable_a_.distance_ddot[at[r]];
  }
  const Eigen::MatrixXd As = 0.5 * (A + A.transpose());  // symmetric up to rounding
  const Eigen::VectorXd tension = solve_impulse_lcp(As, b, std::vector<char>(k, 0));
  const double tol = 1e-12 * (1.0 + b.cwiseAbs().maxCoeff());
  for (Eigen::Index r = 0; r < k; ++r) {
    const std::size_t i = at[r];
    const bool now_slack = !(tension(r) > tol);
    if (now_slack == static_cast<bool>(was_slack[i])) continue;
    if (now_slack)
      let_go(m, x_, i);
    else
      take_up(m, x_, i);
    cable_events_.push_back({t, i, !now_slack, 0.0});
  }
}

double Simulator::first_crossing(double t0, double rem) {
  // Each trial is a step from the same start (the integrator's own interpolant).
  const auto margins = [&](double s, std::vector<double>& g) {
    cable_trial_ = cable_start_;
    integrator_->step(t0, s, cable_trial_, *field_);
    crossings(t0 + s, cable_trial_, cable_slackens_, cable_snaps_);
    g = cable_margin_;
  };
  CrossingBracket w{0.0, rem, cable_g_[0], cable_g_[1], cable_g_[2]};
  w.g_b = cable_margin_;  // the whole step's, from cable_step
  crossings(t0, cable_start_, cable_slackens_, cable_snaps_);
  w.g_a = cable_margin_;
  for (double& g : w.g_a) g = std::fmin(g, 0.0);  // nothing has crossed at the start
  bracket_crossing(margins, w, event_tolerance, root_trials);
  // Links crossing within the tolerance of the first are one event: the switch comes
  // that much after the first crossing, so that links that cross together (a mirror pair,
  // whose instants differ only by rounding) take their impulse together; unless no link
  // is crossed there (a margin at 0 to rounding can turn back), then at b, where one is.
  const double later = std::fmin(rem, w.b + event_tolerance);
  cable_trial_ = cable_start_;
  integrator_->step(t0, later, cable_trial_, *field_);
  if (crossings(t0 + later, cable_trial_, cable_slackens_, cable_snaps_) > 0.0) return later;
  cable_trial_ = cable_start_;
  integrator_->step(t0, w.b, cable_trial_, *field_);
  crossings(t0 + w.b, cable_trial_, cable_slackens_, cable_snaps_);
  return w.b;
}

void Simulator::cable_step(double t, double h) {
  double t0 = t, rem = h;
  std::array<double, zeno_events> last{};  // the latest event times, a ring
  for (int events = 0;; ++events) {
    cable_start_ = x_;
    cable_trial_ = x_;
    integrator_->step(t0, rem, cable_trial_, *field_);
    if (!(crossings(t0 + rem, cable_trial_, cable_slackens_, cable_snaps_) > 0.0)) {
      x_ = cable_trial_;
      hold_directions(*model_, x_);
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
    x_ = cable_trial_;  // at the event, its crossings flagged (first_crossing)
    t0 += hi;
    rem -= hi;
    switch_links(t0, cable_slackens_, cable_snaps_);
    hold_directions(*model_, x_);
    if (rem <= event_tolerance) return;
  }
}

void Simulator::start_cables() {
  cable_events_.clear();
  const Model& m = *model_;
  if (!m.any_cables()) return;
  cable_u_ = Inputs(m.n());
  cable_act_ = Actuation(m.n());
  cable_F_ = ExternalForces(m.n());
  cable_a_ = Accelerations(m.n());
  cable_slackens_.assign(m.n(), 0);
  cable_snaps_.assign(m.n(), 0);
  cable_margin_.assign(m.n(), 0.0);
  for (std::vector<double>& g : cable_g_) g = cable_margin_;
  cable_start_ = x_;
  cable_trial_ = x_;
  for (std::size_t i = 0; i < m.n(); ++i)  // given slack (link.distance < link_length)
    if (slack(m, x_, i)) cable_events_.push_back({0.0, i, false, 0.0});
  try {
    settle_links(0.0, {});  // a cable whose tension would be negative starts slack
  } catch (const std::exception&) {
    cable_events_.clear();  // the law fails at t = 0: the first step says so
  }
}

std::vector<double> Simulator::slack_times() const {
  std::vector<double> out(model_->n(), 0.0);
  const auto intervals = slack_intervals(cable_events_, model_->n(), time());
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const auto& [a, b] : intervals[i]) out[i] += b - a;
  return out;
}

std::vector<std::string> Simulator::cable_warnings() const {
  std::vector<std::string> out;
  const auto intervals = slack_intervals(cable_events_, model_->n(), time());
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    if (intervals[i].empty()) continue;
    double total = 0.0;
    std::string list;
    for (std::size_t k = 0; k < intervals[i].size(); ++k) {
      total += intervals[i][k].second - intervals[i][k].first;
      if (k < 8) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s[%.4g, %.4g] s", k ? ", " : "", intervals[i][k].first,
                      intervals[i][k].second);
        list += buf;
      }
    }
    if (intervals[i].size() > 8) list += ", ...";
    char head[160];
    std::snprintf(head, sizeof head, "cable %zu was slack for %.4g s in %zu interval%s: ", i + 1,
                  total, intervals[i].size(), intervals[i].size() == 1 ? "" : "s");
    out.push_back(head + list);
  }
  return out;
}

}  // namespace multilift

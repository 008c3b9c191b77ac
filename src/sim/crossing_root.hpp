// The instant of a cable event inside a step (docs/model.md §13): the first step length
// at which one of the links' crossing margins turns positive, bracketed to a tolerance.
#pragma once

#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace multilift {

// The bracket and the margins of every link at its ends and at a trial: the caller's
// vectors, of one size, sized once (no allocation while an event is located).
struct CrossingBracket {
  double a, b;
  std::vector<double>&g_a, &g_b, &g_c;
};

// Any link crossed: some margin > 0 (a NaN crosses nothing).
inline bool crossed(const std::vector<double>& g) {
  for (const double v : g)
    if (v > 0.0) return true;
  return false;
}

// Shrinks w to b - a <= tol, keeping no link crossed at a and some link crossed at b.
// `margins(s, g)` fills g at step length s; each call is a trial step of the integrator,
// so the count matters (halving alone needs 37 for 1e-2 s). Each link's margin is smooth
// with a simple root where the largest over the links has kinks, so the root finder
// works on one link: of those crossed at b, the one whose secant puts its root first.
// TOMS 748 (Alefeld, Potra and Shi, ACM TOMS 21, 1995, in Boost.Math) brackets that
// root; a trial at which another link has crossed counts as crossed, which moves b
// before the chosen root, and the next round chooses again. Where the margin is flat
// at 0 to rounding beside its root, the bracket is closed from a by a step that doubles
// from half a tolerance to a halving; where a margin is not finite, or after
// `max_trials`, by halving. Returns the number of trials.
template <class Margins>
int bracket_crossing(Margins&& margins, CrossingBracket& w, double tol, int max_trials) {
  constexpr double tiny = std::numeric_limits<double>::denorm_min();
  int trials = 0;
  bool from_a = false;  // the bracket is to be closed from a (the margin is flat there)
  const auto trial = [&](double s) {
    margins(s, w.g_c);
    ++trials;
    return crossed(w.g_c);
  };
  while (w.b - w.a > tol && trials < max_trials) {
    std::size_t k = w.g_b.size();  // the link to follow
    double first = w.b;
    for (std::size_t i = 0; i < w.g_b.size(); ++i) {
      const double ga = w.g_a[i], gb = w.g_b[i];
      if (!(gb > 0.0 && ga < 0.0) || !std::isfinite(ga) || !std::isfinite(gb)) continue;
      const double c = w.b - gb * ((w.b - w.a) / (gb - ga));
      if (k == w.g_b.size() || c < first) k = i, first = c;
    }
    if (k == w.g_b.size()) {  // no link to interpolate: flat at a, or not finite
      from_a = true;
      for (std::size_t i = 0; i < w.g_b.size(); ++i) from_a &= !(w.g_b[i] > 0.0) || w.g_a[i] == 0.0;
      break;
    }
    bool flat = false, other = false;  // the margin at 0 at a; another link crossed first
    const auto margin = [&](double s) {
      const bool any = trial(s);
      const double g = w.g_c[k];
      if (any && !(g > 0.0)) other = true;
      const double v = any ? (g > 0.0 && std::isfinite(g) ? g : tiny) : (g < 0.0 ? g : -tiny);
      flat = !any && !(g < 0.0);
      (any ? w.g_b : w.g_a).swap(w.g_c);  // the margins at the new end
      return v;
    };
    std::uintmax_t budget = static_cast<std::uintmax_t>(max_trials - trials);
    const auto done = [&](double a, double b) { return b - a <= tol || flat || other; };
    const auto [a, b] =
        boost::math::tools::toms748_solve(margin, w.a, w.b, w.g_a[k], w.g_b[k], done, budget);
    w.a = a, w.b = b;
    from_a = flat;
    if (!other) break;  // converged, flat beside the root, or out of trials
  }
  double away = from_a ? 0.5 * tol : std::numeric_limits<double>::infinity();
  while (w.b - w.a > tol) {
    const double c = std::fmin(w.a + away, 0.5 * (w.a + w.b));
    away *= 2.0;
    if (trial(c)) {
      w.b = c;
      w.g_b.swap(w.g_c);
    } else {
      w.a = c;
      w.g_a.swap(w.g_c);
    }
  }
  return trials;
}

}  // namespace multilift

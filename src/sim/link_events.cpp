// What the cable events of a run say: the intervals each cable was slack, its time
// slack, the warnings (docs/model.md §13).
#include <cstdio>

#include "multilift/sim/simulator.hpp"

namespace multilift {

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

const std::vector<CableEvent>& Simulator::cable_events() const {
  static const std::vector<CableEvent> none;
  return hybrid_ ? hybrid_->events() : none;
}

std::vector<double> Simulator::slack_times() const {
  std::vector<double> out(model_->n(), 0.0);
  const auto intervals = slack_intervals(cable_events(), model_->n(), time());
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const auto& [a, b] : intervals[i]) out[i] += b - a;
  return out;
}

std::vector<std::string> Simulator::cable_warnings() const {
  std::vector<std::string> out;
  const auto intervals = slack_intervals(cable_events(), model_->n(), time());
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
    // A cable slack at the start of a run that ended there (it failed at t = 0) was
    // slack for no time: "slack for 0 s in 1 interval: [0, 0] s" says nothing.
    if (!(total > 0.0)) continue;
    char head[160];
    std::snprintf(head, sizeof head, "cable %zu was slack for %.4g s in %zu interval%s: ", i + 1,
                  total, intervals[i].size(), intervals[i].size() == 1 ? "" : "s");
    out.push_back(head + list);
  }
  return out;
}

}  // namespace multilift

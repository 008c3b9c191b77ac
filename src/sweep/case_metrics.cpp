#include "case_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "metric_names.hpp"

namespace multilift::sweep {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

}  // namespace

const std::vector<MetricInfo>& builtin_metrics() {
  static const std::vector<MetricInfo> list = {
      {"final_e_y", "m",
       "|e_y| = |y - y_d| at the last logged row (for a failed case: the last row before the "
       "failure)"},
      {"peak_e_y", "m", "largest |e_y| over the logged rows"},
      {"rms_e_y", "m", "RMS of |e_y| over the logged rows of the last second"},
      {"settling_time", "s",
       "first logged time after which |e_y| stays at or below the settling threshold; empty if it "
       "never does or the case failed"},
      {"min_tension", "N",
       "least link tension of any vehicle, at every step (negative: compression)"},
      {"slack_time", "s",
       "longest time any one link was slack (a cable) or in compression (a rigid link, where a "
       "cable would go slack)"},
      {"peak_M", "N m", "largest |M_i| applied, any vehicle, at every step"},
      {"peak_Omega", "rad/s", "largest |Omega_i|, any vehicle, at every step"},
      {"min_thrust", "N", "least thrust f_i applied, any vehicle, at every step"},
      {"max_thrust", "N", "largest thrust f_i applied, any vehicle, at every step"},
      {"saturation_time", "s",
       "longest time any one vehicle had a rotor at a limit (0 without rotors)"},
      {"wall_time", "s",
       "wall time of the case (set-up and run); not in the default list, as it differs from run to "
       "run"},
  };
  return list;
}

std::vector<std::string> builtin_metric_names(bool with_wall_time) {
  std::vector<std::string> names;
  for (const MetricInfo& m : builtin_metrics())
    if (with_wall_time || std::string(m.name) != "wall_time") names.push_back(m.name);
  return names;
}

bool is_builtin_metric(const std::string& name) {
  for (const MetricInfo& m : builtin_metrics())
    if (name == m.name) return true;
  return false;
}

bool is_channel_metric(const std::string& name) {
  for (const char* p : {"final_", "peak_", "rms_"}) {
    const std::size_t n = std::char_traits<char>::length(p);
    if (name.size() > n && name.compare(0, n, p) == 0) return true;
  }
  return false;
}

std::string metric_channel(const std::string& metric) {
  if (metric == "final_e_y" || metric == "peak_e_y" || metric == "rms_e_y" ||
      metric == "settling_time")
    return "e_y";
  if (is_builtin_metric(metric)) return "";
  return metric.substr(metric.find('_') + 1);
}

Series series_named(const LogSchema& schema, const std::string& name) {
  Series s;
  if (const LogSchema::Entry* e = schema.find(name)) {
    s.size = e->size();
    for (std::size_t j = 0; j < e->copies(); ++j) s.first.push_back(e->first + j * e->stride);
    return s;
  }
  const std::size_t c = schema.column(name);
  if (c < schema.width()) {
    s.size = 1;
    s.first.push_back(c);
  }
  return s;
}

CaseMetrics::CaseMetrics(const LogSchema& schema, const SweepSpec& spec, std::size_t rows)
    : spec_(spec), y_(schema.column("y_x")), yd_(schema.column("yd_x")) {
  t_.reserve(rows);
  tracked_.push_back({"e_y", {}, {}});  // from y and y_d, whatever the controller
  for (const std::string& m : spec.metrics) {
    const std::string c = metric_channel(m);
    if (c.empty() || std::any_of(tracked_.begin(), tracked_.end(),
                                 [&](const Tracked& t) { return t.channel == c; }))
      continue;
    tracked_.push_back({c, series_named(schema, c), {}});
  }
  for (Tracked& t : tracked_) t.v.reserve(rows);
}

double CaseMetrics::reduce(const Series& s, std::span<const double> row) const {
  double worst = 0.0;
  for (std::size_t first : s.first) {
    double sq = 0.0;
    for (std::size_t k = 0; k < s.size; ++k) sq += row[first + k] * row[first + k];
    worst = std::max(worst, std::sqrt(sq));
  }
  return worst;
}

void CaseMetrics::add_e_y(double t, const double* y, const double* y_d) {
  t_.push_back(t);
  const double ex = y[0] - y_d[0], ey = y[1] - y_d[1], ez = y[2] - y_d[2];
  tracked_[0].v.push_back(std::sqrt(ex * ex + ey * ey + ez * ez));
}

void CaseMetrics::write(std::span<const double> row) {
  add_e_y(row[0], &row[y_], &row[yd_]);
  for (std::size_t k = 1; k < tracked_.size(); ++k)
    tracked_[k].v.push_back(reduce(tracked_[k].series, row));
}

void CaseMetrics::record(const Simulator& sim) {
  const double t = sim.time();
  const Vec3 y = sim.state().y(), y_d = sim.reference().position(t);
  add_e_y(t, y.data(), y_d.data());
}

void CaseMetrics::drop_last() {
  t_.pop_back();
  for (Tracked& t : tracked_) t.v.pop_back();
}

std::vector<double> CaseMetrics::values(const Simulator& sim, bool ok, double wall) const {
  const auto& vehicles = sim.diagnostics().vehicles();
  const bool stepped = !sim.diagnostics().empty();
  auto over = [&](auto field, bool largest) {
    if (!stepped) return nan;
    double v = largest ? -INFINITY : INFINITY;
    for (const auto& d : vehicles) v = largest ? std::max(v, field(d)) : std::min(v, field(d));
    return v;
  };
  const double t_end = t_.empty() ? 0.0 : t_.back();
  std::vector<double> out;
  for (const std::string& m : spec_.metrics) {
    using V = RunDiagnostics::Vehicle;
    if (m == "min_tension")
      out.push_back(over([](const V& d) { return d.min_tension; }, false));
    else if (m == "slack_time") {
      // A rigid link's time in compression, a cable's time slack: where a cable hangs loose.
      double v = over([](const V& d) { return d.compression_time; }, true);
      for (double s : sim.slack_times()) v = std::max(v, s);
      out.push_back(v);
    } else if (m == "peak_M")
      out.push_back(over([](const V& d) { return d.peak_M; }, true));
    else if (m == "peak_Omega")
      out.push_back(over([](const V& d) { return d.peak_W; }, true));
    else if (m == "min_thrust")
      out.push_back(over([](const V& d) { return d.min_f; }, false));
    else if (m == "max_thrust")
      out.push_back(over([](const V& d) { return d.max_f; }, true));
    else if (m == "saturation_time")
      out.push_back(over([](const V& d) { return d.saturation_time; }, true));
    else if (m == "wall_time")
      out.push_back(wall);
    else {
      const std::string c = metric_channel(m);
      const Tracked& tr = *std::find_if(tracked_.begin(), tracked_.end(),
                                        [&](const Tracked& t) { return t.channel == c; });
      const std::vector<double>& v = tr.v;
      const bool present = c == "e_y" || !tr.series.first.empty();
      if (v.empty() || !present) {
        out.push_back(nan);
      } else if (m == "settling_time") {
        const double threshold = spec_.settling_threshold >= 0
                                     ? spec_.settling_threshold
                                     : spec_.settling_fraction * v.front();
        std::size_t k = v.size();
        while (k > 0 && v[k - 1] <= threshold) --k;  // rows k.. stay within the threshold
        out.push_back(!ok || k == v.size() ? nan : t_[k]);
      } else if (m.rfind("final_", 0) == 0) {
        out.push_back(v.back());
      } else if (m.rfind("peak_", 0) == 0) {
        out.push_back(*std::max_element(v.begin(), v.end()));
      } else {  // rms_: over the rows of the last second, the steady state
        double sum = 0.0;
        std::size_t count = 0;
        for (std::size_t k = v.size(); k-- > 0 && t_[k] >= t_end - 1.0 - 1e-9;) {
          sum += v[k] * v[k];
          ++count;
        }
        out.push_back(std::sqrt(sum / static_cast<double>(count)));
      }
    }
  }
  return out;
}

}  // namespace multilift::sweep

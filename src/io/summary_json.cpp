#include "multilift/io/summary_json.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "json_archive.hpp"
#include "multilift/control/controllers.hpp"
#include "multilift/io/write_failure.hpp"
#include "multilift/version.hpp"
#include "readable_json.hpp"

namespace multilift {

namespace {

using detail::ordered_json;

ordered_json scenario_object(const Scenario& s) {
  Scenario copy = s;
  ordered_json j = ordered_json::object();
  detail::JsonArchive archive(j);
  copy.describe(archive);
  return j;
}

ordered_json part_value(const double* p, const Part& part) {
  if (part.cols == 1) {
    ordered_json a = ordered_json::array();
    for (std::size_t k = 0; k < part.rows; ++k) a.push_back(p[part.offset + k]);
    return a;
  }
  ordered_json rows = ordered_json::array();
  for (std::size_t r = 0; r < part.rows; ++r) {
    ordered_json row = ordered_json::array();
    for (std::size_t c = 0; c < part.cols; ++c) row.push_back(p[part.offset + c * part.rows + r]);
    rows.push_back(row);
  }
  return rows;
}

ordered_json state_object(const State& x) {
  ordered_json j = ordered_json::object();
  ordered_json vehicles = ordered_json::array();
  for (std::size_t i = 0; i < x.n(); ++i) vehicles.push_back(ordered_json::object());
  bool any_per_vehicle = false;
  for (const FactorBlock& b : x.space().blocks()) {
    const std::size_t stride = b.factor->coordinates();
    for (std::size_t e = 0; e < b.count; ++e) {
      ordered_json& into = b.per_vehicle ? vehicles[b.vehicles[e]] : j;
      for (const Part& part : b.parts)
        into[part.name] = part_value(x.data() + b.x + e * stride, part);
      // The element's modes after its coordinates, each as a one-number part.
      for (std::size_t k = 0; k < b.modes.size(); ++k)
        into[b.modes[k]] =
            ordered_json::array({static_cast<double>(x.mode(b.m + e * b.modes.size() + k))});
    }
    any_per_vehicle = any_per_vehicle || b.per_vehicle;
  }
  if (any_per_vehicle || x.n() == 0) j["vehicles"] = vehicles;
  return j;
}

// The figures as one object, a later one of the same name replacing the value of the
// first in its place. ordered_json's operator[] finds a key by a linear search, so
// filling it that way took time quadratic in the number of figures, which grows with
// the vehicles (peak and final of every error column: 40,000 vehicles took 35 s, 120,000
// more than 200 s and 6 GB). Here each name is found in a hash map and the pair appended
// to the object's vector directly: linear.
ordered_json figures_object(const Figures& figures, const Figures& diagnostics) {
  ordered_json f = ordered_json::object();
  auto& pairs = f.get_ref<ordered_json::object_t&>();
  std::unordered_map<std::string, std::size_t> at;
  at.reserve(figures.size() + diagnostics.size());
  for (const Figures* list : {&figures, &diagnostics})
    for (const auto& [name, value] : *list) {
      const auto [it, added] = at.emplace(name, pairs.size());
      if (added)
        pairs.ordered_json::object_t::Container::emplace_back(name, value);
      else
        (pairs.begin() + static_cast<std::ptrdiff_t>(it->second))->second = value;
    }
  return f;
}

ordered_json log_object(const LogSchema& schema) {
  ordered_json channels = ordered_json::array();
  for (const LogSchema::Entry& e : schema.channels()) {
    const Channel& c = e.channel;
    ordered_json columns = ordered_json::array();
    for (std::size_t i = 0; i < e.copies(); ++i)
      for (std::size_t k = 0; k < e.size(); ++k)
        columns.push_back(schema.columns()[e.first + i * e.stride + k]);
    ordered_json channel = {{"name", c.name},
                            {"shape", c.cols == 1 ? (c.rows == 1 ? ordered_json::array()
                                                                 : ordered_json::array({c.rows}))
                                                  : ordered_json::array({c.rows, c.cols})},
                            {"per_vehicle", e.per_vehicle},
                            {"unit", c.unit},
                            {"description", c.doc},
                            {"columns", columns}};
    // Only some vehicles log it: which, numbered from 1 as in the column names.
    if (e.per_vehicle && e.vehicles.size() != schema.n()) {
      ordered_json numbers = ordered_json::array();
      for (const std::size_t i : e.vehicles) numbers.push_back(i + 1);
      channel["logged_vehicles"] = numbers;
    }
    channels.push_back(std::move(channel));
  }
  return {{"vehicles", schema.n()}, {"columns", schema.width()}, {"channels", channels}};
}

}  // namespace

std::string scenario_json(const Scenario& resolved) {
  return detail::readable(scenario_object(resolved));
}

std::string state_json(const State& x) {
  return detail::readable(state_object(x));
}

namespace {

ordered_json summary_object(const Scenario& resolved, const RunOutcome& outcome,
                            const Figures& figures, const LogSchema& schema) {
  ordered_json j;
  j["multilift_version"] = version;
  j["status"] = outcome.ok ? std::string("ok") : outcome.error;
  j["outcome"] = {{"result", flight_result_name(outcome.flight.result)},
                  {"reason", outcome.flight.reason},
                  {"t", outcome.flight.t}};
  j["steps"] = outcome.steps;
  j["t_final"] = outcome.t_final;
  j["wall_seconds"] = outcome.wall_seconds;
  j["scenario_file"] = resolved.source;
  j["scenario"] = scenario_object(resolved);
  j["final_state"] = state_object(outcome.final_state);
  j["figures"] = figures_object(figures, outcome.diagnostics);
  // Which figures follow every step and which only the logged rows: min_tension (every
  // step) can be lower than logged_tension_min (the rows), docs/model.md §12.
  ordered_json over_steps = ordered_json::array(), over_rows = ordered_json::array();
  for (const auto& figure : figures) over_rows.push_back(figure.first);
  for (const auto& figure : outcome.diagnostics) over_steps.push_back(figure.first);
  j["figures_over"] = {{"every_step", over_steps}, {"logged_rows", over_rows}};
  j["warnings"] = outcome.warnings;
  // The attitude gains the vehicles flew with where the scenario had them chosen, sized
  // from an inertia (gains.attitude) or a vehicle's own: what `validate` prints, kept with
  // the run (docs/model.md, "Attitude gains sized to the vehicle"). Absent where every
  // vehicle flies controller.gains' k_R and k_Omega as written.
  const std::vector<AttitudeGains> gains =
      vehicle_attitude_gains(resolved.controller, model_parameters(resolved));
  if (std::any_of(gains.begin(), gains.end(),
                  [](const AttitudeGains& g) { return g.source != "controller.gains"; })) {
    ordered_json list = ordered_json::array();
    for (std::size_t i = 0; i < gains.size(); ++i) {
      const AttitudeGains& g = gains[i];
      ordered_json v = {
          {"vehicle", i + 1}, {"k_R", g.k_R}, {"k_Omega", g.k_Omega}, {"source", g.source}};
      if (g.sized) {
        v["natural_frequency"] = g.natural_frequency;
        v["damping"] = g.damping;
        v["automatic"] = g.automatic;
      }
      list.push_back(v);
    }
    j["attitude_gains"] = list;
  }
  bool cables = false;
  for (const VehicleSpec& v : resolved.vehicles)
    cables |= v.has_link && v.link.parameters.type == "cable";
  if (cables) {
    const std::size_t n = resolved.vehicles.size();
    const auto intervals = slack_intervals(outcome.cable_events, n, outcome.t_final);
    ordered_json links = ordered_json::array(), events = ordered_json::array();
    for (std::size_t i = 0; i < n; ++i) {
      const VehicleSpec& v = resolved.vehicles[i];
      if (!(v.has_link && v.link.parameters.type == "cable")) continue;
      double total = 0.0;
      for (const auto& [a, b] : intervals[i]) total += b - a;
      std::size_t slackened = 0;
      for (const CableEvent& e : outcome.cable_events) slackened += e.link == i && !e.taut;
      links.push_back({{"link", i + 1},
                       {"restitution", v.link.parameters.restitution},
                       {"slack_events", slackened},
                       {"slack_time", total}});
    }
    for (const CableEvent& e : outcome.cable_events) {
      ordered_json ev = {{"t", e.t}, {"link", e.link + 1}, {"kind", e.taut ? "taut" : "slack"}};
      if (e.taut) ev["impulse"] = e.impulse;
      events.push_back(ev);
    }
    j["cables"] = {{"links", links}, {"events", events}};
  }
  if (outcome.allocation_times) {  // docs/model.md §19, "Logged"
    const SolveTimes& s = *outcome.allocation_times;
    // In µs to the ns: the quantiles are good to 6 % (SolveTimes), the clock to about that.
    const auto us = [](double seconds) { return std::round(1e9 * seconds) / 1e3; };
    j["allocation"] = {{"solves", s.count()},
                       {"softened", s.softened()},
                       {"solve_time_us",
                        {{"median", us(s.quantile(0.5))},
                         {"p99", us(s.quantile(0.99))},
                         {"max", us(s.max())},
                         {"mean", us(s.mean())}}}};
  }
  j["log"] = log_object(schema);
  return j;
}

}  // namespace

std::string summary_json(const Scenario& resolved, const RunOutcome& outcome,
                         const Figures& figures, const LogSchema& schema) {
  // Non-finite numbers (a failed run's last state) become null rather than invalid JSON.
  return detail::readable(summary_object(resolved, outcome, figures, schema));
}

std::string summary_json(const Scenario& resolved, const RunOutcome& outcome,
                         const Figures& figures, const LogSchema& schema,
                         const IncompleteLog& log) {
  ordered_json j = summary_object(resolved, outcome, figures, schema);
  if (outcome.ok) j["status"] = log.error;
  ordered_json file = {{"complete", false}, {"error", log.error}, {"rows", log.rows}};
  file["t_last"] = std::isfinite(log.t_last) ? ordered_json(log.t_last) : ordered_json(nullptr);
  j["log_file"] = std::move(file);
  return detail::readable(j);
}

IncompleteLog read_incomplete_log(const std::string& path, std::string error) {
  IncompleteLog log{std::move(error), 0, std::numeric_limits<double>::quiet_NaN()};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return log;
  std::string last, line;
  std::size_t lines = 0;
  char buf[1 << 16];
  for (std::size_t k; (k = std::fread(buf, 1, sizeof buf, f)) > 0;)
    for (std::size_t i = 0; i < k; ++i) {
      if (buf[i] != '\n') {
        if (line.size() < 64) line += buf[i];  // the first number is all that is read
        continue;
      }
      ++lines;
      last.swap(line);
      line.clear();
    }
  std::fclose(f);
  if (lines >= 2) {
    log.rows = lines - 1;
    log.t_last = std::strtod(last.c_str(), nullptr);
  }
  return log;
}

void write_text_file(const std::string& path, const std::string& text) {
  // Written beside and renamed into place: a kill or a full disk leaves the old file or
  // the new one, never a part of it.
  const std::string tmp = path + ".tmp";
  // NAME.tmp is this writer's own: whatever is there (a link, whose target is left
  // alone) is removed, and the file is created anew, never through a link
  // (docs/hardening.md, "No links followed").
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  std::FILE* f = fd < 0 ? nullptr : ::fdopen(fd, "wb");
  if (f == nullptr && fd >= 0) ::close(fd);
  if (f == nullptr)
    throw std::runtime_error("cannot open " + tmp + " for writing: " + std::strerror(errno));
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int saved = errno;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    const int why = wrote ? errno : saved;
    std::remove(tmp.c_str());
    throw std::runtime_error(write_failure(path, why));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int why = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(why));
  }
}

}  // namespace multilift

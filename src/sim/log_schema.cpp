#include "multilift/sim/log_schema.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace multilift {

// core_groups, rotor_groups and link_groups are in sample_channels.cpp, beside the code
// that writes their columns.

std::vector<std::string> LogSchema::column_names(const Channel& c, bool per_vehicle,
                                                 std::size_t i) {
  const std::string stem = c.column + (per_vehicle ? std::to_string(i) : "");
  if (c.rows == 1 && c.cols == 1) return {stem};
  std::vector<std::string> names;
  if (c.cols == 1) {
    const char* const axes[] = {"_x", "_y", "_z"};
    for (std::size_t k = 0; k < c.rows; ++k)
      names.push_back(stem + (c.rows == 3 ? std::string(axes[k]) : '_' + std::to_string(k + 1)));
    return names;
  }
  for (std::size_t r = 1; r <= c.rows; ++r)
    for (std::size_t k = 1; k <= c.cols; ++k)
      names.push_back(stem + "_" + std::to_string(r) + std::to_string(k));
  return names;
}

std::size_t LogSchema::width(const ChannelGroup& g) const {
  std::size_t w = 0;
  for (const Channel& c : g.channels) w += c.rows * c.cols;
  return w * (g.per_vehicle ? (g.vehicles.empty() ? n_ : g.vehicles.size()) : 1);
}

void LogSchema::append(const std::vector<ChannelGroup>& groups) {
  for (const ChannelGroup& g : groups) {
    std::size_t group_width = 0;
    for (const Channel& c : g.channels) group_width += c.rows * c.cols;
    std::vector<std::size_t> vehicles;
    if (g.per_vehicle) {
      vehicles = g.vehicles;
      if (vehicles.empty())
        for (std::size_t i = 0; i < n_; ++i) vehicles.push_back(i);
    }
    const std::size_t start = names_.size();
    std::size_t offset = 0;
    for (const Channel& c : g.channels) {
      entries_.push_back(
          {c, g.per_vehicle, start + offset, g.per_vehicle ? group_width : 0, vehicles});
      offset += c.rows * c.cols;
    }
    if (!g.per_vehicle) {
      for (const Channel& c : g.channels)
        for (std::string& name : column_names(c, false, 0)) names_.push_back(std::move(name));
      continue;
    }
    for (const std::size_t i : vehicles)
      for (const Channel& c : g.channels)
        for (std::string& name : column_names(c, true, i + 1)) names_.push_back(std::move(name));
  }
}

const LogSchema::Entry* LogSchema::find(std::string_view name) const {
  for (const Entry& e : entries_)
    if (e.channel.name == name) return &e;
  return nullptr;
}

std::size_t LogSchema::column(std::string_view column) const {
  return static_cast<std::size_t>(std::find(names_.begin(), names_.end(), column) - names_.begin());
}

SummaryFigures::SummaryFigures(const LogSchema& schema) {
  // Whole-run figures first, then one pair per error column, in column order.
  for (const Summary kind : {Summary::initial_final, Summary::range}) {
    for (const LogSchema::Entry& e : schema.channels()) {
      if (e.channel.summary != kind) continue;
      Tracked t{e.channel.name, kind, {}};
      for (std::size_t i = 0; i < e.copies(); ++i)
        for (std::size_t k = 0; k < e.size(); ++k) t.columns.push_back(e.first + i * e.stride + k);
      tracked_.push_back(std::move(t));
    }
  }
  // A signed vector error (a rigid load's e_R0) has one figure, its norm's, named for the
  // channel; it stands where its first column does.
  std::vector<std::pair<std::size_t, Tracked>> errors;
  for (const LogSchema::Entry& e : schema.channels()) {
    if (e.channel.summary == Summary::peak_final_norm) {
      if (e.copies() != 1)
        throw std::logic_error(
            "SummaryFigures: a norm's figure is of one quantity, not per vehicle");
      Tracked t{e.channel.name, Summary::peak_final_norm, {}};
      for (std::size_t k = 0; k < e.size(); ++k) t.columns.push_back(e.first + k);
      errors.emplace_back(e.first, std::move(t));
    }
    if (e.channel.summary != Summary::peak_final) continue;
    for (std::size_t i = 0; i < e.copies(); ++i)
      for (std::size_t k = 0; k < e.size(); ++k) {
        const std::size_t column = e.first + i * e.stride + k;
        errors.emplace_back(column,
                            Tracked{schema.columns()[column], Summary::peak_final, {column}});
      }
  }
  std::stable_sort(errors.begin(), errors.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [column, t] : errors) tracked_.push_back(std::move(t));
}

void SummaryFigures::add(std::span<const double> row) {
  for (Tracked& t : tracked_) {
    switch (t.kind) {
      case Summary::initial_final:
        if (!any_) t.a = row[t.columns[0]];
        t.b = row[t.columns[0]];
        break;
      case Summary::range:
        if (!any_) {
          t.a = std::numeric_limits<double>::infinity();
          t.b = -std::numeric_limits<double>::infinity();
        }
        for (std::size_t c : t.columns) {
          t.a = std::min(t.a, row[c]);
          t.b = std::max(t.b, row[c]);
        }
        break;
      case Summary::peak_final:
        if (!any_) t.a = 0.0;
        t.b = row[t.columns[0]];
        t.a = std::max(t.a, t.b);
        break;
      case Summary::peak_final_norm: {
        if (!any_) t.a = 0.0;
        double sum = 0.0;
        for (std::size_t c : t.columns) sum += row[c] * row[c];
        t.b = std::sqrt(sum);
        t.a = std::max(t.a, t.b);
        break;
      }
      case Summary::none:
        break;
    }
  }
  any_ = true;
}

std::vector<std::pair<std::string, double>> SummaryFigures::figures() const {
  std::vector<std::pair<std::string, double>> f;
  if (!any_) return f;
  for (const Tracked& t : tracked_) {
    switch (t.kind) {
      case Summary::initial_final:
        f.emplace_back(t.name + "_initial", t.a);
        f.emplace_back(t.name + "_final", t.b);
        break;
      case Summary::range:
        // Named for the rows they come from: tension_min read as the run's least tension,
        // which min_tension (every step) is, and the rows' can be higher.
        f.emplace_back("logged_" + t.name + "_min", t.a);
        f.emplace_back("logged_" + t.name + "_max", t.b);
        break;
      case Summary::peak_final:
      case Summary::peak_final_norm:
        f.emplace_back("peak_" + t.name, t.a);
        f.emplace_back("final_" + t.name, t.b);
        break;
      case Summary::none:
        break;
    }
  }
  return f;
}

}  // namespace multilift

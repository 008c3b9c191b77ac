#pragma once
// The log of a run: the columns of trajectory.csv, in order, and what each means. It is
// assembled from channel groups (spec/channels.hpp): first those of the core, which
// are the fixed output contract,
//
//   t, y_x, y_y, y_z, v_x, v_y, v_z, yd_x, yd_y, yd_z,
//   per vehicle i = 1..n: qi_x..z, wi_x..z, Ri_11 … Ri_33 (row by row), Wi_x..z, fi,
//                         Mi_x..z, tensioni
//   energy, kinetic_internal, power,
//   per vehicle i = 1..n: xi_x..z
//
// then those of the controller and of the disturbances. The CSV writer, the arrays of
// Python's Result, the figures of summary.json, the column table of the README and the
// replay page all read it (docs/architecture.md).
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "multilift/model/link.hpp"
#include "multilift/spec/channels.hpp"

namespace multilift {

class LogSchema {
 public:
  // Where a channel's values are: the value of the j-th vehicle logged (vehicle
  // vehicles[j]; j = 0 for a channel logged once), component k (row-major for a matrix),
  // is in column first + j·stride + k.
  struct Entry {
    Channel channel;
    bool per_vehicle = false;
    std::size_t first = 0, stride = 0;
    std::vector<std::size_t> vehicles;  // per vehicle: the vehicles logged, from 0
    std::size_t size() const { return channel.rows * channel.cols; }
    std::size_t copies() const { return per_vehicle ? vehicles.size() : 1; }
  };

  explicit LogSchema(std::size_t n) : n_(n) {}

  // The core channels, the CSV contract above.
  static const std::vector<ChannelGroup>& core_groups();
  // A rigid-body load's attitude and body rate, right after the core:
  //   R0_11..R0_33 (R_0 row by row), W0_x..z (Ω_0, body frame).
  static const std::vector<ChannelGroup>& payload_groups();
  // The rotors of the vehicles listed (from 0; none: no group), after the core:
  //   rotori_1..4 (thrust of each rotor that acts), fci, Mci_x..z (the command),
  //   saturatedi (1 when the mixer had to cut the command).
  static std::vector<ChannelGroup> rotor_groups(const std::vector<std::size_t>& vehicles);
  // The channels of a link kind (LinkKind::channels) for the vehicles listed (none, or a
  // kind without channels: no group), after the rotors, kind by kind in registry order:
  //   cable: slacki (1 while slack), distancei (|x_i - y|), xdoti_x..z (ẋ_i);
  //   elastic: stretchi (d - l_i).
  static std::vector<ChannelGroup> link_groups(const LinkKind& kind,
                                               const std::vector<std::size_t>& vehicles);
  // Appends groups after the columns present.
  void append(const std::vector<ChannelGroup>& groups);

  std::size_t n() const { return n_; }
  std::size_t width() const { return names_.size(); }
  const std::vector<std::string>& columns() const { return names_; }
  const std::vector<Entry>& channels() const { return entries_; }
  // The channel named `name` (Python's name), or null.
  const Entry* find(std::string_view name) const;
  // The column named `column`, or width() when there is none.
  std::size_t column(std::string_view column) const;
  // The number of values a group logs.
  std::size_t width(const ChannelGroup& g) const;
  // Column names of channel c for vehicle i (1-based in the names).
  static std::vector<std::string> column_names(const Channel& c, bool per_vehicle, std::size_t i);

 private:
  std::size_t n_;
  std::vector<std::string> names_;
  std::vector<Entry> entries_;
};

// The figures of summary.json, accumulated over the logged rows from the channels'
// Summary kinds: <name>_initial and <name>_final, then logged_<name>_min and _max over
// all its columns, then peak_<column> and final_<column> of each error column.
class SummaryFigures {
 public:
  explicit SummaryFigures(const LogSchema& schema);
  void add(std::span<const double> row);
  std::vector<std::pair<std::string, double>> figures() const;

 private:
  struct Tracked {
    std::string name;
    Summary kind;
    std::vector<std::size_t> columns;
    double a = 0.0, b = 0.0;  // initial, final / min, max / peak, final
  };
  std::vector<Tracked> tracked_;
  bool any_ = false;
};

}  // namespace multilift

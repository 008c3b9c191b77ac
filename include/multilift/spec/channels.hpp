#pragma once
// What a run logs, declared by whoever computes it (the core, a controller, a
// disturbance): named quantities with their shape, unit and meaning, from which sim/
// assembles the log schema of a run (sim/log_schema.hpp); control/input_source.hpp has
// the interface that computes them. docs/architecture.md.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace multilift {

// Which figures of summary.json a channel contributes, over the logged rows.
enum class Summary {
  none,
  peak_final,       // peak_<column>, final_<column> of each column (error norms)
  peak_final_norm,  // peak_<name>, final_<name> of the norm of its columns (a load's vector error)
  initial_final,    // <name>_initial, <name>_final
  range,            // logged_<name>_min, logged_<name>_max over all columns (every vehicle)
};

// One quantity: a scalar (1×1), a vector (3×1: columns _x, _y, _z) or a matrix (3×3:
// _11 … _33, row by row). Per vehicle, the vehicle's number follows the stem:
// q2_x, R2_13, tension2.
struct Channel {
  std::string name;    // the name in Python and in summary.json: "y_dot", "tension"
  std::string column;  // the CSV stem: "v", "tension"
  std::size_t rows = 1, cols = 1;
  std::string unit;  // "m", "N", "deg", ... or "" for none
  std::string doc;
  Summary summary = Summary::none;
};

// Consecutive channels, logged once or once per vehicle (each vehicle's channels
// together, vehicle after vehicle), for every vehicle or for some (the rotor channels of
// the vehicles that have rotors).
struct ChannelGroup {
  ChannelGroup() = default;
  ChannelGroup(bool per_vehicle, std::vector<Channel> channels,
               std::vector<std::size_t> vehicles = {})
      : per_vehicle(per_vehicle), channels(std::move(channels)), vehicles(std::move(vehicles)) {}
  bool per_vehicle = false;
  std::vector<Channel> channels;
  std::vector<std::size_t> vehicles;  // per vehicle: those logged (from 0); empty for all
};

}  // namespace multilift

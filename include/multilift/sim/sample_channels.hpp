#pragma once
// The columns of a logged row, each group declared and written in one place: the core
// (the CSV contract, log_schema.hpp), the rotors', each link kind's, then the
// controller's and the disturbances' channels (ChannelSource). The Simulator builds its
// schema from the same list it writes a row with (docs/architecture.md, "The log").
#include <memory>
#include <vector>

#include "multilift/control/input_source.hpp"
#include "multilift/reference/reference.hpp"
#include "multilift/sim/closed_loop.hpp"

namespace multilift {

// What a row is made of: the instant, the state (and as the controller sees it,
// link_view), the closed loop's evaluation there and the reference.
struct Instant {
  double t;
  const Model& model;
  const State& x;
  const State& seen;
  const ClosedLoop::Evaluation& e;
  const Reference& reference;
};

class SampleChannels {
 public:
  virtual ~SampleChannels() = default;
  virtual const std::vector<ChannelGroup>& groups() const = 0;
  // Writes every value of groups(), in column order; may throw as an InputSource does.
  virtual void write(const Instant& s, double* out) = 0;
};

// The core, rotor and link columns of `model`, in order.
std::vector<std::unique_ptr<SampleChannels>> model_channels(const Model& model);
// A ChannelSource's columns: it reads the state as the controller sees it (a
// controller's) or as it is (a disturbance's).
std::unique_ptr<SampleChannels> source_channels(ChannelSource& source, bool as_seen);

}  // namespace multilift

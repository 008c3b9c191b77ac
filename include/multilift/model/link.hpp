#pragma once
// What joins a vehicle to the load: a link kind (docs/model.md §13, §14;
// docs/architecture.md, "Links"). Each kind is one registered type that declares
//   - its keys in a scenario's `link:` section and its parameters (LinkParameters),
//   - whether its vehicle can fly free of the length l_i: then the link has a block
//     (r_i = y - x_i, ṙ_i) in the state and one mode (State::modes), 0 while it holds
//     the vehicle at l_i, nonzero while the vehicle is free,
//   - its pull on a free vehicle, its stored energy,
//   - its guard (the crossing margin, > 0 when it switches mode) and what a crossing does,
//   - its part in the impulse and tension problems (link_problems.hpp),
//   - the log channels it adds.
// The hybrid step (sim/hybrid_step.hpp) and the equations of motion (dynamics.hpp) are
// written once over these; a new kind is its file in src/model/links/ and a line in the
// table of src/model/links/link_kinds.cpp.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "multilift/geometry/types.hpp"
#include "multilift/spec/channels.hpp"

namespace multilift {

class Archive;

// The parameters of every kind, by `type`; each kind reads its own.
struct LinkParameters {
  std::string type = "rigid";
  double restitution = 0.0;  // cable: e of the tautening impact, in [0, 1]
  double stiffness = 0.0;    // elastic: k [N/m]
  double damping = 0.0;      // elastic: c [N s/m]
};

// The mode of a link that holds its vehicle at l_i; every other value is free flight,
// slack_mode the one without force (a slack cable) that a unilateral link is let go to.
inline constexpr std::uint8_t held_mode = 0, slack_mode = 1;

// What a link takes part in when links are coupled through the load: rigid links are
// bilateral constraints, cables unilateral ones (they pull, never push), elastic links
// neither (their force is a function of the state).
enum class LinkContact { none, bilateral, unilateral };

// The state of one link at an instant, as its guard and its log see it.
struct LinkSense {
  std::uint8_t mode = held_mode;
  double d = 0.0;        // |x_i - y| [m]
  double d_dot = 0.0;    // its rate [m/s]
  double tension = 0.0;  // of a held link, from the constrained dynamics [N]
};

// One vehicle's link, made from its parameters and its length l_i.
class Link {
 public:
  virtual ~Link() = default;
  virtual const char* type() const = 0;
  virtual LinkContact contact() const = 0;
  virtual double restitution() const { return 0.0; }
  // The tension of a free link [N] at span d and rate ḋ in `mode`: -T q_i on the load,
  // +T q_i on the vehicle (q_i = (y - x_i)/d). Only kinds with pulls() are asked.
  virtual bool pulls() const { return false; }
  virtual double pull(std::uint8_t mode, double d, double d_dot) const {
    (void)mode, (void)d, (void)d_dot;
    return 0.0;
  }
  // Energy stored in the link at span d [J] (0 for inextensible links).
  virtual double potential(double d) const {
    (void)d;
    return 0.0;
  }
  // Whether `mode` is one of this kind's modes (a state set from outside is checked).
  virtual bool takes_mode(std::uint8_t mode) const { return mode == held_mode; }
  // The mode a free-flight link starts in at span d and rate ḋ; a unilateral one that
  // starts at its length starts held (the Simulator then settles it, sim/hybrid_step.hpp).
  virtual std::uint8_t initial_mode(double d, double d_dot) const {
    (void)d, (void)d_dot;
    return held_mode;
  }
  // The crossing margin: > 0 when the link must switch out of s.mode. For doubles a > b
  // exactly when a - b > 0, so a guard written as a difference flags exactly its crossing.
  virtual double margin(const LinkSense& s) const {
    (void)s;
    return -std::numeric_limits<double>::infinity();
  }
  // The mode after a crossing of a link whose contact is none (a unilateral link switches
  // between held and free through the hybrid step's impulse and tension problems).
  virtual std::uint8_t crossed(std::uint8_t mode) const { return mode; }
  // The values of its kind's log channels (LinkKind::channels) for one vehicle, in
  // order; x_dot is the vehicle's velocity.
  virtual void log(const LinkSense& s, const Vec3& x_dot, double* out) const {
    (void)s, (void)x_dot, (void)out;
  }

 protected:
  explicit Link(double l) : l_(l) {}
  double l_;  // l_i [m]
};

// The link kind registry: one entry per `type`, rigid first (the default).
struct LinkKind {
  const char* type;
  const char* doc;  // one line for the key reference
  // Its vehicle can be off l_i: a block (r_i, ṙ_i) and a mode in the state.
  bool free_flight;
  // Its keys in the `link:` section (after `type`), read into p; `chosen` is whether the
  // section's type is this kind (keys of another kind are refused).
  void (*describe)(Archive& a, LinkParameters& p, bool chosen);
  // Throws std::invalid_argument (prefixed with the vehicle by the Model) for parameters
  // it cannot take.
  std::shared_ptr<const Link> (*make)(const LinkParameters& p, double l);
  // Per-vehicle log channels of this kind, after the rotors' (docs/model.md §12); none
  // for an empty list.
  std::vector<Channel> (*channels)() = nullptr;
  // Checks the span a vehicle starts at (`link.distance`, `link.distance_rate`) against
  // the link's length, throwing SpecError; null: any span (> 0) and rate.
  void (*check_start)(double distance, double distance_rate, double link_length) = nullptr;
};
const std::vector<LinkKind>& link_kinds();
// The kind of `type`; throws std::invalid_argument naming the known ones.
const LinkKind& link_kind(const std::string& type);
std::vector<std::string> link_type_names();
// For check_start: an inextensible link spans at most its length (SpecError on distance).
void check_span_within_length(double distance, double link_length);

}  // namespace multilift

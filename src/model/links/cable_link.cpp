// A cable: inextensible while taut (held at l_i, the constrained equations), no force
// while slack (its vehicle flies free), taut again with an impulse of restitution e
// (docs/model.md §13). A unilateral contact: the hybrid step lets it go when its tension
// would turn negative and takes it up, with the impulse problem, when it reaches l_i.
#include "multilift/model/link.hpp"
#include "multilift/spec/archive.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::links {
namespace {

// A slack cable snaps taut when |r| exceeds l_i by this fraction: 1e-13 m on 1 m, far
// below what the model resolves, far above the rounding of |l_i q_i|; it keeps a cable
// just let go (|r| = l_i to rounding) from snapping back at once.
constexpr double span_margin = 1e-13;

class CableLink final : public Link {
 public:
  CableLink(double l, double e) : Link(l), e_(e) {}
  const char* type() const override { return "cable"; }
  LinkContact contact() const override { return LinkContact::unilateral; }
  double restitution() const override { return e_; }
  bool takes_mode(std::uint8_t mode) const override {
    return mode == held_mode || mode == slack_mode;
  }
  std::uint8_t initial_mode(double d, double) const override {
    return d < l_ ? slack_mode : held_mode;
  }
  double margin(const LinkSense& s) const override {
    // Slack: reaching l_i while lengthening; taut: the taut dynamics would push.
    return s.mode != held_mode ? s.d - l_ * (1.0 + span_margin) : -s.tension;
  }
  void log(const LinkSense& s, const Vec3& x_dot, double* out) const override {
    out[0] = s.mode != held_mode ? 1.0 : 0.0;
    out[1] = s.d;
    out[2] = x_dot.x();
    out[3] = x_dot.y();
    out[4] = x_dot.z();
  }

 private:
  double e_;
};

void describe_cable(Archive& a, LinkParameters& p, bool chosen) {
  a.number({.key = "restitution",
            .doc = "e of the impact when the cable snaps taut, in [0, 1]: the lengthening rate "
                   "after it is -e times the rate before; 0: perfectly inelastic",
            .default_doc = "0"},
           p.restitution, Bound::non_negative);
  a.check([&p, chosen] {
    if (p.restitution > 1.0)
      throw SpecError("restitution", "must be in [0, 1], found " + number_text(p.restitution));
    if (p.restitution != 0.0 && !chosen)
      throw SpecError("restitution", "applies to a cable (type: cable) only");
  });
}

std::shared_ptr<const Link> make_cable(const LinkParameters& p, double l) {
  const double e = p.restitution;
  if (!(e >= 0.0 && e <= 1.0))
    throw std::invalid_argument("cable restitution must be in [0, 1], got " + number_text(e));
  return std::make_shared<CableLink>(l, e);
}

// A cable spans at most its length; it starts slack below it, with any rate, or taut.
void check_cable_start(double distance, double distance_rate, double link_length) {
  check_span_within_length(distance, link_length);
  if (distance >= link_length && distance_rate != 0.0)
    throw SpecError("distance_rate",
                    "a taut cable's span does not change; give distance < link_length for a "
                    "cable that starts slack");
}

std::vector<Channel> cable_channels() {
  return {{"slack", "slack", 1, 1, "", "1 while the cable is slack, 0 while taut"},
          {"distance", "distance", 1, 1, "m", "|x_i - p_i| (p_i as for x), l_i while taut"},
          {"x_dot", "xdot", 3, 1, "m/s", "vehicle velocity ẋ_i, in both modes"}};
}

}  // namespace

LinkKind cable_kind() {
  return {"cable",
          "inextensible when taut, no force when slack, taut again with an impulse",
          true,
          describe_cable,
          make_cable,
          cable_channels,
          check_cable_start};
}

}  // namespace multilift::links

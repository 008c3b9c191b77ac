// An elastic cable: a rope of rest length l_i, stiffness k and damping c, whose vehicle
// flies free in R³ and is pulled toward the load with the tension
//   T = max(0, k (d - l_i) + c ḋ) while d >= l_i, T = 0 while d < l_i
// (d = |x_i - y|): no force while shorter than its length, and no pushing by the damper
// (docs/model.md §14). Its modes are "not pulling" and "pulling", switched where
// φ = min(d - l_i, k (d - l_i) + c ḋ) crosses 0, so that every step integrates a smooth
// force and the kink of T is an event located inside the step.
#include <algorithm>
#include <cmath>

#include "multilift/model/link.hpp"
#include "multilift/spec/archive.hpp"
#include "multilift/spec/format.hpp"

namespace multilift::links {
namespace {

constexpr std::uint8_t loose_mode = slack_mode, pulling_mode = 2;

class ElasticLink final : public Link {
 public:
  ElasticLink(double l, double k, double c) : Link(l), k_(k), c_(c) {}
  const char* type() const override { return "elastic"; }
  LinkContact contact() const override { return LinkContact::none; }
  bool pulls() const override { return true; }
  bool takes_mode(std::uint8_t mode) const override {
    return mode == loose_mode || mode == pulling_mode;
  }
  // In the pulling mode the force is k (d - l) + c ḋ, also past the crossing inside a
  // trial step, so that the guard sees it turn (a smooth extension, as a taut cable's).
  double pull(std::uint8_t mode, double d, double d_dot) const override {
    return mode == pulling_mode ? k_ * (d - l_) + c_ * d_dot : 0.0;
  }
  double potential(double d) const override {
    const double s = std::max(d - l_, 0.0);
    return 0.5 * k_ * s * s;  // ½ k (d - l)² while stretched
  }
  std::uint8_t initial_mode(double d, double d_dot) const override {
    return phi(d, d_dot) > 0.0 ? pulling_mode : loose_mode;
  }
  double margin(const LinkSense& s) const override {
    return s.mode == pulling_mode ? -phi(s.d, s.d_dot) : phi(s.d, s.d_dot);
  }
  std::uint8_t crossed(std::uint8_t mode) const override {
    return mode == pulling_mode ? loose_mode : pulling_mode;
  }
  void log(const LinkSense& s, const Vec3&, double* out) const override { out[0] = s.d - l_; }

 private:
  double phi(double d, double d_dot) const { return std::min(d - l_, k_ * (d - l_) + c_ * d_dot); }
  double k_, c_;
};

void describe_elastic(Archive& a, LinkParameters& p, bool chosen) {
  a.number({.key = "stiffness",
            .doc = "k of an elastic cable: its tension is k (d - l_i) + c ḋ while that is "
                   "positive and d = |x_i - y| >= l_i, else 0",
            .unit = "N/m",
            .default_doc = "required for type: elastic"},
           p.stiffness, Bound::non_negative);
  a.number({.key = "damping",
            .doc = "c of an elastic cable (the damper only ever lessens the pull, never pushes)",
            .unit = "N s/m",
            .default_doc = "0"},
           p.damping, Bound::non_negative);
  a.check([&p, chosen] {
    if (!chosen && (p.stiffness != 0.0 || p.damping != 0.0))
      throw SpecError(p.stiffness != 0.0 ? "stiffness" : "damping",
                      "applies to an elastic cable (type: elastic) only");
    if (chosen && !(p.stiffness > 0.0))
      throw SpecError("stiffness", "an elastic cable (type: elastic) needs a stiffness > 0 N/m");
  });
}

std::shared_ptr<const Link> make_elastic(const LinkParameters& p, double l) {
  if (!(std::isfinite(p.stiffness) && p.stiffness > 0.0))
    throw std::invalid_argument("elastic link stiffness must be positive and finite, got " +
                                number_text(p.stiffness));
  if (!(std::isfinite(p.damping) && p.damping >= 0.0))
    throw std::invalid_argument("elastic link damping must be >= 0 and finite, got " +
                                number_text(p.damping));
  return std::make_shared<ElasticLink>(l, p.stiffness, p.damping);
}

std::vector<Channel> elastic_channels() {
  return {{"stretch", "stretch", 1, 1, "m", "d - l_i of an elastic cable, d = |x_i - y|"}};
}

}  // namespace

LinkKind elastic_kind() {
  return {"elastic",
          "a rope of stiffness k and damping c: pulls when stretched beyond l_i, no force within "
          "it",
          true,
          describe_elastic,
          make_elastic,
          elastic_channels};
}

}  // namespace multilift::links

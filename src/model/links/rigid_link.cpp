// The paper's link: a massless rod of length l_i that pushes and pulls, a bilateral
// constraint in every evaluation (docs/model.md §2).
#include "multilift/model/link.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift::links {
namespace {

class RigidLink final : public Link {
 public:
  explicit RigidLink(double l) : Link(l) {}
  const char* type() const override { return "rigid"; }
  LinkContact contact() const override { return LinkContact::bilateral; }
};

void describe_rigid(Archive&, LinkParameters&, bool) {}

std::shared_ptr<const Link> make_rigid(const LinkParameters&, double l) {
  return std::make_shared<RigidLink>(l);
}

// A rod spans its length, from the start.
void check_rigid_start(double distance, double distance_rate, double link_length) {
  check_span_within_length(distance, link_length);
  if (distance < link_length || distance_rate != 0.0)
    throw SpecError(distance < link_length ? "distance" : "distance_rate",
                    "applies to a cable (type: cable) only: a rigid link spans link_length");
}

}  // namespace

LinkKind rigid_kind() {
  return {"rigid",
          "pushes and pulls (the paper's model)",
          false,
          describe_rigid,
          make_rigid,
          nullptr,
          check_rigid_start};
}

}  // namespace multilift::links

// The paper's link: a massless rod of length l_i that pushes and pulls, a bilateral
// constraint in every evaluation (docs/model.md §2).
#include "multilift/model/link.hpp"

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

}  // namespace

LinkKind rigid_kind() {
  return {"rigid", "pushes and pulls (the paper's model)", false, describe_rigid, make_rigid};
}

}  // namespace multilift::links

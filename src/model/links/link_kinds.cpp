// The link kind registry (model/link.hpp): one line per kind, rigid first. A kind is its
// file in this folder, which defines its entry.
#include <stdexcept>

#include "multilift/model/link.hpp"
#include "multilift/spec/archive.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {
namespace links {
LinkKind rigid_kind();
LinkKind cable_kind();
LinkKind elastic_kind();
}  // namespace links

const std::vector<LinkKind>& link_kinds() {
  static const std::vector<LinkKind> kinds = {links::rigid_kind(), links::cable_kind(),
                                              links::elastic_kind()};
  return kinds;
}

const LinkKind& link_kind(const std::string& type) {
  for (const LinkKind& k : link_kinds())
    if (type == k.type) return k;
  std::string names;
  for (const LinkKind& k : link_kinds()) names += (names.empty() ? "" : ", ") + std::string(k.type);
  throw std::invalid_argument("unknown link type '" + type + "' (expected " + names + ")");
}

std::vector<std::string> link_type_names() {
  std::vector<std::string> names;
  for (const LinkKind& k : link_kinds()) names.emplace_back(k.type);
  return names;
}

void check_span_within_length(double distance, double link_length) {
  if (distance > link_length * (1 + 1e-12))
    throw SpecError("distance",
                    "a cable cannot span more than its link_length = " + number_text(link_length) +
                        " m, found " + number_text(distance));
}

}  // namespace multilift

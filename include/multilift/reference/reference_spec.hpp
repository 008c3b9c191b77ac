#pragma once
// `reference:` in a scenario, the desired load trajectory y_d(t). One type per
// alternative of ReferenceSpec (typed_variant.hpp): its fields, its factory and an
// example for the tests that run over every type. The list of alternatives is the
// reference registry: a new reference is a type here and its Reference class.
#include <array>
#include <memory>
#include <variant>
#include <vector>

#include "multilift/reference/reference.hpp"
#include "multilift/spec/archive.hpp"

namespace multilift {

struct HoverSpec {
  static constexpr const char* type_name = "hover";
  static constexpr const char* type_doc = "y_d = point, at rest";
  Vec3 point = Vec3::Zero();  // defaults to payload.position
  static HoverSpec defaults(const SpecContext& c) { return {c.payload_position}; }
  static HoverSpec example() { return {Vec3(1, -2, 0.5)}; }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

struct PaperSpec {
  static constexpr const char* type_name = "paper";
  static constexpr const char* type_doc =
      "the paper's Section IV trajectory, y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) m";
  static PaperSpec example() { return {}; }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

struct SinusoidsSpec {
  static constexpr const char* type_name = "sinusoids";
  static constexpr const char* type_doc =
      "y_d = offset + velocity t + a sum of a sin(w t + phi) terms on each axis";
  Vec3 offset = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  std::array<std::vector<SinusoidTerm>, 3> terms;  // per axis x, y, z
  static SinusoidsSpec example() {
    return {Vec3(1, -2, 0.5), Vec3(0.1, 0.2, -0.3), {{{{0.3, 1.5, 0.2}}, {{0.5, 0.7, 2.0}}, {}}}};
  }
  void describe(Archive& a, const SpecContext& c);
  std::unique_ptr<Reference> make() const;
};

using ReferenceSpec = std::variant<HoverSpec, PaperSpec, SinusoidsSpec>;

std::unique_ptr<Reference> make_reference(const ReferenceSpec& spec);

}  // namespace multilift

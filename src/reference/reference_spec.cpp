#include "multilift/reference/reference_spec.hpp"

namespace multilift {

void HoverSpec::describe(Archive& a, const SpecContext&) {
  a.vector({.key = "point",
            .doc = "the hover point y_d",
            .unit = "m",
            .default_doc = "payload.position"},
           point);
}

std::unique_ptr<Reference> HoverSpec::make() const {
  return std::make_unique<HoverReference>(point);
}

void PaperSpec::describe(Archive&, const SpecContext&) {}

std::unique_ptr<Reference> PaperSpec::make() const {
  return paper_reference();
}

void SinusoidsSpec::describe(Archive& a, const SpecContext&) {
  a.vector({.key = "offset", .doc = "the constant part of y_d", .unit = "m"}, offset);
  a.vector({.key = "velocity", .doc = "the constant rate of y_d", .unit = "m/s"}, velocity);
  const char* const axes[] = {"x", "y", "z"};
  const char* const docs[] = {"the terms a sin(w t + phi) of y_d along e1",
                              "the terms a sin(w t + phi) of y_d along e2",
                              "the terms a sin(w t + phi) of y_d along e3"};
  for (std::size_t k = 0; k < 3; ++k) {
    SectionList list = section_list(terms[k], [](SinusoidTerm& t, Archive& s) {
      s.number({.key = "amplitude", .doc = "a", .unit = "m", .required = true}, t.amplitude);
      s.number({.key = "angular_frequency", .doc = "w, >= 0", .unit = "rad/s", .required = true},
               t.angular_frequency, Bound::non_negative);
      s.number({.key = "phase", .doc = "phi", .unit = "rad", .required = true}, t.phase);
    });
    list.entries = "(possibly empty) of terms {amplitude, angular_frequency, phase}";
    list.entry_doc = "a map {amplitude: M, angular_frequency: RAD_PER_S, phase: RAD}";
    a.sections({.key = axes[k], .doc = docs[k]}, list);
  }
}

std::unique_ptr<Reference> SinusoidsSpec::make() const {
  return std::make_unique<SinusoidReference>(offset, velocity, terms);
}

std::unique_ptr<Reference> make_reference(const ReferenceSpec& spec) {
  return std::visit([](const auto& s) { return s.make(); }, spec);
}

std::string reference_warning(const ReferenceSpec& spec) {
  const auto* w = std::get_if<WaypointsSpec>(&spec);
  return w ? w->warning() : std::string();
}

}  // namespace multilift

#include "multilift/reference/reference_spec.hpp"

#include "multilift/spec/format.hpp"

namespace multilift {

void AttitudeSpec::describe(Archive& a) {
  a.optional_section(
      {.key = "attitude",
       .doc = "a rigid-body load's desired attitude R_0d(t) = Rz(psi(t)) R (docs/model.md "
              "§16): {type: fixed, R} or {type: heading, yaw_rate, R}",
       .default_doc = "none: R_0d = I"},
      given, [&](Archive& s) {
        s.enumeration({.key = "type",
                       .doc = "fixed: R_0d = R; heading: R_0d(t) = Rz(yaw_rate t) R"},
                      type, {{"fixed", Type::fixed}, {"heading", Type::heading}},
                      "attitude type");
        s.matrix({.key = "R",
                  .doc = "the base attitude R, as 3 rows, a rotation within 1e-9",
                  .default_doc = "identity"},
                 R, rule::rotation());
        s.number({.key = "yaw_rate",
                  .doc = "type heading: the rate of psi, R_0d Omega_0d = yaw_rate e3",
                  .unit = "rad/s"},
                 yaw_rate);
        s.check([&] {
          if (type == Type::fixed && yaw_rate != 0.0)
            throw SpecError("yaw_rate", "applies to type: heading only (type fixed holds R); "
                                        "found yaw_rate: " +
                                            number_text(yaw_rate));
        });
      });
}

void HoverSpec::describe(Archive& a, const SpecContext&) {
  a.vector({.key = "point",
            .doc = "the hover point y_d",
            .unit = "m",
            .default_doc = "payload.position"},
           point);
  attitude.describe(a);
}

std::unique_ptr<Reference> HoverSpec::make() const {
  return std::make_unique<HoverReference>(point);
}

void PaperSpec::describe(Archive& a, const SpecContext&) { attitude.describe(a); }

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
  attitude.describe(a);
}

std::unique_ptr<Reference> SinusoidsSpec::make() const {
  return std::make_unique<SinusoidReference>(offset, velocity, terms);
}

std::unique_ptr<Reference> make_reference(const ReferenceSpec& spec) {
  std::unique_ptr<Reference> r = std::visit([](const auto& s) { return s.make(); }, spec);
  r->set_attitude(load_attitude(spec));
  return r;
}

LoadAttitude load_attitude(const ReferenceSpec& spec) {
  if (const auto* w = std::get_if<WaypointsSpec>(&spec)) return w->load_attitude();
  return std::visit([](const auto& s) { return s.attitude.make(); }, spec);
}

std::string attitude_key(const ReferenceSpec& spec) {
  const auto* w = std::get_if<WaypointsSpec>(&spec);
  if (w && !w->yaw.empty()) return "yaw";
  return std::visit([](const auto& s) { return s.attitude.given; }, spec) ? "attitude" : "";
}

std::string reference_warning(const ReferenceSpec& spec) {
  const auto* w = std::get_if<WaypointsSpec>(&spec);
  return w ? w->warning() : std::string();
}

}  // namespace multilift

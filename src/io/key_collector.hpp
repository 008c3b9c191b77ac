#pragma once
// The keys a describe() lists, with their documentation: for unknown-key messages
// (did you mean ...?), Python's key lists and the key reference.
#include <string>
#include <vector>

#include "multilift/spec/archive.hpp"

namespace multilift::detail {

enum class FieldKind {
  number,
  vector,
  unit_vector,
  direction,
  inertia,
  rotation,
  boolean,
  text,
  choice,
  per_vehicle,
  list,
  section,
  sections,
  typed_section
};

struct FieldInfo {
  std::string key, doc, unit;
  bool required = false;
  FieldKind kind = FieldKind::number;
};

class KeyCollector final : public Archive {
 public:
  std::vector<FieldInfo> fields;
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const FieldInfo& f : fields) k.push_back(f.key);
    return k;
  }

  void number(const Field& f, double&, Bound) override { add(f, FieldKind::number); }
  void vector(const Field& f, Vec3&) override { add(f, FieldKind::vector); }
  void unit_vector(const Field& f, Vec3&, const char*) override { add(f, FieldKind::unit_vector); }
  void direction(const Field& f, Vec3&, const char*) override { add(f, FieldKind::direction); }
  void inertia(const Field& f, Mat3&) override { add(f, FieldKind::inertia); }
  void rotation(const Field& f, Mat3&) override { add(f, FieldKind::rotation); }
  void boolean(const Field& f, bool&) override { add(f, FieldKind::boolean); }
  void text(const Field& f, std::string&) override { add(f, FieldKind::text); }
  void choice(const Field& f, std::string&, const std::vector<std::string>&, const char*) override {
    add(f, FieldKind::choice);
  }
  void numbers(const Field& f, std::vector<double>&) override { add(f, FieldKind::list); }
  void vectors(const Field& f, std::vector<Vec3>&) override { add(f, FieldKind::list); }
  void numbers_per_vehicle(const Field& f, std::vector<double>&, std::size_t,
                           const char*) override {
    add(f, FieldKind::per_vehicle);
  }
  void vectors_per_vehicle(const Field& f, std::vector<Vec3>&, std::size_t, const char*) override {
    add(f, FieldKind::per_vehicle);
  }
  void directions_per_vehicle(const Field& f, std::vector<Vec3>&, std::size_t,
                              const char*) override {
    add(f, FieldKind::per_vehicle);
  }
  void booleans_per_vehicle(const Field& f, std::vector<bool>&, std::size_t, const char*) override {
    add(f, FieldKind::per_vehicle);
  }
  void unit_vectors_per_vehicle(const Field& f, std::vector<Vec3>&, std::size_t,
                                const char*) override {
    add(f, FieldKind::per_vehicle);
  }
  void section(const Field& f, const Describe&) override { add(f, FieldKind::section); }
  void sections(const Field& f, const SectionList&) override { add(f, FieldKind::sections); }
  void typed_section(const Field& f, TypedSection&, const SpecContext&, const char*) override {
    add(f, FieldKind::typed_section);
  }

 private:
  void add(const Field& f, FieldKind kind) {
    fields.push_back({f.key, f.doc, f.unit, f.required, kind});
  }
};

// The keys of a describe function.
inline std::vector<std::string> keys_of(const Describe& d) {
  KeyCollector k;
  d(k);
  return k.keys();
}

}  // namespace multilift::detail

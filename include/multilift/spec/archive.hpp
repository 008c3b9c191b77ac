#pragma once
// The fields of a spec, listed once. Every spec (the scenario and its sections:
// integrator, log, payload, vehicles, reference, controller) has a describe() that
// names each field, with its documentation and its check, and hands it to an Archive.
// The archives live in io/: the YAML reader (messages with file:line:key), the JSON
// writer (the resolved scenario of summary.json), the JSON Schema and the key
// reference of `multilift schema`, and the key lists of Python's scenario objects.
// See docs/architecture.md.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "multilift/geometry/types.hpp"

namespace multilift {

// A value a spec rejects. key() is relative to the section whose describe() ran the
// check ("formation.2"; "" for the section itself); a reader prefixes the section's
// path. what() is "key: message" (just the message when the key is empty).
class SpecError : public std::invalid_argument {
 public:
  SpecError(std::string key, const std::string& message);
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string key_, message_;
};

// What a section's fields may depend on: the sections listed before it.
struct SpecContext {
  std::size_t vehicles = 0;  // n; 0 when unknown (the schema, the key reference)
  double step = 0.0;         // integrator.step [s]; 0 when unknown
  Vec3 payload_position = Vec3::Zero();
  // The physical parameters, for defaults that are the true values (the controller's
  // estimates); empty when unknown.
  double payload_mass = 0.0;
  std::vector<double> masses, link_lengths;
  std::vector<Mat3> inertias;
};

// One field: its key and what the documentation, the schema and messages say of it.
struct Field {
  const char* key;
  // What it is, as messages complete "missing required key 'mass' (...)": "the load
  // mass m_y".
  const char* doc;
  const char* unit = "";  // "kg", "m/s", "rad/s", ... or "" for none
  bool required = false;
  // The default in words when it is not simply the value of a default-constructed
  // spec ("payload.position"); null otherwise.
  const char* default_doc = nullptr;
};

enum class Bound { any, positive, non_negative };

class Archive;

// Directions, one per vehicle, from an instant on (a formation that changes in time).
struct TimedDirections {
  double time = 0.0;  // [s]
  std::vector<Vec3> directions;
};
using Describe = std::function<void(Archive&)>;

// A list whose entries are sections (vehicles, sinusoid terms).
struct SectionList {
  std::function<std::size_t()> size;
  std::function<void(std::size_t)> resize;
  std::function<void(std::size_t, Archive&)> entry;  // the fields of entry i
  Describe prototype;                                // the fields of a default entry
  std::size_t min_size = 0;
  const char* entries = "";    // "vehicles (entries starting with '-')": "expected a list of ..."
  const char* entry_doc = "";  // "a map describing one vehicle"
  const char* too_few = "";    // "needs at least one vehicle"
};

template <class T, class F>
SectionList section_list(std::vector<T>& v, F describe_entry) {
  return {[&v] { return v.size(); }, [&v](std::size_t n) { v.resize(n); },
          [&v, describe_entry](std::size_t i, Archive& a) { describe_entry(v[i], a); },
          [describe_entry](Archive& a) {
            T prototype{};
            describe_entry(prototype, a);
          }};
}

// The entries {time, directions} of Archive::timed_directions_per_vehicle.
SectionList timed_directions_list(std::vector<TimedDirections>& timed, std::size_t n,
                                  const char* symbol);

// A section whose keys depend on its `type` (reference, controller): one alternative
// per type, each with its own fields. Implemented for std::variant by TypedVariant
// (typed_variant.hpp).
class TypedSection {
 public:
  virtual ~TypedSection() = default;
  virtual std::vector<std::string> types() const = 0;
  virtual std::string doc_of(const std::string& type) const = 0;
  virtual std::string type() const = 0;
  // Replaces the value by the defaults of `type`, one of types().
  virtual void reset(const std::string& type, const SpecContext& c) = 0;
  // The fields of the current type, without `type` itself.
  virtual void describe(Archive& a, const SpecContext& c) = 0;
  // The fields of a default value of `type` (for key lists and the schema).
  virtual void describe_type(const std::string& type, Archive& a) const = 0;
};

class Archive;

// A seed: a whole number from 0 to 2^53 (a double holds every one exactly), read and
// written as a number. `f.key` is normally "seed".
void seed_field(Archive& a, const Field& f, std::uint64_t& seed);

class Archive {
 public:
  virtual ~Archive() = default;

  // A finite real number, restricted by `bound`.
  virtual void number(const Field& f, double& v, Bound bound = Bound::any) = 0;
  // [x, y, z]
  virtual void vector(const Field& f, Vec3& v) = 0;
  // A unit vector [x, y, z], accepted within 1e-9 and normalised; `symbol` names it in
  // messages ("|s_d| - 1 = ...").
  virtual void unit_vector(const Field& f, Vec3& v, const char* symbol) = 0;
  // A unit vector, or {theta: DEG, phi: DEG} for (cos θ sin φ, sin θ sin φ, cos φ).
  virtual void direction(const Field& f, Vec3& v, const char* symbol) = 0;
  // A symmetric positive-definite matrix: its diagonal or 3 rows of 3.
  virtual void inertia(const Field& f, Mat3& v) = 0;
  // A rotation matrix as 3 rows, orthonormal within 1e-9 with det > 0, then made exact.
  virtual void rotation(const Field& f, Mat3& v) = 0;
  virtual void boolean(const Field& f, bool& v) = 0;
  virtual void text(const Field& f, std::string& v) = 0;
  // One of `names`; `noun` ("method") names the kind in messages.
  virtual void choice(const Field& f, std::string& v, const std::vector<std::string>& names,
                      const char* noun) = 0;

  // Lists with one entry per vehicle, n of them; `entries` says what an entry is
  // ("thrusts f_i in N").
  // A list of any length of finite numbers, of [x, y, z] (waypoints, their times); the
  // length is the section's check() to judge.
  virtual void numbers(const Field& f, std::vector<double>& v) = 0;
  virtual void vectors(const Field& f, std::vector<Vec3>& v) = 0;
  virtual void numbers_per_vehicle(const Field& f, std::vector<double>& v, std::size_t n,
                                   const char* entries) = 0;
  virtual void vectors_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t n,
                                   const char* entries) = 0;
  virtual void directions_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t n,
                                      const char* symbol) = 0;
  // Directions per vehicle that may change in time: either one direction per vehicle
  // (into `v`, `timed` left empty), or a list of {time: T, directions: [...]} (into
  // `timed`). The default writes or describes `timed` as such a list when it is not
  // empty, else `v`; a reader decides by the form of the input.
  virtual void timed_directions_per_vehicle(const Field& f, std::vector<Vec3>& v,
                                            std::vector<TimedDirections>& timed, std::size_t n,
                                            const char* symbol);
  virtual void booleans_per_vehicle(const Field& f, std::vector<bool>& v, std::size_t n,
                                    const char* entries) = 0;
  // One unit vector for all vehicles, or a list of them, one per vehicle.
  virtual void unit_vectors_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t n,
                                        const char* symbol) = 0;

  // A nested map of fields.
  virtual void section(const Field& f, const Describe& fields) = 0;
  // A section that may be absent, for a feature that is then off: a reader sets
  // `present` from the input and reads (and checks) the fields only when it is there; a
  // writer writes it only when present. Archives that document keys treat it as any
  // section.
  virtual void optional_section(const Field& f, bool& present, const Describe& fields) {
    (void)present;
    section(f, fields);
  }
  virtual void sections(const Field& f, const SectionList& list) = 0;
  // `noun` ("controller type") names the type in messages.
  virtual void typed_section(const Field& f, TypedSection& s, const SpecContext& c,
                             const char* noun) = 0;

  // Sets defaults that depend on fields read before; only a reader runs it, before the
  // fields that follow.
  virtual void defaults(const std::function<void()>& set) { (void)set; }
  // Checks (and may normalise) values read so far, throwing SpecError; only a reader
  // runs it.
  virtual void check(const std::function<void()>& check) { (void)check; }

  // Helper: a choice among named enumerators.
  template <class E>
  void enumeration(const Field& f, E& v, const std::vector<std::pair<std::string, E>>& values,
                   const char* noun) {
    std::vector<std::string> names;
    std::string current;
    for (const auto& [name, e] : values) {
      names.push_back(name);
      if (e == v) current = name;
    }
    choice(f, current, names, noun);
    for (const auto& [name, e] : values)
      if (name == current) v = e;
  }
};

}  // namespace multilift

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
  // A message a reader completes with ", found <the value as the input wrote it>": the
  // text of a number as written ("1.50"), which the value read no longer knows.
  static SpecError found(std::string key, const std::string& message);
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }
  bool ends_in_value() const { return ends_in_value_; }

 private:
  std::string key_, message_;
  bool ends_in_value_ = false;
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
  // The value's form in words, for the message when it has another: "[low, high]". Null:
  // the archive says it from the kind. Sweep files, whose messages predate the
  // scenario reader's, give it for every list and section.
  const char* expected = nullptr;
};

enum class Bound { any, positive, non_negative };

// A number's bound and a check of it (of each entry of a list of numbers), throwing
// SpecError with an empty key; the reader locates the message at the value.
struct NumberRule {
  NumberRule(Bound b = Bound::any) : bound(b) {}  // NOLINT: a bound alone is a rule
  NumberRule(Bound b, std::function<void(double&)> c) : bound(b), check(std::move(c)) {}
  Bound bound;
  std::function<void(double&)> check;
};

// A text field: a name, or (`any`) any value at all, kept as its YAML flow text
// ("0.5", "[0, 0, 1]", "{theta: 90, phi: 80}"), with a check as NumberRule's.
struct TextRule {
  bool any = false;
  std::function<void(std::string&)> check{};
  // With `any`: the value is a number > 0 or this word (natural_frequency: auto), as the
  // schema and the key reference say; `check` judges it.
  const char* number_or = nullptr;
};

// What a vector field is beyond three finite numbers: the domain kinds (a unit vector, a
// direction), each made once below and attached to a field. A reader accepts the extra
// form and runs `check` on what it read; the schema and the key reference describe the
// form from `type` and `angles`; writers ignore it.
struct VectorRule {
  const char* kind = "vector";      // for Python's Scenario.fields(): "unit vector", "direction"
  std::string type = "[x, y, z]";   // the key reference's type of one value
  std::string entry = "[x, y, z]";  // one entry of a list, as the key reference says it
  // Completes "expected a list of 3 numbers ..."; empty: "[x, y, z] in <unit>".
  std::string expected;
  // The entries of a list of them in messages ("unit vectors q [x, y, z]"); empty: the
  // list's own `Count::entries`.
  std::string entries;
  // One value alone, for "expected a unit vector [x, y, z] for all vehicles, ...".
  std::string one = "[x, y, z]";
  // Also {theta: DEG, phi: DEG}, (cos θ sin φ, sin θ sin φ, cos φ) as in the paper's
  // Section IV; such a value is a unit vector by construction and is not checked.
  bool angles = false;
  // Throws SpecError with an empty key when the value is not one; may normalise it.
  std::function<void(Vec3&)> check;
};

// A 3x3 matrix field: 3 rows of 3 numbers, or with `diagonal` also its diagonal alone.
struct MatrixRule {
  const char* kind = "matrix";  // "inertia", "rotation"
  std::string type = "3 rows of 3";
  bool diagonal = false;
  std::function<void(Mat3&)> check;  // as VectorRule::check
};

// The domain kinds, written once (spec/archive.cpp).
namespace rule {
// The physical range of masses and inertias (docs/hardening.md, "Physical range"): far
// beyond any vehicle or load, yet such that g·m, m·l·|ω|², J⁻¹ and their products stay
// finite and normal. A value outside it (a subnormal inertia, a mass of 1e308) made the
// first step fail as "not finite" instead of the file naming the key.
// (The messages and the key reference write them out: change them there too.)
constexpr double min_mass = 1e-9, max_mass = 1e9;          // kg
constexpr double min_inertia = 1e-15, max_inertia = 1e15;  // kg m², each eigenvalue
constexpr double min_length = 1e-9, max_length = 1e9;      // m: lengths, |positions|
constexpr double max_gravity = 1e6;                        // m/s², |g|
constexpr double max_gain = 1e15;                          // a controller gain
constexpr double min_epsilon = 1e-6, max_epsilon = 1e6;    // epsilon of (30)
// A mass in kg within [min_mass, max_mass].
NumberRule mass();
// A controller gain, > 0 and at most max_gain: a gain of 1e300 made F_d overflow at t = 0,
// and the run failed without naming the key.
NumberRule gain();
// epsilon of (30), within [min_epsilon, max_epsilon]: k_R / epsilon^2 stays finite.
NumberRule epsilon();
// A length in m within [min_length, max_length] (a link's).
NumberRule length();
// A place in m, |v| at most max_length (a position, an attachment point).
VectorRule place();
// g in m/s², |g| at most max_gravity (0 and upward allowed).
NumberRule gravity();
// A unit vector [x, y, z], accepted within 1e-9 and normalised; `symbol` names it in
// messages ("|s_d| - 1 = ...").
VectorRule unit_vector(const char* symbol);
// A unit vector, or {theta: DEG, phi: DEG}.
VectorRule direction(const char* symbol);
// A symmetric positive-definite matrix (in kg m²): its diagonal or 3 rows of 3, its
// eigenvalues within [min_inertia, max_inertia].
MatrixRule inertia();
// A rotation matrix as 3 rows, orthonormal within 1e-9 with det > 0, then made exact.
MatrixRule rotation();
}  // namespace rule

// How many entries a list has: any number (the section's check judges the length), or
// one per vehicle, n of them.
struct Count {
  bool per_vehicle = false;
  std::size_t n = 0;
  // What an entry is, for messages ("thrusts f_i in N"); empty: the rule's `entries`.
  std::string entries{};
  // One value alone also stands for every vehicle.
  bool or_one = false;
  std::size_t exactly = 0;   // a fixed length, when not 0 (a pair [low, high])
  std::size_t at_least = 0;  // a least length
  // An empty list stands for the key's absence (the resolved scenario writes it so): the
  // schema then takes [] as well.
  bool empty_is_absent = false;
};
inline Count per_vehicle(std::size_t n, std::string entries = "") {
  return {.per_vehicle = true, .n = n, .entries = std::move(entries)};
}
inline Count one_or_per_vehicle(std::size_t n) {
  return {.per_vehicle = true, .n = n, .entries = {}, .or_one = true};
}

class Archive;
using Describe = std::function<void(Archive&)>;

// Directions, one per vehicle, from an instant on (a formation that changes in time).
struct TimedDirections {
  double time = 0.0;  // [s]
  std::vector<Vec3> directions;
};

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

// A map whose keys the input chooses (the key paths of a sweep): each entry is a field
// of its own key.
struct Entries {
  std::function<std::vector<std::string>()> keys{};  // the entries there are, for writers
  // Describes the entry `key`, whose key is at `line` of the input (0 when unknown), as
  // one field of that key in `a`.
  std::function<void(const std::string& key, int line, Archive& a)> entry{};
  // A check of a key, throwing SpecError with an empty key; located at the key.
  std::function<void(const std::string& key)> check_key{};
  const char* key_name = "<key>";  // a key in the key reference: "<key path>"
};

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

class Archive {
 public:
  virtual ~Archive() = default;

  // A finite real number, restricted by `rule`.
  virtual void number(const Field& f, double& v, const NumberRule& rule = {}) = 0;
  virtual void boolean(const Field& f, bool& v) = 0;
  virtual void text(const Field& f, std::string& v, const TextRule& rule = {}) = 0;
  // One of `names`; `noun` ("method") names the kind in messages.
  virtual void choice(const Field& f, std::string& v, const std::vector<std::string>& names,
                      const char* noun) = 0;
  // [x, y, z], or what `rule` makes of it.
  virtual void vector(const Field& f, Vec3& v, const VectorRule& rule = {}) = 0;
  // 3 rows of 3 numbers, or what `rule` makes of them.
  virtual void matrix(const Field& f, Mat3& v, const MatrixRule& rule) = 0;
  // Lists of finite numbers, of vectors (each under `rule`), of flags.
  virtual void numbers(const Field& f, std::vector<double>& v, const Count& count = {},
                       const NumberRule& rule = {}) = 0;
  virtual void vectors(const Field& f, std::vector<Vec3>& v, const Count& count = {},
                       const VectorRule& rule = {}) = 0;
  virtual void booleans(const Field& f, std::vector<bool>& v, const Count& count) = 0;
  virtual void texts(const Field& f, std::vector<std::string>& v, const Count& count = {},
                     const TextRule& rule = {}) = 0;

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
  // A section holding exactly one of its fields (the alternatives of a setting).
  virtual void one_of(const Field& f, const Describe& fields) = 0;
  virtual void sections(const Field& f, const SectionList& list) = 0;
  virtual void entries(const Field& f, const Entries& e) = 0;
  // A field given either as `plain` describes it (one field, of key f.key), or as a list
  // of sections `list` (a value that changes in time): `listed` says which. A reader
  // takes the list when the input's first entry is a map with the key `marker`; the
  // default writes or describes the form `listed` names.
  virtual void plain_or_sections(const Field& f, const Describe& plain, const SectionList& list,
                                 const char* marker, bool& listed) {
    (void)marker;
    if (listed)
      sections(f, list);
    else
      plain(*this);
  }
  // A field given either as a list (`list` describes it, one field of key f.key), or as
  // a map holding one of the fields `map` describes: a reader takes the form of the
  // input and sets `listed`; the default writes or describes the form `listed` names.
  virtual void list_or_one_of(const Field& f, const Describe& list, const Describe& map,
                              bool& listed) {
    if (listed)
      list(*this);
    else
      one_of(f, map);
  }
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

// An archive that hands every kind of field to one method, leaf(), and every section to
// section(): for archives that treat most kinds alike (key lists, lookups). Override
// what is handled otherwise.
class ForwardingArchive : public Archive {
 public:
  void number(const Field& f, double&, const NumberRule&) override { leaf(f, "number"); }
  void boolean(const Field& f, bool&) override { leaf(f, "boolean"); }
  void text(const Field& f, std::string&, const TextRule&) override { leaf(f, "text"); }
  void choice(const Field& f, std::string&, const std::vector<std::string>&, const char*) override {
    leaf(f, "choice");
  }
  void vector(const Field& f, Vec3&, const VectorRule& rule) override { leaf(f, rule.kind); }
  void matrix(const Field& f, Mat3&, const MatrixRule& rule) override { leaf(f, rule.kind); }
  void numbers(const Field& f, std::vector<double>&, const Count& c, const NumberRule&) override {
    list(f, c);
  }
  void vectors(const Field& f, std::vector<Vec3>&, const Count& c, const VectorRule&) override {
    list(f, c);
  }
  void booleans(const Field& f, std::vector<bool>&, const Count& c) override { list(f, c); }
  void texts(const Field& f, std::vector<std::string>&, const Count& c, const TextRule&) override {
    list(f, c);
  }
  void section(const Field& f, const Describe&) override { leaf(f, "section"); }
  void one_of(const Field& f, const Describe&) override { leaf(f, "section"); }
  void entries(const Field& f, const Entries&) override { leaf(f, "map"); }
  void sections(const Field& f, const SectionList&) override { leaf(f, "list of sections"); }
  void typed_section(const Field& f, TypedSection&, const SpecContext&, const char*) override {
    leaf(f, "typed section");
  }

 protected:
  // `kind` as Python's Scenario.fields() names it: "number", "unit vector", "section", ...
  virtual void leaf(const Field& f, const char* kind) = 0;

 private:
  void list(const Field& f, const Count& c) { leaf(f, c.per_vehicle ? "per vehicle" : "list"); }
};

// The entries {time, directions} of timed_directions.
SectionList timed_directions_list(std::vector<TimedDirections>& timed, std::size_t n,
                                  const char* symbol);

// Directions per vehicle that may change in time: either one direction per vehicle
// (into `v`, `timed` left empty), or a list of {time: T, directions: [...]} (into
// `timed`, and its first formation into `v`).
void timed_directions(Archive& a, const Field& f, std::vector<Vec3>& v,
                      std::vector<TimedDirections>& timed, std::size_t n, const char* symbol);

// A seed: a whole number from 0 to 2^53 (a double holds every one exactly), read and
// written as a number. `f.key` is normally "seed".
void seed_field(Archive& a, const Field& f, std::uint64_t& seed);

}  // namespace multilift

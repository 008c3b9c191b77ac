#include "yaml_archive.hpp"

#include <algorithm>
#include <cmath>

#include "key_collector.hpp"

namespace multilift::detail {
namespace {

std::string what_of(const Field& f) {
  std::string w = f.doc;
  if (*f.unit) w += std::string(" in ") + f.unit;
  return w;
}

std::string xyz(const Field& f) {
  return *f.unit ? std::string("[x, y, z] in ") + f.unit : std::string("[x, y, z]");
}

// The node a key relative to `map` names, or its deepest existing ancestor. A key of a
// map whose keys are key paths (a sweep's grid) is taken whole.
YAML::Node node_at(const YAML::Node& map, const std::string& key) {
  YAML::Node cur = map;
  std::size_t start = 0;
  while (!key.empty() && start != std::string::npos) {
    if (cur.IsMap() && key.find('.', start) != std::string::npos) {
      const YAML::Node whole = Reader::get(cur, key.substr(start));
      if (whole.IsDefined()) {
        cur.reset(whole);
        break;
      }
    }
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    // Made, not assigned: yaml-cpp throws when a node is assigned an absent key's node
    // (a check naming a key the input left out, as `times` of waypoints given a speed).
    auto child = [&]() -> YAML::Node {
      if (cur.IsSequence() && !part.empty() &&
          part.find_first_not_of("0123456789") == std::string::npos) {
        const std::size_t k = std::stoul(part);
        if (k < 1 || k > cur.size()) return YAML::Node(YAML::NodeType::Undefined);
        return cur[k - 1];
      }
      if (cur.IsMap()) return Reader::get(cur, part);
      return YAML::Node(YAML::NodeType::Undefined);
    };
    const YAML::Node next = child();
    if (!next.IsDefined()) break;
    cur.reset(next);
    start = dot == std::string::npos ? dot : dot + 1;
  }
  return cur;
}

// The text of a value as the input wrote it.
std::string written(const YAML::Node& n) {
  return n.IsScalar() ? n.Scalar() : flow_text(n);
}

}  // namespace

YamlArchive::YamlArchive(const Reader& r, YAML::Node map, std::string path)
    : r_(r), map_(std::move(map)), path_(std::move(path)) {}

YAML::Node YamlArchive::value(const Field& f) const {
  YAML::Node n = Reader::get(map_, f.key);
  if (!n.IsDefined() && f.required) r_.require(map_, path_, f.key, what_of(f));
  return n;
}

void YamlArchive::fail(const YAML::Node& n, const std::string& key, const SpecError& e) const {
  r_.fail(n, key, e.ends_in_value() ? e.message() + ", found " + written(n) : e.message());
}

void YamlArchive::wrong_form(const YAML::Node& n, const std::string& key, const Field& f,
                             const std::string& message) const {
  if (r_.sweep() && f.expected) r_.fail(n, key, std::string("expected ") + f.expected);
  r_.fail(n, key, message + ", found " + describe(n));
}

double YamlArchive::read_number(const YAML::Node& n, const std::string& key, const Field& f,
                                const NumberRule& rule) const {
  double v = 0.0;
  switch (rule.bound) {
    case Bound::any:
      v = r_.number(n, key);
      break;
    case Bound::positive:
      v = r_.positive(n, key, f.unit);
      break;
    case Bound::non_negative:
      v = r_.non_negative(n, key, f.unit);
      break;
  }
  apply(rule.check, n, key, v);
  return v;
}

void YamlArchive::number(const Field& f, double& v, const NumberRule& rule) {
  guard([&] {
    if (const YAML::Node n = value(f); n.IsDefined()) v = read_number(n, key(f), f, rule);
  });
}

void YamlArchive::boolean(const Field& f, bool& v) {
  guard([&] {
    if (const YAML::Node n = value(f); n.IsDefined()) v = r_.boolean(n, key(f));
  });
}

void YamlArchive::text(const Field& f, std::string& v, const TextRule& rule) {
  guard([&] {
    const YAML::Node n = value(f);
    if (!n.IsDefined()) return;
    std::string t = rule.any ? flow_text(n) : r_.text(n, key(f));
    apply(rule.check, n, key(f), t);
    v = std::move(t);
  });
}

void YamlArchive::choice(const Field& f, std::string& v, const std::vector<std::string>& names,
                         const char* noun) {
  guard([&] {
    if (const YAML::Node n = value(f); n.IsDefined()) v = r_.choice(n, key(f), names, noun);
  });
}

Vec3 YamlArchive::read_vector(const YAML::Node& n, const std::string& key, const Field& f,
                              const VectorRule& rule) const {
  if (rule.angles) {
    if (n.IsMap()) return r_.angles(n, key);
    if (!n.IsSequence())
      r_.fail(n, key,
              "expected " + rule.one + " or a map {theta: DEG, phi: DEG}, found " + describe(n));
  }
  Vec3 v = r_.vec3(n, key, rule.expected.empty() ? xyz(f) : rule.expected);
  apply(rule.check, n, key, v);
  return v;
}

void YamlArchive::vector(const Field& f, Vec3& v, const VectorRule& rule) {
  guard([&] {
    if (const YAML::Node n = value(f); n.IsDefined()) v = read_vector(n, key(f), f, rule);
  });
}

void YamlArchive::matrix(const Field& f, Mat3& v, const MatrixRule& rule) {
  guard([&] { read_matrix(f, v, rule); });
}

void YamlArchive::read_matrix(const Field& f, Mat3& v, const MatrixRule& rule) const {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  const std::string k = key(f);
  Mat3 M;
  if (!rule.diagonal) {
    M = r_.rows3x3(n, k);
  } else if (n.IsSequence() && n.size() == 3 && !n[0].IsSequence()) {
    M = Vec3(r_.number(n[0], entry_path(k, 0)), r_.number(n[1], entry_path(k, 1)),
             r_.number(n[2], entry_path(k, 2)))
            .asDiagonal();
  } else if (n.IsSequence() && n.size() == 3) {
    M = r_.rows3x3(n, k);
  } else {
    r_.fail(n, k,
            "expected 3 numbers (the diagonal" + (*f.unit ? ", in " + std::string(f.unit) : "") +
                ") or 3 rows of 3 numbers, found " + describe(n));
  }
  apply(rule.check, n, k, M);
  v = M;
}

void YamlArchive::check_count(const YAML::Node& n, const std::string& key, const Count& count,
                              const std::string& entries) const {
  if (r_.sweep() && !n.IsSequence()) r_.fail(n, key, "expected a list of " + entries);
  if (n.IsSequence() && n.size() < count.at_least)
    r_.fail(n, key,
            "expected at least " + std::to_string(count.at_least) + " " + entries + ", found " +
                describe(n));
  if (count.exactly)
    r_.check_list(n, key, count.exactly,
                  "a list of " + std::to_string(count.exactly) + " " + entries);
  else if (count.per_vehicle)
    r_.check_per_vehicle(n, key, count.n, count.entries.empty() ? entries : count.entries);
  else
    r_.check_sequence(n, key, entries);
}

void YamlArchive::numbers(const Field& f, std::vector<double>& v, const Count& count,
                          const NumberRule& rule) {
  guard([&] { read_numbers(f, v, count, rule); });
}

void YamlArchive::read_numbers(const Field& f, std::vector<double>& v, const Count& count,
                               const NumberRule& rule) const {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  const std::string k = key(f);
  if (f.expected && r_.sweep() &&
      (!n.IsSequence() || (count.exactly && n.size() != count.exactly) ||
       n.size() < count.at_least))
    wrong_form(n, k, f, "");
  check_count(n, k, count, "numbers");
  std::vector<double> read;
  for (std::size_t i = 0; i < n.size(); ++i)
    read.push_back(read_number(n[i], r_.entry_key(k, i), f, rule));
  v = std::move(read);
}

void YamlArchive::texts(const Field& f, std::vector<std::string>& v, const Count& count,
                        const TextRule& rule) {
  guard([&] { read_texts(f, v, count, rule); });
}

void YamlArchive::read_texts(const Field& f, std::vector<std::string>& v, const Count& count,
                             const TextRule& rule) const {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  const std::string k = key(f);
  // In a sweep file a list that is too short is no list of another form: [] was told
  // "expected a list of values", as if it were not a list.
  if (f.expected && r_.sweep()) {
    if (!n.IsSequence()) wrong_form(n, k, f, "");
    if (n.size() < count.at_least)
      r_.fail(n, k,
              "expected " + std::string(f.expected) + ", at least " +
                  std::to_string(count.at_least) + " of them, found " +
                  (n.size() == 0 ? std::string("an empty list") : describe(n)));
  }
  check_count(n, k, count, rule.any ? "values" : "names");
  // Each entry checked with those before it in `v` (a name listed twice); `v` is the
  // file's whole list or, after a rejection, empty.
  v.clear();
  try {
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string ek = r_.entry_key(k, i);
      std::string t = rule.any ? flow_text(n[i]) : r_.text(n[i], ek);
      apply(rule.check, n[i], ek, t);
      v.push_back(std::move(t));
    }
  } catch (const ScenarioError&) {
    v.clear();
    throw;
  }
}

void YamlArchive::vectors(const Field& f, std::vector<Vec3>& v, const Count& count,
                          const VectorRule& rule) {
  guard([&] { read_vectors(f, v, count, rule); });
}

void YamlArchive::read_vectors(const Field& f, std::vector<Vec3>& v, const Count& count,
                               const VectorRule& rule) const {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  const std::string k = key(f);
  if (count.or_one) {
    if (!n.IsSequence())
      r_.fail(n, k,
              "expected " + rule.one + " for all vehicles, or a list of them, one per vehicle, " +
                  "found " + describe(n));
    if (n.size() > 0 && !n[0].IsSequence()) {
      v.assign(count.n, read_vector(n, k, f, rule));
      return;
    }
  }
  check_count(n, k, count, rule.entries.empty() ? rule.entry : rule.entries);
  std::vector<Vec3> read;
  for (std::size_t i = 0; i < n.size(); ++i)
    read.push_back(read_vector(n[i], entry_path(k, i), f, rule));
  v = std::move(read);
}

void YamlArchive::booleans(const Field& f, std::vector<bool>& v, const Count& count) {
  guard([&] {
    const YAML::Node n = value(f);
    if (!n.IsDefined()) return;
    check_count(n, key(f), count, "true or false");
    std::vector<bool> read(n.size(), false);
    for (std::size_t i = 0; i < n.size(); ++i) read[i] = r_.boolean(n[i], entry_path(key(f), i));
    v = std::move(read);
  });
}

// Absent: the fields keep their defaults, and the section's checks still run.
void YamlArchive::absent(const std::string& k, const Describe& fields) const {
  YamlArchive empty(r_, YAML::Node(YAML::NodeType::Map), k);
  fields(empty);
}

void YamlArchive::section(const Field& f, const Describe& fields) {
  guard([&] {
    YAML::Node n = value(f);
    const std::string k = key(f);
    if (!n.IsDefined()) return absent(k, fields);
    if (!n.IsMap())
      wrong_form(n, k, f, "expected a map (keys: " + join_names(keys_of(fields)) + ")");
    r_.check_map(n, k, keys_of(fields), "a map");
    YamlArchive sub(r_, n, k);
    fields(sub);
  });
}

void YamlArchive::one_of(const Field& f, const Describe& fields) {
  guard([&] {
    YAML::Node n = value(f);
    const std::string k = key(f);
    if (!n.IsDefined()) return absent(k, fields);
    const std::vector<std::string> keys = keys_of(fields);
    if (!n.IsMap() || n.size() != 1 || !n.begin()->first.IsScalar() ||
        !contains(keys, n.begin()->first.Scalar()))
      wrong_form(n, k, f, "expected a map with one of the keys " + join_names(keys));
    YamlArchive sub(r_, n, k);
    fields(sub);
  });
}

void YamlArchive::entries(const Field& f, const Entries& e) {
  guard([&] {
    const YAML::Node n = value(f);
    if (!n.IsDefined()) return;
    const std::string k = key(f);
    if (!n.IsMap()) wrong_form(n, k, f, "expected a map");
    for (const auto& kv : n)
      guard([&] {
        const std::string name = kv.first.Scalar();
        if (e.check_key) try {
            e.check_key(name);
          } catch (const SpecError& error) {
            r_.fail(kv.first, child_path(k, name), error.message());
          }
        YamlArchive sub(r_, n, k);
        e.entry(name, kv.first.Mark().line >= 0 ? kv.first.Mark().line + 1 : 0, sub);
      });
  });
}

void YamlArchive::list_or_one_of(const Field& f, const Describe& list, const Describe& map,
                                 bool& listed) {
  guard([&] {
    const YAML::Node n = value(f);
    if (!n.IsDefined()) return;
    if (!n.IsSequence() && !n.IsMap()) wrong_form(n, key(f), f, "expected a list or a map");
    listed = n.IsSequence();
    if (listed)
      list(*this);
    else
      one_of(f, map);
  });
}

void YamlArchive::optional_section(const Field& f, bool& present, const Describe& fields) {
  present = value(f).IsDefined();
  if (present) section(f, fields);
}

// The list when its first entry is a map with `marker` ({theta, phi} maps have no `time`).
void YamlArchive::plain_or_sections(const Field& f, const Describe& plain, const SectionList& list,
                                    const char* marker, bool& listed) {
  guard([&] {
    const YAML::Node node = value(f);
    if (!node.IsDefined()) return;
    listed = node.IsSequence() && node.size() > 0 && node[0].IsMap() &&
             Reader::get(node[0], marker).IsDefined();
    if (listed)
      sections(f, list);
    else
      plain(*this);
  });
}

void YamlArchive::sections(const Field& f, const SectionList& list) {
  guard([&] {
    const YAML::Node n = value(f);
    if (!n.IsDefined()) return;
    const std::string k = key(f);
    if (!n.IsSequence())
      r_.fail(n, k, "expected a list " + std::string(list.entries) + ", found " + describe(n));
    if (n.size() < list.min_size) r_.fail(n, k, list.too_few);
    const std::vector<std::string> keys = keys_of(list.prototype);
    list.resize(n.size());
    // Each entry on its own: a rejected one leaves the others to be read.
    for (std::size_t i = 0; i < n.size(); ++i)
      guard([&] {
        const std::string ek = entry_path(k, i);
        r_.check_map(n[i], ek, keys, list.entry_doc);
        YamlArchive sub(r_, n[i], ek);
        list.entry(i, sub);
      });
  });
}

void YamlArchive::typed_section(const Field& f, TypedSection& s, const SpecContext& c,
                                const char* noun) {
  guard([&] { read_typed_section(f, s, c, noun); });
}

void YamlArchive::read_typed_section(const Field& f, TypedSection& s, const SpecContext& c,
                                     const char* noun) {
  const YAML::Node n = value(f);
  const std::string k = key(f);
  const std::vector<std::string> types = s.types();
  if (!n.IsDefined()) {
    s.reset(types.front(), c);
    YamlArchive empty(r_, YAML::Node(YAML::NodeType::Map), k);
    s.describe(empty, c);
    return;
  }
  if (!n.IsMap())
    r_.fail(n, k,
            "expected a map with a 'type' key (" + join_names(types) + "), found " + describe(n));
  std::string type = types.front();
  const YAML::Node t = f.required ? r_.require(n, k, "type", "one of: " + join_names(types))
                                  : Reader::get(n, "type");
  // Without its type, no key of the section can be judged: the section is skipped.
  if (t.IsDefined()) type = r_.choice(t, child_path(k, "type"), types, noun);
  std::vector<TypeKeys> keys;
  for (const std::string& name : types) {
    KeyCollector collector;
    s.describe_type(name, collector);
    std::vector<std::string> names{"type"};
    for (const std::string& key_name : collector.keys()) names.push_back(key_name);
    keys.push_back({name, names});
  }
  r_.check_typed_map(n, k, f.key, type, keys);
  s.reset(type, c);
  YamlArchive sub(r_, n, k);
  s.describe(sub, c);
}

void YamlArchive::defaults(const std::function<void()>& set) {
  set();
}

// A check relates keys; after a rejection one of them may hold its default instead of
// the file's value, and the check would report what the file does not say: checks run
// only on a file whose keys were all accepted so far.
void YamlArchive::check(const std::function<void()>& check) {
  if (r_.rejected()) return;
  guard([&] {
    try {
      check();
    } catch (const SpecError& e) {
      const std::string k = e.key().empty() ? path_ : child_path(path_, e.key());
      fail(node_at(map_, e.key()), k, e);
    }
  });
}

}  // namespace multilift::detail

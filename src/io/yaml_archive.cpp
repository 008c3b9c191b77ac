#include "yaml_archive.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "key_collector.hpp"
#include "multilift/geometry/so3.hpp"

namespace multilift::detail {
namespace {

constexpr double symmetry_tolerance = 1e-12;

std::string what_of(const Field& f) {
  std::string w = f.doc;
  if (*f.unit) w += std::string(" in ") + f.unit;
  return w;
}

std::string xyz(const Field& f) {
  return *f.unit ? std::string("[x, y, z] in ") + f.unit : std::string("[x, y, z]");
}

// The node a key relative to `map` names, or its deepest existing ancestor.
YAML::Node node_at(const YAML::Node& map, const std::string& key) {
  YAML::Node cur = map;
  std::size_t start = 0;
  while (!key.empty() && start != std::string::npos) {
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

Mat3 read_inertia(const Reader& r, const YAML::Node& n, const std::string& key) {
  Mat3 J;
  if (n.IsSequence() && n.size() == 3 && !n[0].IsSequence()) {
    J = Vec3(r.number(n[0], entry_path(key, 0)), r.number(n[1], entry_path(key, 1)),
             r.number(n[2], entry_path(key, 2)))
            .asDiagonal();
  } else if (n.IsSequence() && n.size() == 3) {
    J = r.rows3x3(n, key);
  } else {
    r.fail(
        n, key,
        "expected 3 numbers (the diagonal, in kg m²) or 3 rows of 3 numbers, found " + describe(n));
  }
  const double scale = J.cwiseAbs().maxCoeff();
  const double asym = (J - J.transpose()).cwiseAbs().maxCoeff();
  if (asym > symmetry_tolerance * scale) {
    int ri = 0, ci = 0;
    (J - J.transpose()).cwiseAbs().maxCoeff(&ri, &ci);
    r.fail(n, key,
           "must be symmetric, but entry (" + std::to_string(ri + 1) + "," +
               std::to_string(ci + 1) + ") = " + num(J(ri, ci)) + " differs from (" +
               std::to_string(ci + 1) + "," + std::to_string(ri + 1) + ") = " + num(J(ci, ri)));
  }
  J = 0.5 * (J + J.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(J, Eigen::EigenvaluesOnly);
  const double lambda_min = eig.eigenvalues()(0);
  if (!(lambda_min > 0.0))
    r.fail(n, key,
           "must be positive-definite, but its smallest eigenvalue is " + num(lambda_min) +
               " kg m² (eigenvalues " + vec_text(eig.eigenvalues()) + ")");
  return J;
}

Mat3 read_rotation(const Reader& r, const YAML::Node& n, const std::string& key) {
  const Mat3 R = r.rows3x3(n, key);
  const double orth = orthogonality_error(R);
  if (!(orth <= unit_tolerance))
    r.fail(
        n, key,
        "must be a rotation matrix, but its rows are not orthonormal: ||RᵀR - I|| = " + sci(orth));
  if (!(R.determinant() > 0.0))
    r.fail(n, key,
           "must be a rotation matrix, but det R = " + num(R.determinant()) +
               " (a reflection, not a rotation)");
  return reorthonormalize(R);
}

}  // namespace

YamlArchive::YamlArchive(const Reader& r, YAML::Node map, std::string path)
    : r_(r), map_(std::move(map)), path_(std::move(path)) {}

YAML::Node YamlArchive::value(const Field& f) const {
  YAML::Node n = Reader::get(map_, f.key);
  if (!n.IsDefined() && f.required) r_.require(map_, path_, f.key, what_of(f));
  return n;
}

void YamlArchive::number(const Field& f, double& v, Bound bound) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  switch (bound) {
    case Bound::any:
      v = r_.number(n, key(f));
      break;
    case Bound::positive:
      v = r_.positive(n, key(f), f.unit);
      break;
    case Bound::non_negative:
      v = r_.non_negative(n, key(f), f.unit);
      break;
  }
}

void YamlArchive::vector(const Field& f, Vec3& v) {
  if (const YAML::Node n = value(f); n.IsDefined()) v = r_.vec3(n, key(f), xyz(f));
}

void YamlArchive::unit_vector(const Field& f, Vec3& v, const char* symbol) {
  if (const YAML::Node n = value(f); n.IsDefined())
    v = r_.unit_vec3(n, key(f), symbol, "(a unit vector)");
}

void YamlArchive::direction(const Field& f, Vec3& v, const char* symbol) {
  if (const YAML::Node n = value(f); n.IsDefined())
    v = r_.direction(n, key(f), symbol, "(a unit vector)");
}

void YamlArchive::inertia(const Field& f, Mat3& v) {
  if (const YAML::Node n = value(f); n.IsDefined()) v = read_inertia(r_, n, key(f));
}

void YamlArchive::rotation(const Field& f, Mat3& v) {
  if (const YAML::Node n = value(f); n.IsDefined()) v = read_rotation(r_, n, key(f));
}

void YamlArchive::boolean(const Field& f, bool& v) {
  if (const YAML::Node n = value(f); n.IsDefined()) v = r_.boolean(n, key(f));
}

void YamlArchive::text(const Field& f, std::string& v) {
  if (const YAML::Node n = value(f); n.IsDefined()) v = r_.text(n, key(f));
}

void YamlArchive::choice(const Field& f, std::string& v, const std::vector<std::string>& names,
                         const char* noun) {
  if (const YAML::Node n = value(f); n.IsDefined()) v = r_.choice(n, key(f), names, noun);
}

void YamlArchive::numbers(const Field& f, std::vector<double>& v) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  r_.check_sequence(n, key(f), "numbers");
  v.clear();
  for (std::size_t i = 0; i < n.size(); ++i) v.push_back(r_.number(n[i], entry_path(key(f), i)));
}

void YamlArchive::vectors(const Field& f, std::vector<Vec3>& v) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  r_.check_sequence(n, key(f), "[x, y, z]");
  v.assign(n.size(), Vec3::Zero());
  for (std::size_t i = 0; i < n.size(); ++i) v[i] = r_.vec3(n[i], entry_path(key(f), i), xyz(f));
}

void YamlArchive::numbers_per_vehicle(const Field& f, std::vector<double>& v, std::size_t count,
                                      const char* entries) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  r_.check_per_vehicle(n, key(f), count, entries);
  v.clear();
  for (std::size_t i = 0; i < count; ++i) v.push_back(r_.number(n[i], entry_path(key(f), i)));
}

void YamlArchive::vectors_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t count,
                                      const char* entries) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  r_.check_per_vehicle(n, key(f), count, entries);
  v.assign(count, Vec3::Zero());
  for (std::size_t i = 0; i < count; ++i) v[i] = r_.vec3(n[i], entry_path(key(f), i), xyz(f));
}

void YamlArchive::directions_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t count,
                                         const char* symbol) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  r_.check_per_vehicle(
      n, key(f), count,
      "unit vectors " + std::string(symbol) + " or {theta: DEG, phi: DEG} (see link_direction)");
  v.clear();
  for (std::size_t i = 0; i < count; ++i)
    v.push_back(r_.direction(n[i], entry_path(key(f), i), symbol, "(a unit vector)"));
}

void YamlArchive::booleans_per_vehicle(const Field& f, std::vector<bool>& v, std::size_t count,
                                       const char* entries) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  r_.check_per_vehicle(n, key(f), count, entries);
  v.assign(count, false);
  for (std::size_t i = 0; i < count; ++i) v[i] = r_.boolean(n[i], entry_path(key(f), i));
}

void YamlArchive::unit_vectors_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t count,
                                           const char* symbol) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  const std::string k = key(f);
  const std::string what = "(a unit vector)";
  if (!n.IsSequence())
    r_.fail(n, k,
            "expected a unit vector [x, y, z] for all vehicles, or a list of them, one per "
            "vehicle, found " +
                describe(n));
  if (n.size() > 0 && !n[0].IsSequence()) {
    v.assign(count, r_.unit_vec3(n, k, symbol, what));
    return;
  }
  r_.check_per_vehicle(n, k, count, "unit vectors " + std::string(symbol) + " [x, y, z]");
  v.clear();
  for (std::size_t i = 0; i < count; ++i)
    v.push_back(r_.unit_vec3(n[i], entry_path(k, i), symbol, what));
}

void YamlArchive::section(const Field& f, const Describe& fields) {
  YAML::Node n = value(f);
  const std::string k = key(f);
  if (!n.IsDefined()) {
    // Absent: the fields keep their defaults, and the section's checks still run.
    YamlArchive empty(r_, YAML::Node(YAML::NodeType::Map), k);
    fields(empty);
    return;
  }
  r_.check_map(n, k, keys_of(fields), "a map");
  YamlArchive sub(r_, n, k);
  fields(sub);
}

void YamlArchive::optional_section(const Field& f, bool& present, const Describe& fields) {
  present = value(f).IsDefined();
  if (present) section(f, fields);
}

// A list whose first entry is a map with `time` is a formation in time; else the
// directions themselves ({theta, phi} maps have no `time`).
void YamlArchive::timed_directions_per_vehicle(const Field& f, std::vector<Vec3>& v,
                                               std::vector<TimedDirections>& timed, std::size_t n,
                                               const char* symbol) {
  const YAML::Node node = value(f);
  if (!node.IsDefined()) return;
  const bool in_time = node.IsSequence() && node.size() > 0 && node[0].IsMap() &&
                       Reader::get(node[0], "time").IsDefined();
  if (!in_time) {
    timed.clear();
    directions_per_vehicle(f, v, n, symbol);
    return;
  }
  sections(f, timed_directions_list(timed, n, symbol));
  if (!timed.empty()) v = timed.front().directions;
}

void YamlArchive::sections(const Field& f, const SectionList& list) {
  const YAML::Node n = value(f);
  if (!n.IsDefined()) return;
  const std::string k = key(f);
  if (!n.IsSequence())
    r_.fail(n, k, "expected a list " + std::string(list.entries) + ", found " + describe(n));
  if (n.size() < list.min_size) r_.fail(n, k, list.too_few);
  const std::vector<std::string> keys = keys_of(list.prototype);
  list.resize(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string ek = entry_path(k, i);
    r_.check_map(n[i], ek, keys, list.entry_doc);
    YamlArchive sub(r_, n[i], ek);
    list.entry(i, sub);
  }
}

void YamlArchive::typed_section(const Field& f, TypedSection& s, const SpecContext& c,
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

void YamlArchive::check(const std::function<void()>& check) {
  try {
    check();
  } catch (const SpecError& e) {
    const std::string k = e.key().empty() ? path_ : child_path(path_, e.key());
    r_.fail(node_at(map_, e.key()), k, e.message());
  }
}

}  // namespace multilift::detail

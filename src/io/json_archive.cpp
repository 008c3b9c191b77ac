#include "json_archive.hpp"

namespace multilift::detail {

ordered_json json_of(const Vec3& v) {
  return ordered_json::array({v.x(), v.y(), v.z()});
}

ordered_json json_rows(const Mat3& M) {
  ordered_json a = ordered_json::array();
  for (int r = 0; r < 3; ++r) a.push_back(ordered_json::array({M(r, 0), M(r, 1), M(r, 2)}));
  return a;
}

namespace {

ordered_json json_list(const std::vector<Vec3>& vs) {
  ordered_json a = ordered_json::array();
  for (const Vec3& v : vs) a.push_back(json_of(v));
  return a;
}

}  // namespace

void JsonArchive::vectors(const Field& f, std::vector<Vec3>& v, const Count&, const VectorRule&) {
  out_[f.key] = json_list(v);
}

void JsonArchive::booleans(const Field& f, std::vector<bool>& v, const Count& count) {
  // One flag per vehicle, also when a spec built in code left the list empty.
  const std::size_t n = count.per_vehicle ? count.n : v.size();
  ordered_json a = ordered_json::array();
  for (std::size_t i = 0; i < n; ++i) a.push_back(i < v.size() && v[i]);
  out_[f.key] = a;
}

// Any value, kept as YAML flow text, as JSON (a YAML flow value that is not JSON, as a
// string).
static ordered_json json_value(const std::string& flow) {
  const ordered_json j = ordered_json::parse(flow, nullptr, false);
  return j.is_discarded() ? ordered_json(flow) : j;
}

void JsonArchive::text(const Field& f, std::string& v, const TextRule& rule) {
  out_[f.key] = rule.any ? json_value(v) : ordered_json(v);
}

void JsonArchive::texts(const Field& f, std::vector<std::string>& v, const Count&,
                        const TextRule& rule) {
  ordered_json a = ordered_json::array();
  for (const std::string& t : v) a.push_back(rule.any ? json_value(t) : ordered_json(t));
  out_[f.key] = a;
}

void JsonArchive::entries(const Field& f, const Entries& e) {
  ordered_json j = ordered_json::object();
  JsonArchive sub(j);
  for (const std::string& k : e.keys()) e.entry(k, 0, sub);
  out_[f.key] = j;
}

void JsonArchive::section(const Field& f, const Describe& fields) {
  ordered_json j = ordered_json::object();
  JsonArchive sub(j);
  fields(sub);
  out_[f.key] = j;
}

void JsonArchive::sections(const Field& f, const SectionList& list) {
  ordered_json a = ordered_json::array();
  for (std::size_t i = 0; i < list.size(); ++i) {
    ordered_json j = ordered_json::object();
    JsonArchive sub(j);
    list.entry(i, sub);
    a.push_back(j);
  }
  out_[f.key] = a;
}

void JsonArchive::typed_section(const Field& f, TypedSection& s, const SpecContext& c,
                                const char*) {
  ordered_json j = ordered_json::object();
  j["type"] = s.type();
  JsonArchive sub(j);
  s.describe(sub, c);
  out_[f.key] = j;
}

}  // namespace multilift::detail

// The JSON Schema (draft 2020-12) and the key reference of the scenario format, both
// derived from Scenario::describe(): `multilift schema`, docs/scenarios.md.
#include "multilift/io/scenario_schema.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_archive.hpp"
#include "key_collector.hpp"
#include "multilift/control/controllers.hpp"
#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/log_schema.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/spec/format.hpp"
#include "multilift/version.hpp"
#include "readable_json.hpp"

namespace multilift {
namespace {

using detail::json_of;
using detail::json_rows;
using detail::ordered_json;

std::string description(const Field& f) {
  std::string d = f.doc;
  if (*f.unit) d += std::string(" [") + f.unit + "]";
  if (f.default_doc) d += std::string("; default: ") + f.default_doc;
  return d;
}

ordered_json number_schema() {
  return {{"type", "number"}};
}

ordered_json vec3_schema() {
  return {{"type", "array"}, {"items", number_schema()}, {"minItems", 3}, {"maxItems", 3}};
}

ordered_json mat3_schema() {
  return {{"type", "array"}, {"items", vec3_schema()}, {"minItems", 3}, {"maxItems", 3}};
}

ordered_json angles_schema() {
  return {{"type", "object"},
          {"properties",
           {{"theta", {{"type", "number"}, {"description", "azimuth θ [deg]"}}},
            {"phi", {{"type", "number"}, {"description", "angle φ from e3 [deg]"}}}}},
          {"required", {"theta", "phi"}},
          {"additionalProperties", false}};
}

ordered_json vector_schema(const VectorRule& rule) {
  if (rule.angles) return {{"oneOf", {vec3_schema(), angles_schema()}}};
  return vec3_schema();
}

ordered_json list_of(const ordered_json& item, std::size_t min_items = 1) {
  return {{"type", "array"}, {"items", item}, {"minItems", min_items}};
}

class SchemaArchive final : public Archive {
 public:
  explicit SchemaArchive(ordered_json& object) : object_(object) {
    object_["type"] = "object";
    object_["properties"] = ordered_json::object();
  }
  void finish() {
    if (!required_.empty()) object_["required"] = required_;
    object_["additionalProperties"] = false;
  }

  void number(const Field& f, double& v, const NumberRule& rule) override {
    put(f, bounded(rule), v);
  }
  void boolean(const Field& f, bool& v) override { put(f, {{"type", "boolean"}}, v); }
  void text(const Field& f, std::string& v, const TextRule& rule) override {
    if (rule.number_or)
      return put(f,
                 {{"oneOf", {bounded(Bound::positive), {{"const", rule.number_or}}}}},
                 nullptr);
    if (rule.any) return put(f, ordered_json::object(), nullptr);
    put(f, {{"type", "string"}, {"minLength", 1}}, v.empty() ? ordered_json() : ordered_json(v));
  }
  void texts(const Field& f, std::vector<std::string>&, const Count&,
             const TextRule& rule) override {
    put(f, list_of(rule.any ? ordered_json::object() : ordered_json{{"type", "string"}}), nullptr);
  }
  void one_of(const Field& f, const Describe& fields) override {
    put(f, one_of_schema(fields), nullptr);
  }
  void entries(const Field& f, const Entries& e) override {
    ordered_json one;
    SchemaArchive sub(one);
    e.entry(e.key_name, 0, sub);
    put(f, {{"type", "object"}, {"additionalProperties", one["properties"][e.key_name]}}, nullptr);
  }
  void list_or_one_of(const Field& f, const Describe& list, const Describe& map, bool&) override {
    put(f, {{"oneOf", {schema_of(f, list), one_of_schema(map)}}}, nullptr);
  }
  void choice(const Field& f, std::string& v, const std::vector<std::string>& names,
              const char*) override {
    put(f, {{"enum", names}}, v);
  }
  void vector(const Field& f, Vec3& v, const VectorRule& rule) override {
    put(f, vector_schema(rule), json_of(v));
  }
  void matrix(const Field& f, Mat3& v, const MatrixRule& rule) override {
    put(f, rule.diagonal ? ordered_json{{"oneOf", {vec3_schema(), mat3_schema()}}} : mat3_schema(),
        json_rows(v));
  }
  void numbers(const Field& f, std::vector<double>&, const Count& count,
               const NumberRule& rule) override {
    ordered_json list = list_of(bounded(rule), count.empty_is_absent ? 0 : 1);
    if (count.exactly) list["minItems"] = list["maxItems"] = count.exactly;
    put(f, list, nullptr);
  }
  void vectors(const Field& f, std::vector<Vec3>&, const Count& count,
               const VectorRule& rule) override {
    const ordered_json list = list_of(vector_schema(rule), count.empty_is_absent ? 0 : 1);
    put(f, count.or_one ? ordered_json{{"oneOf", {vector_schema(rule), list}}} : list, nullptr);
  }
  void booleans(const Field& f, std::vector<bool>&, const Count&) override {
    put(f, list_of({{"type", "boolean"}}), nullptr);
  }
  void plain_or_sections(const Field& f, const Describe& plain, const SectionList& list,
                         const char*, bool&) override {
    const ordered_json plain_schema = schema_of(f, plain);
    ordered_json item;
    SchemaArchive sub(item);
    list.prototype(sub);
    sub.finish();
    put(f, {{"oneOf", {plain_schema, list_of(item)}}}, nullptr);
  }
  void section(const Field& f, const Describe& fields) override {
    ordered_json s;
    SchemaArchive sub(s);
    fields(sub);
    sub.finish();
    put(f, s, nullptr);
  }
  void sections(const Field& f, const SectionList& list) override {
    ordered_json item;
    SchemaArchive sub(item);
    list.prototype(sub);
    sub.finish();
    put(f, list_of(item, list.min_size), nullptr);
  }
  void typed_section(const Field& f, TypedSection& s, const SpecContext&, const char*) override {
    const std::vector<std::string> types = s.types();
    ordered_json t = {{"type", "object"},
                      {"properties", {{"type", {{"enum", types}}}}},
                      {"allOf", ordered_json::array()}};
    if (f.required) t["required"] = {"type"};
    for (std::size_t k = 0; k < types.size(); ++k) {
      ordered_json alternative;
      SchemaArchive sub(alternative);
      s.describe_type(types[k], sub);
      sub.finish();
      alternative["properties"]["type"] = {{"const", types[k]},
                                           {"description", s.doc_of(types[k])}};
      ordered_json when = {{"properties", {{"type", {{"const", types[k]}}}}}};
      // Without a `type` the section is of the first type, so only the first matches
      // an absent key.
      if (k > 0 || f.required) when["required"] = {"type"};
      t["allOf"].push_back({{"if", when}, {"then", alternative}});
    }
    put(f, t, nullptr);
  }

 private:
  static ordered_json bounded(const NumberRule& rule) {
    ordered_json s = number_schema();
    if (rule.bound == Bound::positive) s["exclusiveMinimum"] = 0;
    if (rule.bound == Bound::non_negative) s["minimum"] = 0;
    return s;
  }
  // The schema of the one field `describe` lists, of key f.key, without its description.
  static ordered_json schema_of(const Field& f, const Describe& describe) {
    ordered_json one;
    SchemaArchive sub(one);
    describe(sub);
    ordered_json s = one["properties"][f.key];
    s.erase("description");
    return s;
  }
  // A map with exactly one of the keys `fields` lists.
  static ordered_json one_of_schema(const Describe& fields) {
    ordered_json s;
    SchemaArchive sub(s);
    fields(sub);
    sub.finish();
    s.erase("required");
    s["minProperties"] = 1;
    s["maxProperties"] = 1;
    return s;
  }
  void put(const Field& f, ordered_json s, const ordered_json& value) {
    s["description"] = description(f);
    if (f.required) {
      required_.push_back(f.key);
    } else if (!f.default_doc && !value.is_null()) {
      s["default"] = value;
    }
    object_["properties"][f.key] = s;
  }

  ordered_json& object_;
  std::vector<std::string> required_;
};

// One table row per key, sections first listed as a row, then their keys.
// Text for a Markdown table cell: '|' escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

const auto short_number = number_text;
const auto short_vector = vector_text;

std::string short_rows(const Mat3& M) {
  std::string s = "[";
  for (int r = 0; r < 3; ++r) s += (r ? ", " : "") + short_vector(M.row(r).transpose());
  return s + "]";
}

class MarkdownArchive final : public Archive {
 public:
  // With `units`, each key with a unit is also entered there (scenario_key_unit).
  MarkdownArchive(std::ostringstream& out, std::string path,
                  std::map<std::string, std::string>* units = nullptr)
      : out_(out), path_(std::move(path)), units_(units) {}

  void number(const Field& f, double& v, const NumberRule& rule) override {
    row(f,
        rule.bound == Bound::positive       ? "number > 0"
        : rule.bound == Bound::non_negative ? "number >= 0"
                                            : "number",
        value(v));
  }
  void boolean(const Field& f, bool& v) override { row(f, "true or false", v ? "true" : "false"); }
  void text(const Field& f, std::string& v, const TextRule& rule) override {
    if (rule.number_or) return row(f, std::string("number > 0, or ") + rule.number_or, v);
    row(f, rule.any ? "any value" : "text", rule.any ? "" : v);
  }
  void texts(const Field& f, std::vector<std::string>&, const Count&,
             const TextRule& rule) override {
    row(f, rule.any ? "a list of values" : "a list of names", "");
  }
  void one_of(const Field& f, const Describe& fields) override {
    row(f, "one of the keys below", "");
    MarkdownArchive sub(out_, key(f), units_);
    fields(sub);
  }
  void entries(const Field& f, const Entries& e) override {
    row(f, "map", "");
    MarkdownArchive sub(out_, key(f), units_);
    e.entry(e.key_name, 0, sub);
  }
  void list_or_one_of(const Field& f, const Describe& list, const Describe& map, bool&) override {
    std::ostringstream one;
    MarkdownArchive as_list(one, "");
    list(as_list);
    std::string keys;
    for (const std::string& k : detail::keys_of(map)) keys += (keys.empty() ? "" : ", ") + k;
    row(f, as_list.last_type_ + ", or a map with one of " + keys, "");
    MarkdownArchive sub(out_, key(f), units_);
    map(sub);
  }
  void choice(const Field& f, std::string& v, const std::vector<std::string>& names,
              const char*) override {
    std::string options;
    for (const std::string& n : names) options += (options.empty() ? "" : " | ") + n;
    row(f, options, v);
  }
  void vector(const Field& f, Vec3& v, const VectorRule& rule) override {
    row(f, rule.type, short_vector(v));
  }
  void matrix(const Field& f, Mat3& v, const MatrixRule& rule) override {
    row(f, rule.type, short_rows(v));
  }
  void numbers(const Field& f, std::vector<double>&, const Count& count,
               const NumberRule&) override {
    row(f,
        count.exactly ? std::string(f.expected ? f.expected : "numbers")
                      : list_type("number", count),
        "");
  }
  void vectors(const Field& f, std::vector<Vec3>&, const Count& count,
               const VectorRule& rule) override {
    row(f, count.or_one ? rule.type + ", or one per vehicle" : list_type(rule.entry, count), "");
  }
  void booleans(const Field& f, std::vector<bool>&, const Count& count) override {
    row(f, list_type("true/false", count), "");
  }
  void plain_or_sections(const Field& f, const Describe& plain, const SectionList& list,
                         const char*, bool&) override {
    std::ostringstream one;
    MarkdownArchive as_plain(one, "");
    plain(as_plain);
    std::string keys;
    for (const std::string& k : detail::keys_of(list.prototype))
      keys += (keys.empty() ? "" : ", ") + k;
    row(f, as_plain.last_type_ + ", or a list of {" + keys + "}", "");
  }
  void section(const Field& f, const Describe& fields) override {
    row(f, "section", "");
    MarkdownArchive sub(out_, key(f), units_);
    fields(sub);
  }
  void sections(const Field& f, const SectionList& list) override {
    row(f, "list of sections", "");
    MarkdownArchive sub(out_, key(f) + ".<i>", units_);
    list.prototype(sub);
  }
  void typed_section(const Field& f, TypedSection& s, const SpecContext&, const char*) override {
    row(f, "section with a type", "");
    for (const std::string& type : s.types()) {
      out_ << "| `" << key(f) << ".type: " << type << "` | | | " << cell(s.doc_of(type)) << " |\n";
      MarkdownArchive sub(out_, key(f), units_);
      s.describe_type(type, sub);
    }
  }

 private:
  static std::string value(double v) { return short_number(v); }
  // "one number per vehicle", "a list of [x, y, z]"
  static std::string list_type(const std::string& entry, const Count& count) {
    if (count.per_vehicle) return "one " + entry + " per vehicle";
    return "a list of " + entry + (entry == "number" ? "s" : "");
  }
  std::string key(const Field& f) const { return path_.empty() ? f.key : path_ + "." + f.key; }
  void row(const Field& f, const std::string& type, const std::string& def) {
    last_type_ = type;
    std::string d = f.required ? "required" : f.default_doc ? f.default_doc : def;
    std::string unit = *f.unit ? std::string(" [") + f.unit + "]" : std::string();
    if (units_ && *f.unit) (*units_)[key(f)] = f.unit;
    out_ << "| `" << key(f) << "` | " << cell(type + unit) << " | " << cell(d) << " | "
         << cell(f.doc) << " |\n";
  }
  std::ostringstream& out_;
  std::string path_;
  std::string last_type_;  // of the last row, for a field given in one of two forms
  std::map<std::string, std::string>* units_;
};

}  // namespace

std::string file_schema(const Describe& describe, const std::string& id, const std::string& title,
                        const std::string& description,
                        const std::vector<std::string>& also_required) {
  ordered_json root;
  SchemaArchive archive(root);
  describe(archive);
  archive.finish();
  for (const std::string& k : also_required) {
    if (!root.contains("required")) root["required"] = ordered_json::array();
    root["required"].push_back(k);
  }
  ordered_json j;
  j["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  j["$id"] = id;
  j["title"] = title;
  j["description"] = description;
  for (const auto& [k, v] : root.items()) j[k] = v;
  return detail::readable(j);
}

std::string keys_markdown(const Describe& describe) {
  std::ostringstream out;
  out << "| key | type [unit] | default | meaning |\n|---|---|---|---|\n";
  MarkdownArchive archive(out, "");
  describe(archive);
  return out.str();
}

std::string scenario_schema() {
  Scenario s;
  return file_schema([&s](Archive& a) { s.describe(a); },
                     std::string("https://multilift.invalid/schema/scenario-") + version + ".json",
                     "multilift scenario",
                     "A multilift scenario file (YAML): every number of one run. Generated by "
                     "`multilift schema` from the scenario's field list.");
}

std::string scenario_keys_markdown() {
  Scenario s;
  return keys_markdown([&s](Archive& a) { s.describe(a); });
}

std::string scenario_key_unit(const std::string& path) {
  static const std::map<std::string, std::string> units = [] {
    std::map<std::string, std::string> u;
    std::ostringstream out;
    MarkdownArchive archive(out, "", &u);
    Scenario s;
    s.describe(archive);
    return u;
  }();
  // vehicles.3.mass and vehicles.*.mass are the table's vehicles.<i>.mass.
  std::string key;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = std::min(path.find('.', start), path.size());
    std::string part = path.substr(start, dot - start);
    if (part == "*" || (!part.empty() && std::all_of(part.begin(), part.end(),
                                                     [](char c) { return c >= '0' && c <= '9'; })))
      part = "<i>";
    key += (key.empty() ? "" : ".") + part;
    start = dot + 1;
  }
  auto it = units.find(key);
  // environment.wind.mean.1, an element of a vector key, has the vector's unit.
  constexpr std::string_view element = ".<i>";
  if (it == units.end() && key.ends_with(element))
    it = units.find(key.substr(0, key.size() - element.size()));
  return it == units.end() ? std::string() : it->second;
}

}  // namespace multilift

namespace multilift {
namespace {

std::string column_pattern(const Channel& c, bool per_vehicle) {
  const std::string stem = c.column + (per_vehicle ? "<i>" : "");
  if (c.rows == 1 && c.cols == 1) return stem;
  if (c.cols == 1) return stem + (c.rows == 3 ? "_x..z" : "_1.." + std::to_string(c.rows));
  return stem + "_11..33";
}

void channel_rows(std::ostringstream& out, const std::vector<ChannelGroup>& groups,
                  const std::string& note) {
  for (const ChannelGroup& g : groups)
    for (const Channel& c : g.channels) {
      out << "| `" << column_pattern(c, g.per_vehicle) << "` | `" << c.name << "` | " << c.unit
          << " | " << cell(c.doc) << note << " |\n";
    }
}

}  // namespace

std::string log_columns_markdown() {
  std::ostringstream out;
  out << "| columns | Python | unit | meaning |\n|---|---|---|---|\n";
  channel_rows(out, LogSchema::core_groups(), "");
  channel_rows(out, LogSchema::payload_groups(), " (`payload.type: rigid-body`)");
  channel_rows(out, LogSchema::rotor_groups({0}), " (vehicles with `rotors`)");
  for (const LinkKind& k : link_kinds())
    channel_rows(out, LogSchema::link_groups(k, {0}),
                 " (vehicles with `link: {type: " + std::string(k.type) + "}`)");
  channel_rows(out, controller_channel_groups(), " (geometric controllers)");
  for (const DisturbanceType& t : disturbance_types())
    if (t.channel_groups)
      channel_rows(out, t.channel_groups(), std::string(" (") + t.logged_with + ")");
  return out.str();
}

}  // namespace multilift

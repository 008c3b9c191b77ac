#include "readable_json.hpp"

namespace multilift::detail {
namespace {

using nlohmann::ordered_json;

bool holds_objects(const ordered_json& j) {
  if (j.is_object()) return true;
  if (!j.is_array()) return false;
  for (const auto& e : j)
    if (holds_objects(e)) return true;
  return false;
}

void dump_readable(const ordered_json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      if (!first) out += ",\n";
      first = false;
      out.append(pad).append(ordered_json(key).dump()).append(": ");
      dump_readable(value, indent + 2, out);
    }
    out.append("\n").append(static_cast<std::size_t>(indent), ' ').append("}");
  } else if (j.is_array() && !j.empty()) {
    const bool multiline = holds_objects(j);
    out += multiline ? "[\n" : "[";
    bool first = true;
    for (const auto& e : j) {
      if (!first) out += multiline ? ",\n" : ", ";
      first = false;
      if (multiline) out += pad;
      dump_readable(e, indent + 2, out);
    }
    if (multiline) out.append("\n").append(static_cast<std::size_t>(indent), ' ');
    out += "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

std::string readable(const ordered_json& j) {
  std::string out;
  dump_readable(j, 0, out);
  return out + "\n";
}

}  // namespace multilift::detail

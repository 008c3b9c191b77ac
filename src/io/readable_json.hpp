#pragma once
// JSON as people read it: like dump(2), but vectors and matrices stay on one line
// ("[1.0, 0.0, 0.0]"), so a resolved scenario reads like the YAML it came from.
#include <nlohmann/json.hpp>
#include <string>

namespace multilift::detail {

std::string readable(const nlohmann::ordered_json& j);

}  // namespace multilift::detail

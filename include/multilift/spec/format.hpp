#pragma once
// Numbers as messages and references print them.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "multilift/geometry/types.hpp"

namespace multilift {

// 6 significant digits: "0.00333333", "1e+10"; "nan" for any NaN (printf's "-nan" says
// nothing a user can act on).
inline std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// One digit of mantissa, for deviations: "2.4e-04".
inline std::string sci_text(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", v);
  return buf;
}

// The shortest text that reads back as exactly v ("0.1", "3", "1e-10").
inline std::string shortest(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// "[x, y, z]" with number_text.
inline std::string vector_text(const Vec3& v) {
  return "[" + number_text(v.x()) + ", " + number_text(v.y()) + ", " + number_text(v.z()) + "]";
}

}  // namespace multilift

#pragma once
// Numbers as messages and references print them.
#include <charconv>
#include <cstdio>
#include <string>

#include "multilift/geometry/types.hpp"

namespace multilift {

// 6 significant digits: "0.00333333", "1e+10".
inline std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// One digit of mantissa, for deviations: "2.4e-04".
inline std::string sci_text(double v) {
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
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g, %.6g]", v.x(), v.y(), v.z());
  return buf;
}

}  // namespace multilift

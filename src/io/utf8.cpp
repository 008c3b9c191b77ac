// UTF-8 checks and escapes for what users wrote, before it reaches a terminal or JSON.
#include "utf8.hpp"

#include "multilift/io/terminal_text.hpp"

#include <cstdio>

namespace multilift::detail {

std::size_t invalid_utf8(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the range of the second byte
    if (c < 0x80)
      len = 1;
    else if (c >= 0xC2 && c <= 0xDF)
      len = 2;
    else if (c == 0xE0)
      len = 3, lo = 0xA0;
    else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF)
      len = 3;
    else if (c == 0xED)
      len = 3, hi = 0x9F;  // no UTF-16 surrogates
    else if (c == 0xF0)
      len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3)
      len = 4;
    else if (c == 0xF4)
      len = 4, hi = 0x8F;  // nothing above U+10FFFF
    else
      return i;
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      const unsigned b = p[i + k];
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return i;
    }
    i += len;
  }
  return std::string_view::npos;
}

std::size_t unprintable_yaml(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned c = p[i];
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) return i;
    const unsigned next = i + 1 < s.size() ? p[i + 1] : 0u;
    const unsigned third = i + 2 < s.size() ? p[i + 2] : 0u;
    if (c == 0xC2 && next >= 0x80 && next <= 0x9F && next != 0x85) return i;
    if (c == 0xEF && next == 0xBF && (third == 0xBE || third == 0xBF)) return i;
  }
  return std::string_view::npos;
}

std::string printable(std::string_view s, bool keep_line_breaks) {
  std::string out;
  out.reserve(s.size());
  const auto hex = [&out](unsigned c, const char* form) {
    char buf[12];
    std::snprintf(buf, sizeof buf, form, c);
    out += buf;
  };
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t bad = invalid_utf8(s.substr(i));
    const std::size_t good = bad == std::string_view::npos ? s.size() - i : bad;
    for (std::size_t k = 0; k < good; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      const auto next = k + 1 < good ? static_cast<unsigned char>(s[i + k + 1]) : 0u;
      if (keep_line_breaks && c == '\n') {
        out += static_cast<char>(c);
      } else if (c < 0x20 || c == 0x7F) {
        hex(c, "\\x%02X");
      } else if (c == 0xC2 && next >= 0x80 && next <= 0x9F) {
        hex(next, "\\u%04X");  // a C1 control (CSI is U+009B)
        ++k;
      } else {
        out += static_cast<char>(c);
      }
    }
    i += good;
    if (i < s.size()) {
      hex(static_cast<unsigned char>(s[i]), "\\x%02X");
      ++i;
    }
  }
  return out;
}

}  // namespace multilift::detail

namespace multilift {

std::string terminal_text(std::string_view s) {
  return detail::printable(s, true);
}

}  // namespace multilift

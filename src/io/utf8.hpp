#pragma once
// Text that users wrote (files, --set, keys), checked before it is parsed, stored in
// JSON or echoed to a terminal.
#include <string>
#include <string_view>

namespace multilift::detail {

// The offset of the first byte of `s` that is not part of well-formed UTF-8 (RFC 3629:
// no overlong forms, no surrogates, nothing above U+10FFFF), or npos.
std::size_t invalid_utf8(std::string_view s);
// The offset of the first character of well-formed UTF-8 `s` that YAML 1.2 does not allow
// in a stream (§5.1, c-printable: no C0 control but tab, line feed and carriage return, no
// DEL, no C1 control but NEL, no U+FFFE or U+FFFF), or npos. yaml-cpp misreads some of
// them (a NUL followed by '_' came out as the lone byte 0xA0), so they never reach it.
std::size_t unprintable_yaml(std::string_view s);
// `s` with every byte of an ill-formed sequence and every control character (C0, DEL and
// C1, so no escape sequence reaches a terminal) written as \xHH or \uHHHH, for
// messages; `keep_line_breaks` keeps line feeds (a message's own layout).
std::string printable(std::string_view s, bool keep_line_breaks = false);

}  // namespace multilift::detail

#pragma once
// Text that users wrote (files, --set, keys), checked before it is parsed, stored in
// JSON or echoed to a terminal.
#include <string>
#include <string_view>

namespace multilift::detail {

// The offset of the first byte of `s` that is not part of well-formed UTF-8 (RFC 3629:
// no overlong forms, no surrogates, nothing above U+10FFFF), or npos.
std::size_t invalid_utf8(std::string_view s);
// `s` with every byte of an ill-formed sequence and every control character (C0, DEL and
// C1, so no escape sequence reaches a terminal) written as \xHH or \uHHHH, for
// messages; `keep_line_breaks` keeps line feeds (a message's own layout).
std::string printable(std::string_view s, bool keep_line_breaks = false);

}  // namespace multilift::detail

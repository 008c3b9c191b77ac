#pragma once
// Messages for a terminal: what users named (files, keys, values, sweep names) can hold
// control characters that a terminal would run as escape sequences (docs/hardening.md).
#include <string>
#include <string_view>

namespace multilift {

// `s` with every control character (C0 but line feed, DEL, C1) and every byte of an
// ill-formed UTF-8 sequence written as \xHH or \uHHHH.
std::string terminal_text(std::string_view s);

}  // namespace multilift

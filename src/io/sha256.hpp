#pragma once
// SHA-256 (FIPS 180-4) of a file's bytes, as lower-case hex: the fingerprint a sweep's
// journal keeps of each file its cases read (docs/sweeps.md, "Resuming").
#include <cstddef>
#include <string>

namespace multilift::detail {

std::string sha256_hex(const std::string& bytes);
// Of a regular file of at most `limit` bytes; "" when it is not one, cannot be read or
// is larger (never blocks on a FIFO, never reads a device without end).
std::string sha256_file(const std::string& path, std::size_t limit);

}  // namespace multilift::detail

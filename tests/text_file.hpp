#pragma once
// The bytes of a file the tests read back: an output of a run, a shipped scenario.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace multilift::testing {

// Throws if the file cannot be opened, so a missing output fails its test loudly instead
// of being compared as "".
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace multilift::testing

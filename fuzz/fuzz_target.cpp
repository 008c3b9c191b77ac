// A libFuzzer target: the harness function MULTILIFT_FUZZ_CHECK (fuzz/CMakeLists.txt
// builds one target per function of harness.hpp, which says what each holds).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bad = multilift::fuzz::MULTILIFT_FUZZ_CHECK(
      std::string_view(reinterpret_cast<const char*>(data), size));
  if (!bad.empty()) {
    std::fprintf(stderr, "finding: %s\n", bad.c_str());
    std::abort();
  }
  return 0;
}

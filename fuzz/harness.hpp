#pragma once
// What the fuzz targets check, one function per target, shared with the regression test
// that replays every input a fuzzer ever found (tests/test_fuzz_regressions.cpp,
// docs/hardening.md). Each returns "" when the input got one of its documented answers
// (a scenario that builds and steps, or a ScenarioError naming the file, with printable
// text) and otherwise says what went wrong; the fuzz targets abort on it.
#include <string>
#include <string_view>

namespace multilift::fuzz {

// The text as a scenario file.
std::string scenario_text(std::string_view data);
// Each line of the text as a --set assignment on a shipped scenario (the first byte
// picks which one).
std::string set_assignments(std::string_view data);
// The text as a sweep file in sweeps/ (its base resolved from there).
std::string sweep_text(std::string_view data);

// The folder holding scenarios/ and sweeps/ (the source tree, or MULTILIFT_SOURCE_DIR
// from the environment when the binary has been moved).
std::string source_dir();

}  // namespace multilift::fuzz

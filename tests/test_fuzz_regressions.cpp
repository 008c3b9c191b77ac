// Every input a fuzz target ever found (tests/data/fuzz/<target>/) and every seed of the
// fuzz corpora, through the same checks the fuzz targets make (fuzz/harness.hpp), in
// every build: a finding stays fixed. docs/hardening.md says how a finding is added.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "harness.hpp"
#include "text_file.hpp"

namespace fs = std::filesystem;
using multilift::testing::read_text;

namespace {

// Runs `check` on every file of the folders; returns how many there were.
std::size_t replay(const std::vector<fs::path>& dirs,
                   const std::function<std::string(std::string_view)>& check) {
  std::size_t count = 0;
  for (const fs::path& dir : dirs) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file() || entry.path().filename().string().front() == '.') continue;
      ++count;
      EXPECT_EQ(check(read_text(entry.path())), "") << entry.path();
    }
  }
  return count;
}

const fs::path source = MULTILIFT_SOURCE_DIR;

}  // namespace

TEST(FuzzRegressions, ScenarioTexts) {
  const std::size_t n =
      replay({source / "tests/data/fuzz/scenario", source / "scenarios", source / "tests/data"},
             multilift::fuzz::scenario_text);
  EXPECT_GE(n, 15u);  // the shipped scenarios at least
}

TEST(FuzzRegressions, SetAssignments) {
  const std::size_t n = replay({source / "tests/data/fuzz/set", source / "fuzz/seeds/set"},
                               multilift::fuzz::set_assignments);
  EXPECT_GE(n, 5u);
}

TEST(FuzzRegressions, SweepTexts) {
  const std::size_t n =
      replay({source / "tests/data/fuzz/sweep", source / "sweeps"}, multilift::fuzz::sweep_text);
  EXPECT_GE(n, 4u);
}

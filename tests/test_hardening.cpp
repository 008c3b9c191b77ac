// The library's answers to hostile input and misuse (docs/hardening.md): the limits of
// scenario files, escaped messages, a Simulator used from two threads, whole files
// and whole rows on failing disks, and numbers in messages.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "multilift/io/csv_writer.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/io/summary_json.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/format.hpp"
#include "text_file.hpp"

using namespace multilift;
using multilift::testing::read_text;
namespace fs = std::filesystem;

namespace {

std::string paper_text() {
  return read_text(std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml");
}

// The message of the ScenarioError that parsing `text` throws ("" if none).
std::string rejection(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    (void)parse_scenario(text, "t.yaml", sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("multilift-hardening-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Limits, AFileLargerThan4MiBIsRefusedWithoutParsing) {
  const std::string big = paper_text() + "# " + std::string(4u << 20, 'x') + "\n";
  EXPECT_NE(rejection(big).find("t.yaml: larger than 4 MiB"), std::string::npos);
}

TEST(Limits, AMillionListEntriesAreRefusedBeforeTheTreeIsBuilt) {
  std::string list = "extra: [0";
  for (int i = 0; i < 1'000'000; ++i) list += ",0";
  const std::string why = rejection(paper_text() + list + "]\n");
  EXPECT_NE(why.find("1000"), std::string::npos) << why;
  EXPECT_NE(why.find("the limit of scenario and sweep files is 250000"), std::string::npos);
}

TEST(Limits, NestingBeyond64LevelsIsNamedAtItsLine) {
  // In flow style (found in the text, before the parser recurses) ...
  const std::string flow = rejection(paper_text() + "extra: " + std::string(1000, '[') + "1" +
                                     std::string(1000, ']') + "\n");
  EXPECT_NE(flow.find("nested more than 64 levels deep"), std::string::npos) << flow;
  // ... and in block style, in the tree.
  std::string block = paper_text() + "extra:\n";
  for (int i = 0; i < 80; ++i) block += std::string(2 * (i + 1), ' ') + "k:\n";
  const std::string why = rejection(block);
  EXPECT_NE(why.find("nested more than 64 levels deep"), std::string::npos) << why;
  // 64 levels are fine for the parser (the keys are then unknown, as any would be).
  std::string ok =
      paper_text() + "extra: " + std::string(60, '[') + "1" + std::string(60, ']') + "\n";
  EXPECT_EQ(rejection(ok).find("nested"), std::string::npos);
}

// validate must refuse what the Simulator then cannot build: ceil(duration / h) steps
// beyond 1e12 (a size_t cast above 2^64 is undefined), named at the duration's line.
TEST(Limits, MoreThan1e12StepsAreRefusedAtTheDuration) {
  EXPECT_EQ(rejection(paper_text(), {"duration=1000", "integrator.step=1e-9"}), "");  // 1e12
  const std::string why = rejection(paper_text(), {"duration=1000.1", "integrator.step=1e-9"});
  EXPECT_NE(why.find("duration: duration / integrator.step = 1.0001e+12 steps; at most 1e12"),
            std::string::npos)
      << why;
  std::string text = paper_text();
  const std::size_t at = text.find("duration: 10.0");
  ASSERT_NE(at, std::string::npos);
  const std::string line = rejection(text.replace(at, 14, "duration: 1e30"));
  const std::string where =
      "t.yaml:" + std::to_string(std::count(text.begin(), text.begin() + at, '\n') + 1) +
      ": duration:";
  EXPECT_NE(line.find(where), std::string::npos) << line;
}

// yaml-cpp shares an aliased node, so 570 bytes of nine levels of ten aliases each are a
// tree of 10^10 nodes to whatever walks it (validate took 46 s, ten times more per level).
// The nodes are counted as the parser reads them and the document refused at the alias
// that passes 2,000,000: after reading 570 bytes, well within a millisecond; 1 s is the
// bound a loaded machine (or the sanitizer build, 40 times slower) still meets.
TEST(Limits, AnAliasBombIsRefusedAtItsAliasWithinASecond) {
  const std::string bomb =
      read_text(std::string(MULTILIFT_SOURCE_DIR) +
                "/tests/data/fuzz/scenario/alias-bomb-nine-levels-of-ten-aliases.yaml");
  const auto start = std::chrono::steady_clock::now();
  const std::string why = rejection(bomb);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 1.0);
  // Line 7 holds the first alias past the limit: *a5 stands for 111,111 nodes, and the
  // document's 19th such alias passes 2,000,000.
  EXPECT_NE(why.find("t.yaml:7: the alias *a5 makes the document hold more than 2000000 "
                     "nodes with its aliases expanded (the limit of scenario and sweep files)"),
            std::string::npos)
      << why;
  // The same in one --set value, named by its key.
  std::string value = "[&a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]";
  for (int i = 1; i <= 9; ++i) {
    value += ", &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) value += (k ? ", *a" : "*a") + std::to_string(i - 1);
    value += "]";
  }
  const std::string set = rejection(paper_text(), {"extra=" + value + "]"});
  EXPECT_NE(set.find("extra: --set value: the alias *a5 makes the document hold more than"),
            std::string::npos)
      << set;
  // An alias inside the node it names would be a tree without end.
  EXPECT_NE(rejection("a: &a [1, *a]\n").find("t.yaml:1: the alias *a is inside the node it names"),
            std::string::npos);
  // Below the limit, aliases are read as before: 5 levels (111,111 nodes) reach the keys.
  std::string small = paper_text();
  for (int i = 0; i <= 5; ++i) {
    small += "extra" + std::to_string(i) + ": &b" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k)
      small += (k ? ", " : "") + (i ? "*b" + std::to_string(i - 1) : std::string("1"));
    small += "]\n";
  }
  const std::string keys = rejection(small);
  EXPECT_NE(keys.find("unknown key 'extra0'"), std::string::npos) << keys;
}

TEST(Limits, ANameLongerThanAFileNameIsBadInput) {
  EXPECT_EQ(rejection(paper_text(), {"name=" + std::string(255, 'n')}), "");
  const std::string why = rejection(paper_text(), {"name=" + std::string(256, 'n')});
  EXPECT_NE(why.find("name: names the output folder"), std::string::npos) << why;
  EXPECT_NE(why.find("at most 255 bytes"), std::string::npos);
}

// A name that turns the direction of text names a folder that reads otherwise than it is
// ("report\u202Efdp.exe" shows as "reportexe.pdf"): refused. Before: accepted, and the
// folder made.
TEST(Limits, ANameThatTurnsTheDirectionOfTextIsBadInput) {
  for (const char* turn : {"\u202E", "\u202A", "\u2066", "\u200F", "\u061C"}) {
    const std::string why =
        rejection(paper_text(), {std::string("name=report") + turn + "fdp"});
    EXPECT_NE(why.find("must not hold U+"), std::string::npos) << why;
    EXPECT_NE(why.find("turns the direction of text"), std::string::npos) << why;
  }
  EXPECT_EQ(hidden_character("caf\u00e9-\u2014-\u4e2d"), std::nullopt);  // other text is a name
  EXPECT_EQ(hidden_character("a\x7f"), U'\x7f');
  EXPECT_EQ(hidden_character("a\u0085"), U'\u0085');
  EXPECT_EQ(hidden_character(std::string("a\0b", 3)), U'\0');
  EXPECT_EQ(code_point_text(U'\u202e'), "U+202E");
  EXPECT_EQ(rejection(paper_text(), {"name=caf\u00e9"}), "");
}

TEST(Messages, ControlCharactersInKeysAndValuesAreEscaped) {
  // ESC ] 0 ; ... BEL sets a terminal's title; CSI (U+009B) starts a sequence alone.
  for (const std::string& set :
       {std::string("\x1b]0;owned\x07=1"), std::string("duration=\"\x1b[2J\""),
        std::string("\xc2\x9b"
                    "31m=1")}) {
    const std::string why = rejection(paper_text(), {set});
    ASSERT_FALSE(why.empty());
    for (const char c : why) {
      const auto u = static_cast<unsigned char>(c);
      EXPECT_TRUE(u >= 0x20 && u != 0x7F) << "raw byte " << int(u) << " in: " << why;
    }
    EXPECT_EQ(why.find("\xc2\x9b"), std::string::npos);
  }
  EXPECT_NE(rejection(paper_text(), {"\x1b]0;owned\x07=1"}).find("\\x1B]0;owned\\x07"),
            std::string::npos);
}

// YAML 1.2 (section 5.1) allows no control character but tab, LF, CR and NEL in a stream;
// yaml-cpp turned a NUL before '_' into a lone 0xA0 byte, which then broke sweep.json.
TEST(Messages, ControlCharactersThatYamlForbidsAreRefusedAtTheirLineAndColumn) {
  const std::string base = "name: p\n";
  for (const auto& [bytes, code] :
       std::vector<std::pair<std::string, std::string>>{{std::string("\0_", 2), "U+0000"},
                                                        {"\x07", "U+0007"},
                                                        {"\x1b", "U+001B"},
                                                        {"\x7f", "U+007F"},
                                                        {"\xc2\x9b", "U+009B"},
                                                        {"\xef\xbf\xbe", "U+FFFE"}}) {
    const std::string why = rejection(base + "duration: 10 # a" + bytes + "b\n");
    EXPECT_NE(why.find("t.yaml:2:"), std::string::npos) << why;
    EXPECT_NE(why.find(code + " at column 17"), std::string::npos) << why;
    EXPECT_NE(rejection(paper_text(), {"name=a" + bytes}).find("control character"),
              std::string::npos);
  }
  // Allowed, and the scenario is then valid: tab, CR, NEL (U+0085) and U+FEFF in a comment.
  for (const std::string& ok :
       {std::string("\t"), std::string("\r"), std::string("\xc2\x85"), std::string("\xef\xbb\xbf")})
    EXPECT_EQ(rejection(paper_text() + "# a" + ok + "b\n"), "");
}

TEST(Messages, TextAfterACompleteValueIsRefusedNotDropped) {
  // yaml-cpp's Load reads the first document and drops the rest: `--set
  // payload.position=[5, 0, 1]e13]` was the position [5, 0, 1], and a file going on after
  // `---` was its first part. Both are refused, the file at the line of the second part;
  // so is a stray ",", which yaml-cpp reads as nothing (and its LoadAll never ends on).
  for (const char* value :
       {"[5, 0, 1]e13]", "[5, 0, 1] 7", "\"a\"b", "0.8\n---\n0.9", ","}) {
    const std::string why = rejection(paper_text(), {std::string("payload.position=") + value});
    EXPECT_NE(why.find("payload.position: --set value"), std::string::npos) << why;
    EXPECT_NE(why.find("is not one YAML value"), std::string::npos) << why;
  }
  EXPECT_NE(rejection(",").find("t.yaml:1: a second YAML document"), std::string::npos);
  const std::string why = rejection("name: p\nduration: 1\n---\nduration: 5\n");
  EXPECT_NE(why.find("t.yaml:3: a second YAML document starts here"), std::string::npos) << why;
  // One document with its markers, and a comment after a value, are one value.
  EXPECT_EQ(rejection("---\n" + paper_text() + "...\n"), "");
  EXPECT_EQ(rejection(paper_text(), {"duration=2 # two seconds", "payload.position='[5]x'"})
                .find("is not one YAML value"),
            std::string::npos);
}

TEST(Messages, NumbersThatAreNaNReadNanWithoutASign) {
  EXPECT_EQ(number_text(-std::nan("")), "nan");
  EXPECT_EQ(number_text(std::nan("")), "nan");
  EXPECT_EQ(sci_text(-std::nan("")), "nan");
  EXPECT_EQ(vector_text(Vec3(-std::nan(""), 1.0, 2.0)), "[nan, 1, 2]");
}

TEST(Threads, ASimulatorSteppedByOneThreadRefusesASecond) {
  Simulator sim(parse_scenario(paper_text(), "paper.yaml"));
  // The second thread calls in while the first is inside step(): from the first's own
  // step hook, which waits until the second has had its answer.
  std::mutex m;
  std::condition_variable cv;
  bool answered = false;
  std::string error;
  bool done_once = false;
  sim.on_step([&](const Simulator& s) {
    if (done_once) return;
    done_once = true;
    std::thread other([&] {
      Simulator& same = const_cast<Simulator&>(s);
      for (const auto& call : std::vector<std::function<void()>>{
               [&] { same.step(); }, [&] { (void)same.sample(); }, [&] { same.reset(); }}) {
        try {
          call();
        } catch (const std::logic_error& e) {
          error += std::string(e.what()) + "\n";
        }
      }
      std::lock_guard lock(m);
      answered = true;
      cv.notify_all();
    });
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return answered; });
    lock.unlock();
    other.join();
  });
  ASSERT_EQ(sim.step(5), 5u);
  int refusals = 0;
  for (std::size_t p = error.find("two threads at once"); p != std::string::npos;
       p = error.find("two threads at once", p + 1))
    ++refusals;
  EXPECT_EQ(refusals, 3) << error;
  EXPECT_EQ(sim.steps(), 5u);  // nothing of the second thread's calls happened
  // One thread after the other is fine, and calls nest (run calls step and sample).
  std::thread later([&] { sim.step(); });
  later.join();
  EXPECT_EQ(sim.steps(), 6u);
  EXPECT_TRUE(sim.run());
}

TEST(Files, ASummaryIsReplacedWholeOrNotAtAll) {
  const fs::path d = temp_dir("summary");
  const std::string path = (d / "summary.json").string();
  write_text_file(path, "old\n");
  write_text_file(path, "new\n");
  EXPECT_EQ(read_text(path), "new\n");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  // A file that cannot be written (a folder in its place) leaves no temporary behind.
  fs::create_directories(d / "dir.json");
  EXPECT_THROW(write_text_file((d / "dir.json").string(), "x"), std::runtime_error);
  EXPECT_FALSE(fs::exists(d / "dir.json.tmp"));
  fs::remove_all(d);
}

// A disk that fills up mid-run (RLIMIT_FSIZE, which makes writes beyond it fail with
// EFBIG as a full disk fails with ENOSPC): the file ends at the last whole row, for the
// writer thread and the writer process alike.
class FullDisk : public ::testing::TestWithParam<CsvWriter::Writer> {};

TEST_P(FullDisk, TheFileIsCutBackToItsLastWholeRow) {
  const fs::path d = temp_dir("full");
  const std::string path = (d / "t.csv").string();
  std::vector<std::string> columns;
  for (int c = 0; c < 40; ++c) columns.push_back(std::string(1, 'c').append(std::to_string(c)));
  rlimit old{};
  ::getrlimit(RLIMIT_FSIZE, &old);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 100'003;  // not a row boundary
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string error;
  {
    CsvWriter csv(path, columns, GetParam());
    std::vector<double> row(columns.size());
    for (int r = 0; r < 20'000; ++r) {
      for (std::size_t c = 0; c < row.size(); ++c) row[c] = r + 1e-3 * static_cast<double>(c);
      csv.write(row);
    }
    try {
      csv.close();
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(error.find("file size limit reached writing " + path + " (File too large"),
            std::string::npos)
      << error;
  std::ifstream in(path);
  std::string line;
  std::size_t rows = 0, bytes = 0;
  while (std::getline(in, line)) {
    bytes += line.size() + 1;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 39) << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(bytes, fs::file_size(path));  // ends in a line break
  EXPECT_LE(bytes, 100'003u);
  EXPECT_GT(rows, 100u);
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Writers, FullDisk,
                         ::testing::Values(CsvWriter::Writer::thread, CsvWriter::Writer::process),
                         [](const auto& info) {
                           return info.param == CsvWriter::Writer::thread ? "Thread" : "Process";
                         });

// summary.json with a million figures (those of about 80,000 vehicles): filled by
// operator[] it took time quadratic in their number (a linear search per name, 5·10^11
// string comparisons here, hours: the test's time limit, 600 s, ends it); now linear. Names
// given twice keep the first one's place and the last one's value, as before.
TEST(SummaryJson, ManyFiguresAreWrittenInLinearTimeAndInOrder) {
  using namespace multilift;
  const Scenario s = load_scenario_file(std::string(MULTILIFT_SOURCE_DIR) +
                                        "/scenarios/paper-relative-n4.yaml");
  const Simulator sim(s);
  RunOutcome outcome;
  outcome.ok = true;
  outcome.final_state = sim.state();
  Figures figures;
  for (std::size_t i = 0; i < 1000000; ++i) figures.emplace_back("peak_e_" + std::to_string(i), 1.0);
  outcome.diagnostics = {{"peak_e_7", 2.0}, {"min_tension", 3.0}};
  const std::string all = summary_json(s, outcome, figures, sim.schema());
  // The object "figures" (its names are listed again in "figures_over").
  const auto from = all.find("\"figures\": {"), to = all.find("\"figures_over\"");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  const std::string text = all.substr(from, to - from);
  const auto first = text.find("\"peak_e_0\"");
  const auto seventh = text.find("\"peak_e_7\": 2");
  ASSERT_NE(first, std::string::npos);
  ASSERT_NE(seventh, std::string::npos);
  EXPECT_LT(first, seventh);
  EXPECT_LT(seventh, text.find("\"peak_e_8\""));
  EXPECT_EQ(text.find("\"peak_e_7\"", seventh + 1), std::string::npos);
  EXPECT_NE(text.find("\"min_tension\": 3"), std::string::npos);
}

// trajectory.csv: the header of the output contract, exact round trip of every number
// through the background writer, and failures reported. Which value goes in which
// column is tested with the Simulator (test_simulator.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "multilift/geometry/so3.hpp"
#include "multilift/io/csv_writer.hpp"

using namespace multilift;

namespace {

std::filesystem::path temp_file(const std::string& stem) {
  return std::filesystem::temp_directory_path() /
         ("multilift-" + stem + "-" + std::to_string(::getpid()) + ".csv");
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

std::vector<std::string> read_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// Awkward numbers on purpose: subnormal, huge, negative zero, thirds.
double value(std::size_t row, std::size_t k) {
  const double base = (static_cast<double>(row) + 1.0) / 3.0 * (k % 2 ? -1.0 : 1.0);
  switch (k % 7) {
    case 0:
      return base * 1e-310;
    case 1:
      return base * 1e300;
    case 2:
      return row == 0 ? -0.0 : base;
    default:
      return base * std::pow(10.0, static_cast<double>(k % 13) - 6.0);
  }
}

// Row r of a table of `width` awkward numbers.
std::vector<double> row_of(std::size_t r, std::size_t width) {
  std::vector<double> row(width);
  for (std::size_t k = 0; k < width; ++k) row[k] = value(r, k);
  return row;
}

LogSchema core_schema(std::size_t n) {
  LogSchema s(n);
  s.append(LogSchema::core_groups());
  return s;
}

}  // namespace

TEST(CsvWriter, HeaderIsTheOutputContract) {
  const auto cols = core_schema(2).columns();
  const std::vector<std::string> vehicle = {
      "q_x",  "q_y",  "q_z",  "w_x", "w_y", "w_z", "R_11", "R_12", "R_13", "R_21", "R_22",   "R_23",
      "R_31", "R_32", "R_33", "W_x", "W_y", "W_z", "f",    "M_x",  "M_y",  "M_z",  "tension"};
  std::vector<std::string> expected = {"t",   "y_x", "y_y",  "y_z",  "v_x",
                                       "v_y", "v_z", "yd_x", "yd_y", "yd_z"};
  for (const char* i : {"1", "2"})
    for (const std::string& c : vehicle) {
      const auto cut = c.find('_');
      expected.push_back(cut == std::string::npos ? c + i : c.substr(0, cut) + i + c.substr(cut));
    }
  for (const char* c :
       {"energy", "kinetic_internal", "power", "x1_x", "x1_y", "x1_z", "x2_x", "x2_y", "x2_z"})
    expected.push_back(c);
  EXPECT_EQ(cols, expected);
}

TEST(CsvWriter, EveryNumberRoundTripsExactly) {
  const LogSchema schema = core_schema(3);
  const auto path = temp_file("roundtrip");
  const std::size_t rows = 3000;  // several blocks, so the writer has to wait for free ones
  {
    CsvWriter w(path.string(), schema);
    for (std::size_t r = 0; r < rows; ++r) w.write(row_of(r, schema.width()));
    EXPECT_EQ(w.rows(), rows);
    w.close();
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), rows + 1);
  const auto header = split(lines[0]);
  EXPECT_EQ(header, schema.columns());
  for (std::size_t r = 0; r < rows; ++r) {
    const auto cells = split(lines[r + 1]);
    ASSERT_EQ(cells.size(), header.size()) << "row " << r;
    const std::vector<double> expected = row_of(r, schema.width());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      double got = 0.0;
      const auto [ptr, ec] =
          std::from_chars(cells[k].data(), cells[k].data() + cells[k].size(), got);
      ASSERT_EQ(ec, std::errc()) << cells[k];
      ASSERT_EQ(ptr, cells[k].data() + cells[k].size()) << cells[k];
      ASSERT_EQ(std::signbit(got), std::signbit(expected[k])) << header[k] << " row " << r;
      ASSERT_EQ(got, expected[k]) << header[k] << " row " << r << ": " << cells[k];
    }
  }
  std::filesystem::remove(path);
}

TEST(CsvWriter, ARowOfAnotherWidthIsRejected) {
  const LogSchema schema = core_schema(1);
  const auto path = temp_file("width");
  CsvWriter w(path.string(), schema);
  EXPECT_THROW(w.write(row_of(0, schema.width() + 1)), std::invalid_argument);
  w.close();
  std::filesystem::remove(path);
}

TEST(CsvWriter, DestructorFlushesRowsWithoutClose) {
  const LogSchema schema = core_schema(1);
  const auto path = temp_file("dtor");
  {
    CsvWriter w(path.string(), schema);
    for (std::size_t r = 0; r < 7; ++r) w.write(row_of(r, schema.width()));
  }
  EXPECT_EQ(read_lines(path).size(), 8u);
  std::filesystem::remove(path);
}

TEST(CsvWriter, CloseTwiceIsHarmless) {
  const auto path = temp_file("twice");
  CsvWriter w(path.string(), core_schema(1));
  w.close();
  EXPECT_NO_THROW(w.close());
  EXPECT_EQ(read_lines(path).size(), 1u);
  std::filesystem::remove(path);
}

TEST(CsvWriter, UnopenablePathThrowsWithPathAndReason) {
  try {
    CsvWriter w("/nonexistent-dir/trajectory.csv", core_schema(1));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent-dir/trajectory.csv"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

TEST(CsvWriter, WriteErrorIsReportedByClose) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const LogSchema schema = core_schema(4);
  // Every write to /dev/full fails (ENOSPC): the constructor (header) or close() (rows)
  // must say so.
  try {
    CsvWriter w("/dev/full", schema);
    for (std::size_t r = 0; r < 1000; ++r) w.write(row_of(r, schema.width()));
    EXPECT_THROW(w.close(), std::runtime_error);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

// An earlier, longer file at the path (a run before this one) is cut back to the new
// header and rows; the writer (the worker thread or the process) does the cutting while
// the run goes on.
class EarlierFile : public ::testing::TestWithParam<CsvWriter::Writer> {};

TEST_P(EarlierFile, IsCutBackToTheNewRows) {
  const LogSchema schema = core_schema(2);
  const auto path = temp_file("earlier");
  {
    std::ofstream old(path);
    for (int r = 0; r < 20'000; ++r) old << std::string(120, 'x') << '\n';
  }
  {
    CsvWriter w(path.string(), schema, GetParam());
    for (std::size_t r = 0; r < 3; ++r) w.write(row_of(r, schema.width()));
    w.close();
    // Whole once close() has returned, before the writer process is reaped.
    const std::vector<std::string> lines = read_lines(path);
    ASSERT_EQ(lines.size(), 4u);
    for (const std::string& l : lines) EXPECT_EQ(split(l).size(), schema.width()) << l;
    std::size_t bytes = 0;
    for (const std::string& l : lines) bytes += l.size() + 1;
    EXPECT_EQ(std::filesystem::file_size(path), bytes);
  }
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Writers, EarlierFile,
                         ::testing::Values(CsvWriter::Writer::thread, CsvWriter::Writer::process),
                         [](const auto& info) {
                           return info.param == CsvWriter::Writer::thread ? "Thread" : "Process";
                         });

// trajectory.csv: the header of the output contract, exact round trip of every number
// through the background writer, and failures reported.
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

Model test_model(std::size_t n) {
  ModelParameters p;
  p.m_y = 0.4;
  for (std::size_t i = 0; i < n; ++i)
    p.vehicles.push_back({0.755, Vec3(0.0820, 0.0845, 0.1377).asDiagonal(), 0.6 + 0.1 * i});
  return Model(p);
}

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

struct Fixture {
  explicit Fixture(const Model& model) : x(model.n()), u(model.n()), a(model.n()) {}
  State x;
  Inputs u;
  Accelerations a;
  Vec3 y_d;
  Sample sample(std::size_t row) {
    std::size_t k = 0;
    auto next = [&] { return value(row, k++); };
    auto v3 = [&] { return Vec3(next(), next(), next()); };
    x.y = v3();
    x.y_dot = v3();
    y_d = v3();
    for (std::size_t i = 0; i < x.n(); ++i) {
      x.vehicles[i].q = v3();
      x.vehicles[i].omega = v3();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) x.vehicles[i].R(r, c) = next();
      x.vehicles[i].Omega = v3();
      u.vehicles[i].f = next();
      u.vehicles[i].M = v3();
      a.tension[i] = next();
    }
    return Sample{0.001 * static_cast<double>(row), x,      u,     a, y_d,
                  Energy{next(), next()},           next(), next(), {}};
  }
};

}  // namespace

TEST(CsvWriter, HeaderIsTheOutputContract) {
  const auto cols = CsvWriter::column_names(2);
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
  const Model model = test_model(3);
  const auto path = temp_file("roundtrip");
  Fixture f(model);
  const std::size_t rows = 3000;  // several blocks, so the writer has to wait for free ones
  {
    CsvWriter w(path.string(), model);
    for (std::size_t r = 0; r < rows; ++r) w.write(f.sample(r));
    EXPECT_EQ(w.rows(), rows);
    w.close();
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), rows + 1);
  const auto header = split(lines[0]);
  EXPECT_EQ(header, CsvWriter::column_names(3));
  for (std::size_t r = 0; r < rows; ++r) {
    const auto cells = split(lines[r + 1]);
    ASSERT_EQ(cells.size(), header.size()) << "row " << r;
    const Sample s = f.sample(r);
    std::vector<double> expected = {s.t};
    for (const Vec3* v : {&s.x.y, &s.x.y_dot, &s.y_d})
      expected.insert(expected.end(), v->begin(), v->end());
    for (std::size_t i = 0; i < 3; ++i) {
      const VehicleState& xi = s.x.vehicles[i];
      for (const Vec3* v : {&xi.q, &xi.omega})
        expected.insert(expected.end(), v->begin(), v->end());
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) expected.push_back(xi.R(a, b));
      expected.insert(expected.end(), xi.Omega.begin(), xi.Omega.end());
      expected.push_back(s.u.vehicles[i].f);
      expected.insert(expected.end(), s.u.vehicles[i].M.begin(), s.u.vehicles[i].M.end());
      expected.push_back(s.a.tension[i]);
    }
    expected.push_back(s.E.total());
    expected.push_back(s.internal_kinetic);
    expected.push_back(s.power);
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3 xi = s.x.y - model.l(i) * s.x.vehicles[i].q;
      expected.insert(expected.end(), xi.begin(), xi.end());
    }
    ASSERT_EQ(expected.size(), cells.size());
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

TEST(CsvWriter, DestructorFlushesRowsWithoutClose) {
  const Model model = test_model(1);
  const auto path = temp_file("dtor");
  Fixture f(model);
  {
    CsvWriter w(path.string(), model);
    for (std::size_t r = 0; r < 7; ++r) w.write(f.sample(r));
  }
  EXPECT_EQ(read_lines(path).size(), 8u);
  std::filesystem::remove(path);
}

TEST(CsvWriter, CloseTwiceIsHarmless) {
  const Model model = test_model(1);
  const auto path = temp_file("twice");
  CsvWriter w(path.string(), model);
  w.close();
  EXPECT_NO_THROW(w.close());
  EXPECT_EQ(read_lines(path).size(), 1u);
  std::filesystem::remove(path);
}

TEST(CsvWriter, UnopenablePathThrowsWithPathAndReason) {
  const Model model = test_model(1);
  try {
    CsvWriter w("/nonexistent-dir/trajectory.csv", model);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent-dir/trajectory.csv"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

TEST(CsvWriter, WriteErrorIsReportedByClose) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const Model model = test_model(4);
  Fixture f(model);
  // Every write to /dev/full fails (ENOSPC): the constructor (header) or close() (rows)
  // must say so.
  try {
    CsvWriter w("/dev/full", model);
    for (std::size_t r = 0; r < 1000; ++r) w.write(f.sample(r));
    EXPECT_THROW(w.close(), std::runtime_error);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

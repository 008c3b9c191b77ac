#pragma once
// trajectory.csv, the run log other tools read (DESIGN.md, "Output contract"): one
// header row, then one row per sample, numbers in shortest round-trip form. Columns:
//
//   t, y_x, y_y, y_z, v_x, v_y, v_z, yd_x, yd_y, yd_z,
//   per vehicle i = 1..n: qi_x, qi_y, qi_z, wi_x, wi_y, wi_z, Ri_11 … Ri_33 (row-major),
//                         Wi_x, Wi_y, Wi_z, fi, Mi_x, Mi_y, Mi_z, tensioni
//   energy, kinetic_internal, power,
//   per vehicle i = 1..n: xi_x, xi_y, xi_z (vehicle position y - l_i q_i)
//   then the names of any extra channels (Sample::extra), in order
//
// write() only copies numbers into preallocated blocks; a background thread formats
// and writes full blocks, so logging costs the stepping thread little.
#include <memory>
#include <string>
#include <vector>

#include "multilift/model/model.hpp"
#include "multilift/sim/simulation.hpp"

namespace multilift {

class CsvWriter final : public SampleSink {
 public:
  // Creates (truncates) `path` and writes the header. Throws std::runtime_error naming
  // the path and the system's reason if the file cannot be opened. `model` must
  // outlive the writer.
  CsvWriter(const std::string& path, const Model& model,
            const std::vector<std::string>& extra_columns = {});
  ~CsvWriter() override;  // calls close(), swallowing its errors
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void write(const Sample& s) override;

  // Writes every row received so far and closes the file. Throws std::runtime_error on
  // an I/O error (e.g. disk full). Later calls do nothing.
  void close();

  std::size_t rows() const;
  const std::string& path() const;

  // The header's column names for n vehicles, in file order, without extras.
  static std::vector<std::string> column_names(std::size_t n);
  // Their number, column_names(n).size().
  static std::size_t column_count(std::size_t n);
  // Writes the numbers of one row, column_count(n) + s.extra.size() of them, in file
  // order; for any other consumer of the same table (the Python module).
  static double* pack_row(const Sample& s, const Model& model, double* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace multilift

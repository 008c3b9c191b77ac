#pragma once
// trajectory.csv, the run log other tools read: one header row with the column names of
// the run's LogSchema (sim/log_schema.hpp: the first 10 + 23 n columns are a fixed
// contract), then one row per sample, numbers in shortest round-trip form.
//
// write() only copies numbers into preallocated blocks; a background thread formats
// and writes full blocks, so logging costs the stepping thread little.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "multilift/sim/log_schema.hpp"
#include "multilift/sim/simulator.hpp"

namespace multilift {

class CsvWriter final : public SampleSink {
 public:
  // Creates (truncates) `path` and writes the header. Throws std::runtime_error naming
  // the path and the system's reason if the file cannot be opened.
  CsvWriter(const std::string& path, const LogSchema& schema);
  // The same with explicit column names (a table that is not a run log).
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter() override;  // calls close(), swallowing its errors
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // One row of columns().size() numbers; std::invalid_argument for another size.
  void write(std::span<const double> row) override;

  // Writes every row received so far and closes the file. Throws std::runtime_error on
  // an I/O error (e.g. disk full). Later calls do nothing.
  void close();

  std::size_t rows() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace multilift

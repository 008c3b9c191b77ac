#pragma once
// trajectory.csv, the run log other tools read: one header row with the column names of
// the run's LogSchema (sim/log_schema.hpp: the first 10 + 23 n columns are a fixed
// contract), then one row per sample, numbers in shortest round-trip form.
//
// write() only copies numbers into preallocated blocks; a background thread formats
// and writes full blocks, so logging costs the stepping thread little. The file only
// ever ends in a whole row: a write that fails part way (a full disk) is cut back to
// the last one. A kernel may cut a write short when the process is killed (SIGKILL);
// with `Writer::process` the rows are written by a child process instead, which
// finishes the blocks it received when this one dies, so a kill too leaves whole rows
// (docs/hardening.md).
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "multilift/sim/log_schema.hpp"
#include "multilift/sim/simulator.hpp"

namespace multilift {

class CsvWriter final : public SampleSink {
 public:
  // thread: this process writes. process: a child forked here writes (call it where no
  // other thread could hold a lock the child needs: it only reads, writes and exits).
  enum class Writer { thread, process };
  // Creates `path` (an earlier file there is cut back to the header by the writer, the
  // worker thread or the child, while the run goes on) and writes the header. Throws
  // std::runtime_error naming the path and the system's reason if the file cannot be opened or the
  // header not written.
  CsvWriter(const std::string& path, const LogSchema& schema, Writer writer = Writer::thread);
  // The same with explicit column names (a table that is not a run log).
  CsvWriter(const std::string& path, const std::vector<std::string>& columns,
            Writer writer = Writer::thread);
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
  void start_writer_process(bool trim);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace multilift

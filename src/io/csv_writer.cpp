#include "multilift/io/csv_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace multilift {

namespace {

constexpr std::size_t block_doubles = 1 << 11;  // 16 KiB: a short tail left for close()
constexpr std::size_t block_count = 32;
// Longest shortest-round-trip double ("-2.2250738585072014e-308") plus a separator.
constexpr std::size_t max_chars_per_number = 25;

void write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t k = ::write(fd, data, size);
    if (k < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::strerror(errno));
    }
    data += k;
    size -= static_cast<std::size_t>(k);
  }
}

}  // namespace

struct CsvWriter::Impl {
  // Buffers are left uninitialised (make_unique_for_overwrite): zero-filling megabytes
  // up front would cost more than a short run's logging.
  struct Block {
    std::unique_ptr<double[]> values;
    std::size_t rows = 0;
  };

  std::string path;
  std::size_t width;
  std::size_t rows_per_block;
  int fd = -1;
  std::size_t rows_total = 0;

  std::vector<Block> blocks;
  Block* current = nullptr;

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Block*> free_blocks;  // guarded by mutex
  std::deque<Block*> full_blocks;  // guarded by mutex
  bool stopping = false;           // guarded by mutex
  std::string error;               // guarded by mutex; first I/O error of the worker

  std::unique_ptr<char[]> text;  // worker only
  std::thread worker;

  Impl(const std::string& p, std::size_t w)
      : path(p),
        width(w),
        rows_per_block(std::max<std::size_t>(16, block_doubles / std::max<std::size_t>(1, w))),
        blocks(block_count) {
    for (Block& b : blocks) {
      b.values = std::make_unique_for_overwrite<double[]>(width * rows_per_block);
      free_blocks.push_back(&b);
    }
    text = std::make_unique_for_overwrite<char[]>(width * rows_per_block * max_chars_per_number);
  }

  void run_worker() {
    std::unique_lock lock(mutex);
    while (true) {
      changed.wait(lock, [&] { return stopping || !full_blocks.empty(); });
      if (full_blocks.empty()) return;  // stopping, and everything written
      Block* b = full_blocks.front();
      full_blocks.pop_front();
      const bool failed = !error.empty();
      lock.unlock();
      std::string failure;
      // After a failure rows are dropped, but blocks keep cycling so write() never waits
      // forever; close() reports the failure.
      if (!failed) {
        try {
          format_and_write(*b);
        } catch (const std::exception& e) {
          failure = e.what();
        }
      }
      lock.lock();
      if (!failure.empty() && error.empty()) error = failure;
      b->rows = 0;
      free_blocks.push_back(b);
      changed.notify_all();
    }
  }

  void format_and_write(const Block& b) {
    char* out = text.get();
    const double* v = b.values.get();
    for (std::size_t r = 0; r < b.rows; ++r) {
      for (std::size_t c = 0; c < width; ++c) {
        out = std::to_chars(out, out + max_chars_per_number, *v++).ptr;
        *out++ = c + 1 == width ? '\n' : ',';
      }
    }
    write_all(fd, text.get(), static_cast<std::size_t>(out - text.get()));
  }

  // Hands the current block to the worker (if it holds rows).
  void submit() {
    if (current == nullptr) return;
    Block* b = current;
    current = nullptr;
    std::lock_guard lock(mutex);
    if (b->rows == 0) {
      free_blocks.push_back(b);
    } else {
      full_blocks.push_back(b);
    }
    changed.notify_all();
  }

  double* next_row() {
    if (current == nullptr) {
      std::unique_lock lock(mutex);
      changed.wait(lock, [&] { return !free_blocks.empty(); });
      current = free_blocks.front();
      free_blocks.pop_front();
    }
    return current->values.get() + current->rows * width;
  }
};

CsvWriter::CsvWriter(const std::string& path, const LogSchema& schema)
    : CsvWriter(path, schema.columns()) {}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : impl_(std::make_unique<Impl>(path, columns.size())) {
  impl_->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (impl_->fd < 0)
    throw std::runtime_error("cannot open " + path + " for writing: " + std::strerror(errno));
  std::string header;
  for (const std::string& c : columns) header += (header.empty() ? "" : ",") + c;
  header += '\n';
  try {
    write_all(impl_->fd, header.data(), header.size());
  } catch (const std::exception& e) {
    ::close(impl_->fd);
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  impl_->worker = std::thread([impl = impl_.get()] { impl->run_worker(); });
}

CsvWriter::~CsvWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; callers that care call close() themselves.
  }
}

void CsvWriter::write(std::span<const double> row) {
  Impl& w = *impl_;
  if (row.size() != w.width)
    throw std::invalid_argument("CsvWriter: a row of " + std::to_string(row.size()) +
                                " numbers for " + std::to_string(w.width) + " columns");
  std::copy(row.begin(), row.end(), w.next_row());
  ++w.rows_total;
  if (++w.current->rows == w.rows_per_block) w.submit();
}

void CsvWriter::close() {
  Impl& w = *impl_;
  if (!w.worker.joinable()) return;
  w.submit();
  {
    std::lock_guard lock(w.mutex);
    w.stopping = true;
  }
  w.changed.notify_all();
  w.worker.join();
  std::string failure = w.error;
  if (::close(w.fd) != 0 && failure.empty()) failure = std::strerror(errno);
  w.fd = -1;
  if (!failure.empty()) throw std::runtime_error("cannot write " + w.path + ": " + failure);
}

std::size_t CsvWriter::rows() const {
  return impl_->rows_total;
}
const std::string& CsvWriter::path() const {
  return impl_->path;
}

}  // namespace multilift

#include "multilift/io/csv_writer.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <deque>
#include <mutex>
#include <new>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "multilift/io/write_failure.hpp"

namespace multilift {

namespace {

// 64 KiB blocks: each hand-over wakes the writer, which costs microseconds, so rows go
// over a few dozen at a time (49 of the paper's run: what a kill loses at most, 2 ms of
// its wall time), and a short tail is left for close().
constexpr std::size_t block_doubles = 1 << 13;
constexpr std::size_t block_count = 8;
// Longest shortest-round-trip double ("-2.2250738585072014e-308") plus a separator.
constexpr std::size_t max_chars_per_number = 25;

// Writes p[0, left); 0, or the errno of the failure.
int write_all(int fd, const char* p, std::size_t left) {
  while (left > 0) {
    const ssize_t k = ::write(fd, p, left);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) return errno;
    p += k;
    left -= static_cast<std::size_t>(k);
  }
  return 0;
}

// Appends whole rows at `committed`, the end of the last whole row: if the write fails
// part way (a full disk), the file is cut back there, so that it never ends in a part of
// a row.
void append_rows(int fd, const char* data, std::size_t size, off_t& committed) {
  if (const int why = write_all(fd, data, size); why != 0) {
    if (::ftruncate(fd, committed) == 0) ::lseek(fd, committed, SEEK_SET);
    // The errno is kept: a file size limit (EFBIG) is worded apart (write_failure).
    throw std::system_error(why, std::generic_category());
  }
  committed += static_cast<off_t>(size);
}

// Reads exactly `size` bytes; false at the end of the stream (or an error) before that.
bool read_exactly(int fd, char* p, std::size_t size) {
  while (size > 0) {
    const ssize_t k = ::read(fd, p, size);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    size -= static_cast<std::size_t>(k);
  }
  return true;
}

// The writer process: if `trim`, cuts the file back to its header (what is left of an
// earlier run's file, whose pages the kernel frees here while the run goes on), then
// appends frames of whole rows ([8-byte length][text]) from `in` at `committed` until the
// stream ends; a frame cut off by the parent's death is dropped. Only async-signal-safe
// calls (the parent may have had other threads). Ends by sending the parent 0, or the
// errno of the first failure (the file then cut back to whole rows), once the file is
// closed, and exits with the same.
[[noreturn]] void serve_rows(int in, int fd, off_t committed, bool trim, char* buffer,
                             std::size_t capacity) {
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  // SIGXFSZ: a file size limit fails the write (EFBIG, reported) instead of a kill.
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ})
    sigaction(sig, &ignore, nullptr);
  int failure = trim && ::ftruncate(fd, committed) != 0 ? errno : 0;
  std::uint64_t size = 0;
  while (read_exactly(in, reinterpret_cast<char*>(&size), sizeof size) && size <= capacity &&
         read_exactly(in, buffer, size)) {
    if (failure != 0) continue;  // drained, so that the parent never blocks
    failure = write_all(fd, buffer, size);
    if (failure == 0)
      committed += static_cast<off_t>(size);
    else if (::ftruncate(fd, committed) != 0)
      failure = errno;
  }
  if (::close(fd) != 0 && failure == 0) failure = errno;
  const std::int32_t status = failure;
  (void)write_all(in, reinterpret_cast<const char*>(&status), sizeof status);
  _exit(failure > 255 ? 255 : failure);
}

void send_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t k = ::send(fd, data, size, MSG_NOSIGNAL);
    if (k < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::strerror(errno));
    }
    data += k;
    size -= static_cast<std::size_t>(k);
  }
}

// The blocks of rows and the worker's text, in one mapping. A page's first touch is a
// fault, about 10 µs in a virtual machine: the pages used first (the last two blocks, in
// the order next_row() takes them, and the text) are populated here in one call, the
// rest only when touched (a wide log's blocks are megabytes). None is inherited by the
// writer process, which has no use for them: a page shared with it would be copied again
// at this process's first write after the fork.
class Buffers {
 public:
  Buffers(std::size_t block_bytes, std::size_t text_bytes)
      : block_bytes_(page_multiple(block_bytes)),
        size_(block_count * block_bytes_ + page_multiple(text_bytes)) {
    void* p = ::mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<char*>(p);
    (void)::madvise(data_, size_, MADV_DONTFORK);
    const std::size_t first_used = (block_count - 2) * block_bytes_;
    (void)::madvise(data_ + first_used, size_ - first_used, MADV_POPULATE_WRITE);  // Linux 5.14
  }
  ~Buffers() { ::munmap(data_, size_); }
  Buffers(const Buffers&) = delete;
  Buffers& operator=(const Buffers&) = delete;

  double* block(std::size_t i) const { return reinterpret_cast<double*>(data_ + i * block_bytes_); }
  char* text() const { return data_ + block_count * block_bytes_; }

 private:
  static std::size_t page_multiple(std::size_t bytes) {
    const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    return (bytes + page - 1) / page * page;
  }
  std::size_t block_bytes_, size_;
  char* data_ = nullptr;
};

}  // namespace

struct CsvWriter::Impl {
  struct Block {
    double* values = nullptr;
    std::size_t rows = 0;
  };

  std::string path;
  std::size_t width;
  std::size_t rows_per_block;
  int fd = -1;
  int to_writer = -1;  // Writer::process: the stream to the child, which owns the file
  pid_t writer = -1;
  off_t committed = 0;  // bytes of whole rows in the file (worker only, after the header)
  std::size_t rows_total = 0;

  std::vector<Block> blocks;
  Block* current = nullptr;

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Block*> free_blocks;  // guarded by mutex
  std::deque<Block*> full_blocks;  // guarded by mutex
  bool stopping = false;           // guarded by mutex
  std::string error;               // guarded by mutex; first I/O error of the worker
  int error_errno = 0;             // guarded by mutex; its errno when it was the file's

  Buffers buffers;                       // the blocks' values, and the text (worker only)
  std::unique_ptr<char[]> child_buffer;  // Writer::process: the child's, made before the fork
  std::thread worker;

  // Reaps the writer process, which close() has already heard from: its exit is the
  // teardown of its copy of this process, which need not hold up close().
  ~Impl() {
    if (writer <= 0) return;
    if (to_writer >= 0) ::close(to_writer);  // close() did not run: the stream ends here
    int status = 0;
    while (::waitpid(writer, &status, 0) < 0 && errno == EINTR) {
    }
  }

  Impl(const std::string& p, std::size_t w)
      : path(p),
        width(w),
        rows_per_block(std::max<std::size_t>(16, block_doubles / std::max<std::size_t>(1, w))),
        blocks(block_count),
        buffers(width * rows_per_block * sizeof(double),
                width * rows_per_block * max_chars_per_number) {
    for (std::size_t i = 0; i < block_count; ++i) {
      blocks[i].values = buffers.block(i);
      free_blocks.push_back(&blocks[i]);
    }
  }

  // trim: first cut the file back to the header (CsvWriter's constructor).
  void run_worker(bool trim) {
    if (trim && ::ftruncate(fd, committed) != 0) {
      const std::string why = std::strerror(errno);
      std::lock_guard lock(mutex);
      error = why;
    }
    std::unique_lock lock(mutex);
    while (true) {
      changed.wait(lock, [&] { return stopping || !full_blocks.empty(); });
      if (full_blocks.empty()) return;  // stopping, and everything written
      Block* b = full_blocks.front();
      full_blocks.pop_front();
      const bool failed = !error.empty();
      lock.unlock();
      std::string failure;
      int failure_errno = 0;
      // After a failure rows are dropped, but blocks keep cycling so write() never waits
      // forever; close() reports the failure.
      if (!failed) {
        try {
          format_and_write(*b);
        } catch (const std::system_error& e) {
          failure = e.what();
          failure_errno = e.code().value();
        } catch (const std::exception& e) {
          failure = e.what();
        }
      }
      lock.lock();
      if (!failure.empty() && error.empty()) {
        error = failure;
        error_errno = failure_errno;
      }
      b->rows = 0;
      free_blocks.push_back(b);
      changed.notify_all();
    }
  }

  void format_and_write(const Block& b) {
    char* const text = buffers.text();
    char* out = text;
    const double* v = b.values;
    for (std::size_t r = 0; r < b.rows; ++r) {
      for (std::size_t c = 0; c < width; ++c) {
        out = std::to_chars(out, out + max_chars_per_number, *v++).ptr;
        *out++ = c + 1 == width ? '\n' : ',';
      }
    }
    const std::size_t size = static_cast<std::size_t>(out - text);
    if (to_writer < 0) {
      append_rows(fd, text, size, committed);
      return;
    }
    const std::uint64_t header = size;
    send_all(to_writer, reinterpret_cast<const char*>(&header), sizeof header);
    send_all(to_writer, text, size);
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
      // The block freed last, whose pages are the ones in use: a run of any length
      // touches only as many blocks as are in flight at once.
      current = free_blocks.back();
      free_blocks.pop_back();
    }
    return current->values + current->rows * width;
  }
};

CsvWriter::CsvWriter(const std::string& path, const LogSchema& schema, Writer writer)
    : CsvWriter(path, schema.columns(), writer) {}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns,
                     Writer writer)
    : impl_(std::make_unique<Impl>(path, columns.size())) {
  // An earlier run's file is cut back to the header by the writer (the worker thread or
  // the writer process), not here: freeing its pages then overlaps the run.
  // O_NOFOLLOW: a symbolic link in the file's place is refused, never written through
  // (a file elsewhere would be overwritten; docs/hardening.md, "No links followed").
  impl_->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
  if (impl_->fd < 0) {
    const int why = errno;
    throw std::runtime_error("cannot open " + path + " for writing: " +
                             (why == ELOOP ? std::string("it is a symbolic link (refused; its "
                                                         "target is left alone)")
                                           : std::string(std::strerror(why))));
  }
  struct stat file {};
  const bool longer = ::fstat(impl_->fd, &file) == 0 && S_ISREG(file.st_mode) && file.st_size > 0;
  std::string header;
  for (const std::string& c : columns) header += (header.empty() ? "" : ",") + c;
  header += '\n';
  try {
    append_rows(impl_->fd, header.data(), header.size(), impl_->committed);
  } catch (const std::system_error& e) {
    if (longer) (void)::ftruncate(impl_->fd, 0);
    ::close(impl_->fd);
    throw std::runtime_error(write_failure(path, e.code().value()));
  }
  const bool trim = longer && file.st_size > impl_->committed;
  if (writer == Writer::process) start_writer_process(trim);
  impl_->worker = std::thread(
      [impl = impl_.get(), trim = trim && writer == Writer::thread] { impl->run_worker(trim); });
}

void CsvWriter::start_writer_process(bool trim) {
  Impl& w = *impl_;
  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0) {
    const int why = errno;
    if (trim) (void)::ftruncate(w.fd, w.committed);  // no earlier run's rows left behind
    ::close(w.fd);
    throw std::runtime_error("cannot start the writer of " + w.path + ": " + std::strerror(why));
  }
  // The child's buffer exists before the fork: it must not allocate.
  const std::size_t capacity = w.width * w.rows_per_block * max_chars_per_number;
  w.child_buffer = std::make_unique_for_overwrite<char[]>(capacity);
  char* buffer = w.child_buffer.get();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(ends[0]);
    serve_rows(ends[1], w.fd, w.committed, trim, buffer, capacity);
  }
  const int saved = errno;
  ::close(ends[1]);
  if (pid < 0 && trim) (void)::ftruncate(w.fd, w.committed);
  ::close(w.fd);
  w.fd = -1;
  if (pid < 0) {
    ::close(ends[0]);
    throw std::runtime_error("cannot start the writer of " + w.path + ": " + std::strerror(saved));
  }
  w.to_writer = ends[0];
  w.writer = pid;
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
  int failure_errno = w.error_errno;
  if (w.writer > 0) {
    // The end of the stream: the child writes the rest, closes the file and says how that
    // went; nothing from it means it died.
    ::shutdown(w.to_writer, SHUT_WR);
    std::int32_t status = 0;
    const bool heard = read_exactly(w.to_writer, reinterpret_cast<char*>(&status), sizeof status);
    ::close(w.to_writer);
    w.to_writer = -1;
    if (failure.empty() && (!heard || status != 0)) {
      failure = heard ? std::strerror(status) : "the writer process died";
      failure_errno = heard ? status : 0;
    }
  } else if (::close(w.fd) != 0 && failure.empty()) {
    failure_errno = errno;
    failure = std::strerror(failure_errno);
  }
  w.fd = -1;
  if (failure_errno != 0) throw std::runtime_error(write_failure(w.path, failure_errno));
  if (!failure.empty()) throw std::runtime_error("cannot write " + w.path + ": " + failure);
}

std::size_t CsvWriter::rows() const {
  return impl_->rows_total;
}
const std::string& CsvWriter::path() const {
  return impl_->path;
}

}  // namespace multilift

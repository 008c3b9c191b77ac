#pragma once
// A fixed set of threads that run the items of one call at a time, for work called
// often in short bursts (a vectorized environment steps every env a few hundred times a
// second): the threads are started once and wait between calls, where starting them
// per call would cost as much as a small batch (docs/python.md, "VectorEnv").
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace multilift {

// The most threads a pool starts (the command line's --jobs allows as many): more is
// refused with std::invalid_argument, not started for minutes.
inline constexpr unsigned max_pool_threads = 4096;

// Threads for `items` items when `jobs` are asked for (0: every core): at least 1 and
// no more than there are items.
unsigned pool_threads(unsigned jobs, std::size_t items);

class WorkerPool {
 public:
  // `threads` counts the caller, which works too: 1 starts none. 0: every core. More
  // than max_pool_threads: std::invalid_argument.
  explicit WorkerPool(unsigned threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  unsigned threads() const { return static_cast<unsigned>(workers_.size()) + 1; }

  // task(i) for every i in [0, count), each once, on any of the threads; returns when
  // all are done. Thread t starts on the t-th contiguous block of items, so that from
  // call to call an item tends to run on the same core (its data stays in that core's
  // cache), then takes what is left of the others' blocks. While the caller waits for
  // the others it calls `poll` about every 10 ms (Python: a pending Ctrl-C); what to
  // do then is the task's business (a stop flag it reads). An exception from a task is
  // rethrown here, the first one only, after every item has run. Not reentrant.
  void run(std::size_t count, const std::function<void(std::size_t)>& task,
           const std::function<void()>& poll = {});

 private:
  struct alignas(64) Block {  // one cache line each: the threads take from them at once
    std::atomic<std::size_t> next{0};
    std::size_t end = 0;
  };
  void work(unsigned self);  // a worker's loop
  void drain(unsigned self);

  std::vector<std::thread> workers_;
  std::unique_ptr<Block[]> blocks_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  std::atomic<std::size_t> finished_{0};
  std::size_t count_ = 0;
  std::atomic<unsigned long> generation_{0};  // changed under mutex_, read spinning
  std::atomic<unsigned> busy_{0};             // workers inside drain(); changed under mutex_
  std::atomic<bool> quit_{false};
  std::exception_ptr error_;
};

}  // namespace multilift

#include "multilift/sim/worker_pool.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

namespace multilift {

unsigned pool_threads(unsigned jobs, std::size_t items) {
  const unsigned wanted = jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : jobs;
  return static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(wanted, items)));
}

WorkerPool::WorkerPool(unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  // A million threads were started one at a time, for minutes, before any work.
  if (threads > max_pool_threads)
    throw std::invalid_argument("threads: " + std::to_string(threads) + " asked for; at most " +
                                std::to_string(max_pool_threads) +
                                " (the limit of multilift's thread pools, as of --jobs)");
  blocks_ = std::make_unique<Block[]>(threads);
  workers_.reserve(threads - 1);
  for (unsigned t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

// The own block first, then the others' in turn. An item costs microseconds (an
// environment's step, a whole run), far more than taking it.
void WorkerPool::drain(unsigned self) {
  const unsigned T = threads();
  for (unsigned k = 0; k < T; ++k) {
    Block& b = blocks_[(self + k) % T];
    for (std::size_t i; (i = b.next.fetch_add(1, std::memory_order_relaxed)) < b.end;) {
      try {
        (*task_)(i);
      } catch (...) {
        const std::lock_guard lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
      if (finished_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_) {
        const std::lock_guard lock(mutex_);
        done_.notify_all();
      }
    }
  }
}

void WorkerPool::work(unsigned self) {
  unsigned long seen = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    // Calls come in bursts (a learning loop steps its environments, runs its policy for
    // microseconds, steps again): a worker watches for the next call for 100 µs before
    // it sleeps, since waking a sleeping thread takes tens of µs on a loaded machine.
    lock.unlock();
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(100);
    while (generation_.load(std::memory_order_acquire) == seen && !quit_ &&
           std::chrono::steady_clock::now() < until)
      std::this_thread::yield();
    lock.lock();
    wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
    if (quit_) return;
    seen = generation_;
    ++busy_;
    lock.unlock();
    drain(self);
    lock.lock();
    if (--busy_ == 0) done_.notify_all();
  }
}

void WorkerPool::run(std::size_t count, const std::function<void(std::size_t)>& task,
                     const std::function<void()>& poll) {
  if (count == 0) return;
  // One item, or one thread: the caller alone, without waking anyone.
  const unsigned T = count > 1 ? threads() : 1;
  {
    // A worker that woke late for the last call may still be in drain(), finding
    // nothing; the blocks are set once it is out.
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return busy_ == 0; });
    task_ = &task;
    count_ = count;
    finished_ = 0;
    error_ = nullptr;
    for (unsigned t = 0; t < threads(); ++t) {
      blocks_[t].next = t < T ? count * t / T : 0;
      blocks_[t].end = t < T ? count * (t + 1) / T : 0;
    }
    if (T > 1) ++generation_;
  }
  if (T > 1) wake_.notify_all();
  drain(0);
  // Every item finished, and every worker that woke for this call out of drain(). The
  // others are near the end of their last item: watched for 100 µs before sleeping.
  auto all_done = [&] { return finished_.load() == count && busy_.load() == 0; };
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(100);
  while (!all_done() && std::chrono::steady_clock::now() < until) std::this_thread::yield();
  std::exception_ptr error;
  {
    std::unique_lock lock(mutex_);
    while (!all_done()) {
      if (poll) {
        done_.wait_for(lock, std::chrono::milliseconds(10), all_done);
        if (!all_done()) {
          lock.unlock();
          poll();
          lock.lock();
        }
      } else {
        done_.wait(lock, all_done);
      }
    }
    task_ = nullptr;
    error = error_;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace multilift

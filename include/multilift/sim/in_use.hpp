#pragma once
// One thread at a time: an object's calls each hold an InUse for their length, so that
// a second thread entering one meanwhile is refused, not let loose on the same state.
#include <atomic>
#include <thread>

namespace multilift {

// The thread using an object now (an empty id: none), the field an InUse sets.
using UserSlot = std::atomic<std::thread::id>;

// Marks an object as in use by the calling thread for as long as it lives. Another
// thread's InUse on the same slot meanwhile throws std::logic_error ("<what>: used from
// two threads at once ..."); this thread's nest (a call inside another). Never blocks.
class InUse {
 public:
  InUse(UserSlot& user, const char* what);
  ~InUse();
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;

 private:
  UserSlot& user_;
  bool nested_ = false;
};

// For as long as it lives, the calling thread's InUse are made in the name of `thread`:
// a worker doing part of that thread's call (EnvBatch's pool) nests in its claims.
class ActingFor {
 public:
  explicit ActingFor(std::thread::id thread);
  ~ActingFor();
  ActingFor(const ActingFor&) = delete;
  ActingFor& operator=(const ActingFor&) = delete;

 private:
  std::thread::id previous_;
};

}  // namespace multilift

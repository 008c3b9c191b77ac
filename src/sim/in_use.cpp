#include "multilift/sim/in_use.hpp"

#include <stdexcept>
#include <string>

namespace multilift {

namespace {

thread_local std::thread::id acting_for{};  // empty: the thread itself

std::thread::id current_user() {
  return acting_for == std::thread::id{} ? std::this_thread::get_id() : acting_for;
}

}  // namespace

InUse::InUse(UserSlot& user, const char* what) : user_(user) {
  const std::thread::id me = current_user();
  std::thread::id none{};
  if (user_.compare_exchange_strong(none, me, std::memory_order_acquire)) return;
  if (none == me) {  // a call of this thread's, inside another (run calls step)
    nested_ = true;
    return;
  }
  throw std::logic_error(std::string(what) +
                         ": used from two threads at once (one thread is using it while "
                         "another calls it); use one " +
                         what + " per thread");
}

InUse::~InUse() {
  if (!nested_) user_.store(std::thread::id{}, std::memory_order_release);
}

ActingFor::ActingFor(std::thread::id thread) : previous_(acting_for) {
  acting_for = thread;
}

ActingFor::~ActingFor() {
  acting_for = previous_;
}

}  // namespace multilift

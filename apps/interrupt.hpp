#pragma once
// Ctrl-C and SIGTERM over the whole of a command that writes files (run, sweep, plot),
// from loading to the last file: the
// first one sets a flag that the step loop, the sweep runner and the wait for a report
// child poll, so that what was finished is kept and the command exits 130; a second one
// ends the process at once. Children (the report) are started so that they end with it.
#include <atomic>

namespace multilift::cli {

// Installs the handlers; the flag stays set once a signal came.
void catch_interrupts();
// Between set_loading(true) and set_loading(false) the command only reads its input: a
// signal then ends it at once, exit 130 with a message (docs/hardening.md, "Signals").
void set_loading(bool loading);
// set_loading(true) for a scope.
struct Loading {
  Loading() { set_loading(true); }
  ~Loading() { set_loading(false); }
  Loading(const Loading&) = delete;
  Loading& operator=(const Loading&) = delete;
};
const std::atomic<bool>& interrupt_flag();
inline bool interrupted() {
  return interrupt_flag().load(std::memory_order_relaxed);
}

}  // namespace multilift::cli

#include "interrupt.hpp"

#include <unistd.h>

#include <csignal>

namespace multilift::cli {

namespace {

std::atomic<bool> stop_requested{false};
std::atomic<bool> in_loading{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void request_stop(int signal) {
  // While the input is read nothing has been written, and the loader polls no flag (a
  // large force profile or a sweep's cost check takes seconds): the command ends here,
  // at once, with only async-signal-safe calls.
  if (in_loading.load()) {
    static const char message[] = "multilift: interrupted while reading the input; nothing was written\n";
    (void)!::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(130);
  }
  stop_requested.store(true);
  std::signal(signal, SIG_DFL);  // a second one ends the process at once
}

}  // namespace

void catch_interrupts() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  // The terminal closed: as SIGTERM (before, its default action killed the command and
  // left no summary.json). Unless ignored as the command started (nohup), which stays.
  struct sigaction hup {};
  if (::sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler != SIG_IGN)
    std::signal(SIGHUP, request_stop);
}

void set_loading(bool loading) {
  in_loading.store(loading);
  // A signal that came just before: the same end.
  if (loading && stop_requested.load()) {
    static const char message[] = "multilift: interrupted while reading the input; nothing was written\n";
    (void)!::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(130);
  }
}

const std::atomic<bool>& interrupt_flag() {
  return stop_requested;
}

}  // namespace multilift::cli

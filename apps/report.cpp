#include "report.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>
#include <vector>

#include "interrupt.hpp"

extern char** environ;

namespace multilift::cli {
namespace {

namespace fs = std::filesystem;

std::string setting(const char* env, const char* built_in) {
  const char* v = std::getenv(env);
  return v && *v ? v : built_in;
}

// The folder of this executable. Resources are found relative to it, so that an
// installed tree can be moved: P/bin/multilift finds P/share/multilift and the Python
// package under P; build/multilift finds build/viewer and build/python-package.
fs::path exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : exe.parent_path();
}

std::string env_or(const char* env, const fs::path& found) {
  const char* v = std::getenv(env);
  return v && *v ? std::string(v) : found.string();
}

// The folder holding the Python package multilift (for PYTHONPATH).
std::string python_dir() {
  const fs::path installed = fs::path(MULTILIFT_PYTHON_INSTALL_DIR).is_absolute()
                                 ? fs::path(MULTILIFT_PYTHON_INSTALL_DIR)
                                 : exe_dir() / ".." / MULTILIFT_PYTHON_INSTALL_DIR;
  std::error_code ec;
  if (fs::is_regular_file(installed / "multilift" / "report.py", ec))
    return env_or("MULTILIFT_PYTHON_DIR", installed.lexically_normal());
  return env_or("MULTILIFT_PYTHON_DIR", exe_dir() / "python-package");
}

std::string replay_template() {
  const fs::path installed = exe_dir() / ".." / "share" / "multilift" / "replay-template.html";
  std::error_code ec;
  if (fs::is_regular_file(installed, ec))
    return env_or("MULTILIFT_REPLAY_TEMPLATE", installed.lexically_normal());
  return env_or("MULTILIFT_REPLAY_TEMPLATE", exe_dir() / "viewer" / "replay-template.html");
}

}  // namespace

int run_python_module(const std::string& module, std::vector<std::string> args, bool quiet) {
  const std::string python = setting("MULTILIFT_PYTHON", MULTILIFT_PYTHON);
  // -P: the working directory is not put first on sys.path, so that a numpy.py or a
  // multilift/ in the folder the command runs from is never imported in place of the
  // real one (docs/hardening.md, "Children"); PYTHONPATH, set below, still applies.
  args.insert(args.begin(), {python, "-P", "-m", module});
  // Quiet unless a person watches stderr, like the progress line.
  if (quiet && !isatty(STDERR_FILENO)) args.emplace_back("--quiet");
  // The package folder goes first on PYTHONPATH; the rest of the environment is kept.
  std::string path = python_dir();
  // In the build tree the compiled module sits apart, in build/python/multilift (an
  // installed tree has it inside the package); sweeps on a cluster need it.
  if (std::error_code ec; fs::is_directory(exe_dir() / "python" / "multilift", ec))
    path += ":" + (exe_dir() / "python").string();
  if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
  std::vector<std::string> env_text{"PYTHONPATH=" + path};
#ifdef MULTILIFT_CHILD_PRELOAD
  // A sanitized build: the extension module the child imports needs the runtime first.
  if (!std::getenv("LD_PRELOAD")) env_text.emplace_back("LD_PRELOAD=" MULTILIFT_CHILD_PRELOAD);
  if (!std::getenv("ASAN_OPTIONS")) env_text.emplace_back("ASAN_OPTIONS=detect_leaks=0");
#endif
  // Nor does a user's interpreter setup reach the child: a startup file or an
  // interactive prompt (PYTHONINSPECT would leave it waiting on stdin), another
  // interpreter's home.
  const auto dropped = [](const char* e) {
    for (const char* name :
         {"PYTHONPATH=", "PYTHONSTARTUP=", "PYTHONINSPECT=", "PYTHONHOME=", "PYTHONSAFEPATH="})
      if (std::strncmp(e, name, std::strlen(name)) == 0) return true;
    return false;
  };
  for (char** e = environ; *e; ++e)
    if (!dropped(*e)) env_text.emplace_back(*e);
  std::vector<char*> argv, envp;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  // stdout carries only the run folder's name (for scripts); the report talks on stderr.
  // The child ends with this process, whatever ends it (PR_SET_PDEATHSIG); after fork
  // only async-signal-safe calls are made.
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    std::cerr << "multilift: cannot start " << python << ": " << std::strerror(errno) << "\n";
    return -1;
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent is already gone
    dup2(2, 1);
    // The child reads nothing from the terminal.
    if (const int null = open("/dev/null", O_RDONLY); null >= 0) dup2(null, 0);
    execve(python.c_str(), argv.data(), envp.data());
    _exit(127);
  }
  // Ctrl-C at a terminal reaches the child too (one process group); a signal to this
  // process alone is passed on. Either way the child is waited for, so that the prompt
  // returns after what it writes is in place or removed.
  int status = 0;
  bool ended = false;
  while (true) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) return 1;
    if (interrupted() && !ended) {
      kill(pid, SIGTERM);
      ended = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127 && !ended) {
    std::cerr << "multilift: cannot start " << python << "\n";
    return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
}

namespace {

ReportStatus run_python(std::vector<std::string> args, const char* module = "multilift.report") {
  switch (run_python_module(module, std::move(args), true)) {
    case -1:
      std::cerr << "multilift: warning: figures skipped; the tables are kept\n";
      return ReportStatus::skipped_figures;
    case 0:
      return ReportStatus::ok;
    case 4:
      return ReportStatus::skipped_figures;
    case 5:
      return ReportStatus::bad_run;
    default:
      return ReportStatus::failed;
  }
}

}  // namespace

ReportStatus make_report(const std::string& run_dir, double at) {
  std::vector<std::string> args{run_dir, "--template", replay_template()};
  if (at >= 0.0) {
    args.emplace_back("--at");
    args.push_back(std::to_string(at));
  }
  return run_python(args);
}

ReportStatus make_index(const std::string& results_dir) {
  return run_python({"--index", results_dir});
}

ReportStatus make_sweep_report(const std::string& sweep_dir) {
  return run_python({sweep_dir}, "multilift.sweep_report");
}

}  // namespace multilift::cli

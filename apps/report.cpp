#include "report.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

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
  args.insert(args.begin(), {python, "-m", module});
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
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0) env_text.emplace_back(*e);
  std::vector<char*> argv, envp;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  // stdout carries only the run folder's name (for scripts); the report talks on stderr.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, 2, 1);
  pid_t pid;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    std::cerr << "multilift: cannot start " << python << ": " << std::strerror(rc) << "\n";
    return -1;
  }
  // Ctrl-C reaches the child too (one process group); this process waits for it to
  // finish what it keeps (a journal, a page) instead of returning the prompt first.
  struct sigaction ignore {
  }, old_int{}, old_term{};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGINT, &ignore, &old_int);
  sigaction(SIGTERM, &ignore, &old_term);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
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

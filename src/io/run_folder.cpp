#include "multilift/io/run_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <set>
#include <system_error>

namespace multilift {

namespace {

namespace fs = std::filesystem;

// The files the report writes in figures/ (python/multilift/figures.py: one stem per
// figure, PNG and SVG, each written to NAME.tmp and renamed). Only a figures/ holding
// nothing else is an earlier run's, and removed (docs/hardening.md, "Nothing stale").
bool report_file(const std::string& name) {
  static const std::set<std::string> names = [] {
    std::set<std::string> n;
    for (const char* stem :
         {"snapshot", "load_position", "errors", "forces", "moments", "wind", "cables",
          "load_attitude"})
      for (const char* ext : {".png", ".svg"})
        for (const char* tmp : {"", ".tmp"}) n.insert(std::string(stem) + ext + tmp);
    return n;
  }();
  return names.count(name) != 0;
}

// "" if DIR/figures is absent or holds only the report's files, else why not.
std::string foreign_figures(const fs::path& figures) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(figures, ec);
  if (ec || st.type() == fs::file_type::not_found) return "";
  if (st.type() != fs::file_type::directory) return figures.string() + " is not a folder";
  for (fs::directory_iterator it(figures, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code type_ec;
    if (!report_file(name) || !fs::is_regular_file(it->symlink_status(type_ec)))
      return (figures / name).string() + " is not a figure of multilift's report";
  }
  if (ec) return "cannot read " + figures.string() + " (" + ec.message() + ")";
  return "";
}

}  // namespace

std::string remove_run_outputs(const std::string& dir) {
  const fs::path figures = fs::path(dir) / "figures";
  if (const std::string why = foreign_figures(figures); !why.empty())
    return "refusing to write a run into " + dir + ": " + why +
           " (nothing was changed; move it away or choose another output folder)";
  for (const char* name : {"summary.json", "summary.json.tmp", "replay.html", "replay.html.tmp"}) {
    const fs::path p = fs::path(dir) / name;
    std::error_code ec;
    fs::remove(p, ec);  // a file (or a link): never a folder of that name, nor its contents
    if (ec)
      return "cannot remove " + p.string() + " (" + ec.message() + "), left by an earlier run";
  }
  std::error_code ec;
  fs::remove_all(figures, ec);
  if (ec)
    return "cannot remove " + figures.string() + " (" + ec.message() + "), left by an earlier run";
  return "";
}

std::string remove_sweep_report(const std::string& dir) {
  for (const char* name : {"report.html", "report.html.tmp"}) {
    const fs::path p = fs::path(dir) / name;
    std::error_code ec;
    fs::remove(p, ec);  // a file (or a link), never a folder's contents
    if (ec) return "cannot remove " + p.string() + " (" + ec.message() + ")";
  }
  const fs::path figures = fs::path(dir) / "figures";
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(figures, ec))) return "";
  for (const fs::directory_entry& e : fs::directory_iterator(figures, ec)) {
    const std::string name = e.path().filename().string();
    const auto ends = [&](const char* tail) {
      const std::string t = tail;
      return name.size() > t.size() && name.compare(name.size() - t.size(), t.size(), t) == 0;
    };
    std::error_code kind;
    if (!e.is_regular_file(kind) || e.is_symlink(kind) ||
        !(ends(".png") || ends(".svg") || ends(".png.tmp") || ends(".svg.tmp")))
      return "";  // not only the report's: left alone
  }
  if (ec) return "";
  fs::remove_all(figures, ec);
  if (ec) return "cannot remove " + figures.string() + " (" + ec.message() + ")";
  return "";
}

FolderLock::FolderLock(const std::string& dir, std::string& error) {
  error.clear();
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) return;  // creating the files will say why
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  const int why = errno;
  ::close(fd_);
  fd_ = -1;
  if (why == EWOULDBLOCK)
    error = dir +
            " is in use by another multilift run or sweep (locked); nothing was "
            "changed: wait for it to end or choose another output folder";
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace multilift

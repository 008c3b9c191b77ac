// The journal, the thread pool and the tables of a sweep (docs/sweeps.md).
#include "multilift/sweep/sweep_runner.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "multilift/io/summary_json.hpp"
#include "multilift/io/write_failure.hpp"
#include "multilift/version.hpp"
#include "../io/utf8.hpp"

namespace multilift {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s)
    q += c == '"' ? std::string("\"\"") : c == '\n' ? std::string(" ") : std::string(1, c);
  return q + "\"";
}

// Reads a quoted CSV field at s[pos] (pos at the opening quote); pos ends after it.
bool read_quoted(const std::string& s, std::size_t& pos, std::string& out) {
  if (pos >= s.size() || s[pos] != '"') return false;
  out.clear();
  for (++pos; pos < s.size(); ++pos) {
    if (s[pos] != '"') {
      out += s[pos];
    } else if (pos + 1 < s.size() && s[pos + 1] == '"') {
      out += '"';
      ++pos;
    } else {
      ++pos;
      return true;
    }
  }
  return false;
}

// The cells of a cases.csv row (plain, or quoted as csv_cell writes them); false when
// the row is not such a row.
bool split_row(const std::string& row, std::vector<std::string>& cells) {
  cells.clear();
  std::size_t pos = 0;
  for (;;) {
    std::string cell;
    if (pos < row.size() && row[pos] == '"') {
      if (!read_quoted(row, pos, cell)) return false;
    } else {
      const std::size_t end = row.find(',', pos);
      cell = row.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      if (cell.find('"') != std::string::npos) return false;
      pos = end == std::string::npos ? row.size() : end;
    }
    cells.push_back(std::move(cell));
    if (pos == row.size()) return true;
    if (row[pos] != ',') return false;
    ++pos;
  }
}

// Not text a case writes: bytes that are not UTF-8, or a control character (the same
// test as the scenario reader's, io/utf8.hpp, which also catches C1 such as CSI; a tab
// or a carriage return has no place in one journal line either).
bool has_control(const std::string& s) {
  return detail::invalid_utf8(s) != std::string::npos ||
         detail::unprintable_yaml(s) != std::string::npos ||
         s.find_first_of("\t\r") != std::string::npos;
}

// An empty cell or a finite number, all of it.
bool number_cell(const std::string& c) {
  if (c.empty()) return true;
  double v = 0.0;
  const auto [ptr, err] = std::from_chars(c.data(), c.data() + c.size(), v);
  return err == std::errc() && ptr == c.data() + c.size() && std::isfinite(v);
}

// Why a journal entry is not one this sweep would have written ("" when it is): the
// statuses, outcomes and numbers a case can have, its own seed, no control character.
// The journal is read back into cases.csv and sweep.json, so an edited line (a metric
// of nan or 1e999, markup, escape sequences) must not pass.
std::string entry_problem(const SweepPlan& plan, double wall, const std::string& status,
                          const std::string& message, const std::string& row,
                          std::size_t index) {
  static const char* const statuses[] = {"ok",    "lost",        "crashed",    "singularity",
                                         "non-finite", "timeout", "invalid", "error"};
  static const char* const outcomes[] = {"", "completed", "lost", "crashed", "failed"};
  if (!(std::isfinite(wall) && wall >= 0.0)) return "its wall time is not a number >= 0";
  bool known = false;
  for (const char* k : statuses) known |= status == k;
  if (!known) return "unknown status '" + status + "'";
  if (has_control(message)) return "a control character in its message";
  std::vector<std::string> cells;
  if (!split_row(row, cells)) return "its row is not CSV";
  const std::size_t columns = plan.columns().size();
  if (cells.size() != columns)
    return "its row has " + std::to_string(cells.size()) + " cells, not " + std::to_string(columns);
  for (const std::string& c : cells)
    if (has_control(c)) return "a control character in its row";
  if (cells[1] != std::to_string(plan.case_seed(index))) return "its seed is not the case's";
  const std::size_t at = 2 + plan.axis_columns();  // status, outcome, outcome_t, metrics
  if (cells[at] != status) return "its row's status is not its status";
  known = false;
  for (const char* k : outcomes) known |= cells[at + 1] == k;
  if (!known) return "unknown outcome '" + cells[at + 1] + "'";
  for (std::size_t k = at + 2; k < cells.size(); ++k)
    if (!number_cell(cells[k])) return "cell " + std::to_string(k + 1) + " is not a finite number";
  return "";
}

std::string first_line(const SweepPlan& p) {
  return "# multilift sweep journal 1, hash " + p.hash() + ", cases " + std::to_string(p.size());
}

// A file's name on its journal line: JSON-quoted, so that a name holding a line break or
// a control character keeps the line whole.
std::string file_line_name(const std::string& path) {
  return json(path).dump(-1, ' ', false, json::error_handler_t::replace);
}

[[noreturn]] void throw_cannot_write(const std::string& path, int why) {
  throw std::runtime_error("cannot write " + path + ": " +
                           (why == ELOOP ? std::string("it is a symbolic link (refused; its "
                                                       "target is left alone)")
                                         : std::string(std::strerror(why))));
}

}  // namespace

unsigned default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : n;
}

SweepJournal::SweepJournal(const SweepPlan& plan, const std::string& dir, bool restart)
    : plan_(plan),
      dir_(dir),
      path_((fs::path(dir) / "journal.csv").string()),
      entries_(plan.size()),
      done_(plan.size(), 0) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder " + dir + ": " + ec.message());
  // The fingerprint of every file the cases read (force profiles), one line each after
  // the first: a file changed between a kill and the resume would make the cases run
  // after it differ from those before (docs/sweeps.md, "Resuming").
  const auto hashes = plan.file_hashes();
  std::string file_lines;
  for (const auto& [file, hash] : hashes)
    file_lines += "# file sha256 " + hash + " " + file_line_name(file) + "\n";
  const std::string head =
      first_line(plan) + "\n" + file_lines + "wall_time,status,message," + plan.header() + "\n";
  std::uintmax_t keep = 0;
  if (fs::is_symlink(path_, ec))
    throw_cannot_write(path_, ELOOP);  // not even read: it is not this sweep's journal
  if (!restart && fs::exists(path_)) {
    std::ifstream in(path_, std::ios::binary);
    std::stringstream buf;
    buf << in.rdbuf();
    const std::string text = buf.str();
    const std::size_t eol = text.find('\n');
    const std::string line1 = text.substr(0, eol);
    if (line1.rfind("# multilift sweep journal", 0) != 0)
      throw SweepChanged(path_ + " is not the journal of a sweep; remove it or run with --restart");
    if (line1 != first_line(plan)) {
      const std::size_t h = line1.find("hash ");
      throw SweepChanged(path_ + " was started by another version of the sweep (" +
                         (h == std::string::npos ? line1 : line1.substr(h)) + "; now hash " +
                         plan.hash() + ", cases " + std::to_string(plan.size()) +
                         "): the sweep file or its base scenario changed. Run with --restart "
                         "to discard its finished cases and start again, or use another "
                         "output folder");
    }
    check_files(text.substr(eol == std::string::npos ? text.size() : eol + 1), hashes);
    if (text.compare(0, head.size(), head) != 0)
      throw SweepChanged(path_ + ": its column line differs from this sweep's; run with --restart");
    std::size_t pos = head.size(), line = 3 + hashes.size();
    keep = pos;
    while (pos < text.size()) {
      const std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) break;  // torn by a kill: that case runs again
      const std::string l = text.substr(pos, end - pos);
      Entry e;
      std::size_t p = l.find(',');
      bool good = p != std::string::npos;
      if (good) {
        char* stop = nullptr;
        e.wall = std::strtod(l.c_str(), &stop);
        const std::size_t q = l.find(',', p + 1);
        good = q != std::string::npos;
        if (good) {
          e.status = l.substr(p + 1, q - p - 1);
          p = q + 1;
          good = read_quoted(l, p, e.message) && p < l.size() && l[p] == ',';
          if (good) e.row = l.substr(p + 1);
        }
      }
      std::size_t index = 0;
      if (good) {
        const auto [ptr, err] = std::from_chars(e.row.data(), e.row.data() + e.row.size(), index);
        good = err == std::errc() && ptr != e.row.data() && *ptr == ',' && index < plan.size();
      }
      if (!good)
        throw SweepChanged(path_ + ":" + std::to_string(line) +
                           ": not a journal entry; run with --restart to start again");
      if (const std::string why = entry_problem(plan, e.wall, e.status, e.message, e.row, index);
          !why.empty())
        throw SweepChanged(path_ + ":" + std::to_string(line) + ": not a journal entry (" +
                           why + "); run with --restart to start again");
      if (!done_[index]) {
        e.present = true;
        entries_[index] = std::move(e);
        done_[index] = 1;
        ++resumed_;
      }
      pos = end + 1;
      keep = pos;
      ++line;
    }
  }
  // O_NOFOLLOW: a symbolic link in the journal's place (with --restart too) is refused,
  // its target never truncated or appended to (docs/hardening.md, "No links followed").
  const int fd =
      ::open(path_.c_str(),
             O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC | (keep == 0 ? O_TRUNC : O_APPEND), 0666);
  if (fd < 0) throw_cannot_write(path_, errno);
  if (keep > 0 && ::ftruncate(fd, static_cast<off_t>(keep)) != 0) {  // drop a line torn by a kill
    const int why = errno;
    ::close(fd);
    throw_cannot_write(path_, why);
  }
  fd_ = fd;
  committed_ = static_cast<std::int64_t>(keep);
  if (keep == 0) {
    try {
      write_line(head);
    } catch (...) {
      ::close(fd_);  // the destructor of a constructor that throws does not run
      fd_ = -1;
      throw;
    }
  }
}

// The files' lines of a journal (`rest`: what follows its first line) against their
// content now: a file changed, gone, or without a fingerprint (a journal of an earlier
// multilift) is refused, naming it, before any case is resumed.
void SweepJournal::check_files(const std::string& rest,
                               const std::vector<std::pair<std::string, std::string>>& now) const {
  std::map<std::string, std::string> recorded;
  const std::string tag = "# file sha256 ";
  for (std::size_t pos = 0; rest.compare(pos, tag.size(), tag) == 0;) {
    const std::size_t end = rest.find('\n', pos);
    if (end == std::string::npos) break;
    const std::string l = rest.substr(pos + tag.size(), end - pos - tag.size());
    const std::size_t space = l.find(' ');
    if (space != std::string::npos) recorded[l.substr(space + 1)] = l.substr(0, space);
    pos = end + 1;
  }
  for (const auto& [file, hash] : now) {
    const auto it = recorded.find(file_line_name(file));
    if (it == recorded.end())
      throw SweepChanged(path_ + " holds no fingerprint of " + file +
                         ", which the cases read (the journal was started by an earlier "
                         "multilift, or without that file): its finished cases cannot be "
                         "known to match it. Run with --restart to run them all again");
    if (it->second != hash)
      throw SweepChanged(
          "the file " + file + ", which the cases read, " +
          (hash == "missing" ? std::string("cannot be read now")
                             : "changed since the sweep was started (SHA-256 " + it->second +
                                   " then, " + hash + " now)") +
          ": the finished cases in " + path_ +
          " ran with its old content. Restore it, or run with --restart to run every case "
          "with the file as it is");
  }
}

SweepJournal::~SweepJournal() {
  if (fd_ >= 0) ::close(fd_);
}

// Whole lines or nothing: a write that fails part way (a full disk, a file size limit)
// is cut back to the end of the last whole line, so that the journal stays one that
// the same command resumes, and the error says which file and why.
void SweepJournal::write_line(const std::string& line) {
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t k = ::write(fd_, p, left);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) {
      const int why = errno;
      (void)::ftruncate(fd_, static_cast<off_t>(committed_));
      throw std::runtime_error(write_failure(path_, why) +
                               "; the journal ends at its last whole entry, and the same "
                               "command resumes the sweep");
    }
    p += k;
    left -= static_cast<std::size_t>(k);
  }
  committed_ += static_cast<std::int64_t>(line.size());
}

std::size_t SweepJournal::finished_count() const {
  const std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (char d : done_) n += d ? 1 : 0;
  return n;
}

std::vector<std::size_t> SweepJournal::pending() const {
  const std::lock_guard lock(mutex_);
  std::vector<std::size_t> p;
  for (std::size_t i = 0; i < done_.size(); ++i)
    if (!done_[i]) p.push_back(i);
  return p;
}

bool SweepJournal::append(const CaseResult& r) {
  if (r.status == "interrupted") return false;
  const std::lock_guard lock(mutex_);
  if (r.index >= done_.size() || done_[r.index]) return true;
  Entry e{true, r.row(), r.status, r.message, r.wall};
  char wall[32];
  std::snprintf(wall, sizeof wall, "%.6g", r.wall);
  const std::string line =
      std::string(wall) + "," + e.status + "," + quote(e.message) + "," + e.row + "\n";
  write_line(line);
  entries_[r.index] = std::move(e);
  done_[r.index] = 1;
  return true;
}

std::size_t SweepJournal::count(const std::string& status) const {
  const std::lock_guard lock(mutex_);
  std::size_t c = 0;
  for (const Entry& e : entries_) c += e.present && e.status == status;
  return c;
}

std::size_t SweepJournal::write_tables(unsigned jobs, double wall_seconds) const {
  const std::lock_guard lock(mutex_);
  std::string table = plan_.header() + "\n";
  std::size_t finished = 0, ok = 0;
  double case_seconds = 0.0;
  std::map<std::string, std::size_t> failures = {
      {"singularity", 0}, {"non-finite", 0}, {"timeout", 0}, {"invalid", 0}, {"error", 0}};
  json failed = json::array();
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    if (!e.present) continue;
    table += e.row + "\n";
    ++finished;
    case_seconds += e.wall;
    if (e.status == "ok") {
      ++ok;
    } else {
      ++failures[e.status];
      failed.push_back({{"case", i}, {"status", e.status}, {"message", e.message}});
    }
  }
  const SweepSpec& s = plan_.spec();
  json j;
  j["name"] = s.name;
  j["sweep_file"] = s.file;
  j["base"] = s.base;
  j["hash"] = plan_.hash();
  j["multilift_version"] = version;
  j["cases"] = plan_.size();
  j["finished"] = finished;
  j["complete"] = finished == plan_.size();
  j["ok"] = ok;
  j["failures"] = failures;
  j["failed_cases"] = failed;
  j["axes"] = json::parse(plan_.axes_json());
  j["metrics"] = json::parse(plan_.metrics_json());
  j["samples"] = s.samples;
  j["grid_points"] = plan_.grid_points();
  j["seed"] = s.seed;
  j["jobs"] = jobs;
  j["wall_seconds"] = wall_seconds;
  j["case_seconds"] = case_seconds;
  const json resolved = json::parse(s.json);
  j["settling"] = resolved["settling"];
  j["sweep"] = resolved;
  write_text_file((fs::path(dir_) / "cases.csv").string(), table);
  write_text_file((fs::path(dir_) / "sweep.json").string(), j.dump(2) + "\n");
  return ok;
}

SweepSummary run_sweep(const SweepPlan& plan, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  SweepJournal journal(plan, options.output, options.restart);
  const std::vector<std::size_t> todo = journal.pending();
  SweepSummary sum;
  sum.total = plan.size();
  sum.resumed = journal.resumed();
  sum.jobs = options.jobs == 0 ? default_jobs() : options.jobs;
  const bool save_full = plan.spec().save == SweepSpec::Save::full;
  const fs::path cases_dir = fs::path(options.output) / "cases";
  if (save_full || options.write_cases) fs::create_directories(cases_dir);
  // DIR/cases/<case>.yaml, the resolved scenario of case i (or why it has none).
  const auto write_case = [&](std::size_t i) {
    std::string text;
    try {
      text = plan.scenario_json(i);
    } catch (const std::exception& e) {
      text = "# case " + std::to_string(i) + " has no valid scenario: " + e.what() + "\n";
    }
    write_text_file((cases_dir / (std::to_string(i) + ".yaml")).string(), text);
  };
  // A resumed sweep asked for its case files writes those of the cases already in the
  // journal too, which no worker visits.
  if (options.write_cases || save_full) {
    std::vector<char> pending(plan.size(), 0);
    for (const std::size_t i : todo) pending[i] = 1;
    for (std::size_t i = 0; i < plan.size(); ++i)
      if (!pending[i] && !fs::exists(cases_dir / (std::to_string(i) + ".yaml"))) write_case(i);
  }

  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  SweepProgress progress;
  progress.total = plan.size();
  progress.done = progress.resumed = journal.resumed();
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      while (true) {
        if (options.stop && options.stop->load()) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        const std::size_t i = todo[k];
        CaseOptions co;
        co.stop = options.stop;
        if (save_full) co.output = (cases_dir / std::to_string(i)).string();
        if (options.write_cases || save_full) write_case(i);
        const CaseResult r = plan.run(i, co);
        if (!journal.append(r)) return;  // interrupted: not finished, runs again on resume
        const std::lock_guard lock(progress_mutex);
        ++progress.done;
        if (r.status != "ok") ++progress.failed;
        progress.elapsed = elapsed();
        if (options.progress) options.progress(progress);
      }
    } catch (...) {
      const std::lock_guard lock(progress_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  const unsigned threads =
      static_cast<unsigned>(std::min<std::size_t>(sum.jobs, std::max<std::size_t>(todo.size(), 1)));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  sum.finished = journal.finished_count();
  sum.complete = sum.finished == sum.total;
  sum.interrupted = !sum.complete;
  sum.wall_seconds = elapsed();
  sum.ok = journal.write_tables(sum.jobs, sum.wall_seconds);
  sum.lost = journal.count("lost");
  sum.crashed = journal.count("crashed");
  return sum;
}

}  // namespace multilift

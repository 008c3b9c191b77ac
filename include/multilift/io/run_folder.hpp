#pragma once
// The outputs of a run folder (docs/architecture.md): a new run into a folder first
// removes what an earlier run left there, so that no figure or replay page of another
// run sits beside the new trajectory.csv.
#include <string>

namespace multilift {

// Removes DIR/summary.json, replay.html (and their .tmp), and DIR/figures/; "" when
// done, else a message saying what could not be removed and why. A figures/ that holds
// anything but the report's figure files (or is not a folder) is not an earlier run's:
// then nothing is removed and the message says which entry is foreign
// (docs/hardening.md, "Nothing stale").
std::string remove_run_outputs(const std::string& dir);

// Removes a sweep folder's report.html (and its .tmp) and its figures/ when that holds
// only figure files (PNG, SVG and their .tmp): the report of an earlier version of the
// sweep must not sit beside a new cases.csv (it is made again at the end unless
// --no-report). A figures/ with anything else is left as it is. "" when done, else what
// could not be removed and why.
std::string remove_sweep_report(const std::string& dir);

// An exclusive lock on an output folder for the life of a run or a sweep: flock on the
// folder itself (no file is left in it), released when this is destroyed or the process
// and the children it forked (the CSV writer) end. A second run or sweep into the same
// folder is refused at once instead of tearing the first one's files
// (docs/hardening.md, "One run per folder").
class FolderLock {
 public:
  // Locks `dir` (which must exist); "" in `error` when held or when the file system
  // cannot lock (then nothing is held), else a message naming the folder.
  FolderLock(const std::string& dir, std::string& error);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace multilift

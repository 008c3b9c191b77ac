#pragma once
// The message of a write that failed, one wording for every file multilift writes
// (docs/hardening.md, "Whole rows"): a file size limit (`ulimit -f`, EFBIG; SIGXFSZ is
// ignored so that the write fails instead of the process being killed) is said as
// such, for the user would otherwise look for a full disk.
#include <cerrno>
#include <cstring>
#include <string>

namespace multilift {

inline std::string write_failure(const std::string& path, int why) {
  if (why == EFBIG)
    return "file size limit reached writing " + path + " (" + std::strerror(why) +
           "; the limit is the shell's ulimit -f)";
  return "cannot write " + path + ": " + std::strerror(why);
}

}  // namespace multilift

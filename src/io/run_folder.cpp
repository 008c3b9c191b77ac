#include "multilift/io/run_folder.hpp"

#include <filesystem>
#include <system_error>

namespace multilift {

std::string remove_run_outputs(const std::string& dir) {
  namespace fs = std::filesystem;
  for (const char* name :
       {"summary.json", "summary.json.tmp", "replay.html", "replay.html.tmp", "figures"}) {
    const fs::path p = fs::path(dir) / name;
    std::error_code ec;
    fs::remove_all(p, ec);
    if (ec) return p.string() + " (" + ec.message() + ")";
  }
  return "";
}

}  // namespace multilift

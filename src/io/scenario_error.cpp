#include "multilift/io/scenario_error.hpp"

#include <utility>

#include "utf8.hpp"

namespace multilift {
namespace {

std::string format_what(const std::string& file, int line, const std::string& key,
                        const std::string& message) {
  std::string s;
  s.reserve(file.size() + key.size() + message.size() + 32);
  // Keys and values come from the user's file: nothing in them may steer the terminal.
  s.append(file.empty() ? "<scenario>" : detail::printable(file));
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  // A message that concerns the whole file (a syntax error, a missing file) has no key.
  if (!key.empty()) s.append(detail::printable(key)).append(": ");
  s.append(detail::printable(message, true));
  return s;
}

}  // namespace

ScenarioError::ScenarioError(std::string file, int line, std::string key, std::string message)
    : std::runtime_error(format_what(file, line, key, message)),
      file_(std::move(file)),
      key_(std::move(key)),
      message_(std::move(message)),
      line_(line > 0 ? line : 0) {}

}  // namespace multilift

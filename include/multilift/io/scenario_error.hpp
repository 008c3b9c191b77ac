#pragma once
// A rejected scenario file, value or --set assignment.
#include <stdexcept>
#include <string>

namespace multilift {

// what() reads "FILE:LINE: KEY: MESSAGE" (the line omitted when unknown, e.g. for a
// value given by --set), with vehicles and list entries numbered from 1 in KEY, as
// everywhere a user sees them.
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, std::string key, std::string message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based, 0 if unknown
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, key_, message_;
  int line_;
};

}  // namespace multilift

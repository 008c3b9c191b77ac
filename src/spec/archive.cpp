#include "multilift/spec/archive.hpp"

namespace multilift {

SpecError::SpecError(std::string key, const std::string& message)
    : std::invalid_argument(key.empty() ? message : key + ": " + message),
      key_(std::move(key)),
      message_(message) {}

}  // namespace multilift

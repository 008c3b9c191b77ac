#include "multilift/spec/archive.hpp"

#include <cmath>

#include "multilift/spec/format.hpp"

namespace multilift {

void seed_field(Archive& a, const Field& f, std::uint64_t& seed) {
  // Read through a double, the archives' number; kept in the spec as the integer.
  double number = static_cast<double>(seed);
  a.number(f, number, Bound::non_negative);
  a.check([&seed, &number, key = f.key] {
    if (number != std::floor(number) || number > 9007199254740992.0)
      throw SpecError(key, "must be a whole number from 0 to 2^53, found " + number_text(number));
    seed = static_cast<std::uint64_t>(number);
  });
}

SpecError::SpecError(std::string key, const std::string& message)
    : std::invalid_argument(key.empty() ? message : key + ": " + message),
      key_(std::move(key)),
      message_(message) {}

}  // namespace multilift

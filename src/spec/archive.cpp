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

namespace multilift {

SectionList timed_directions_list(std::vector<TimedDirections>& timed, std::size_t n,
                                  const char* symbol) {
  SectionList list = section_list(timed, [n, symbol](TimedDirections& e, Archive& a) {
    a.number({.key = "time", .doc = "when the formation is reached", .unit = "s", .required = true},
             e.time, Bound::non_negative);
    a.directions_per_vehicle({.key = "directions",
                              .doc = "the formation then, one direction per vehicle",
                              .required = true},
                             e.directions, n, symbol);
  });
  list.entries = "formations {time, directions}";
  list.entry_doc = "a map {time: S, directions: [...]}";
  list.min_size = 1;
  list.too_few = "needs at least one formation";
  return list;
}

void Archive::timed_directions_per_vehicle(const Field& f, std::vector<Vec3>& v,
                                           std::vector<TimedDirections>& timed, std::size_t n,
                                           const char* symbol) {
  if (timed.empty())
    directions_per_vehicle(f, v, n, symbol);
  else
    sections(f, timed_directions_list(timed, n, symbol));
}

}  // namespace multilift

// Measured forces (docs/model.md §9): `environment.forces`, each a CSV file of
// t, F_x, F_y, F_z on the load or on one vehicle, linearly interpolated in t and held
// at its first and last rows outside them.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/scenario.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {
namespace {

struct Profile {
  ForceProfileSpec::Body on;
  std::size_t vehicle;
  std::vector<double> t;
  std::vector<Vec3> F;
  mutable std::size_t last = 0;  // the interval of the last query, to start the search

  Vec3 at(double time) const {
    if (time <= t.front()) return F.front();
    if (time >= t.back()) return F.back();
    if (!(t[last] <= time && time < t[last + 1]))
      last = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin()) - 1;
    const double s = (time - t[last]) / (t[last + 1] - t[last]);
    return (1.0 - s) * F[last] + s * F[last + 1];
  }
};

// A force profile is read whole into memory: larger files are refused before reading
// (a 1 kHz profile of an hour, 3.6 million rows of 4 numbers, takes about 130 MB as text;
// ten minutes of it fits). Only a regular file: a FIFO would block the load, a device
// (/dev/zero) has no end.
constexpr std::uintmax_t max_profile_bytes = 32u << 20;  // 32 MiB

// Fields of a CSV line: numbers separated by commas (spaces allowed). Returns 0 when
// every cell is a number, else the number (from 1) of the first cell that is not.
std::size_t parse_row(const std::string& line, std::vector<double>& out) {
  out.clear();
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const std::size_t at = out.size() + 1;
    const auto first = cell.find_first_not_of(" \t\r");
    if (first == std::string::npos) return at;
    const auto last = cell.find_last_not_of(" \t\r");
    cell = cell.substr(first, last - first + 1);
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    if (end != cell.c_str() + cell.size()) return at;
    out.push_back(v);
  }
  // A comma at the end leaves an empty last cell, which getline does not give.
  if (const auto last = line.find_last_not_of(" \t\r");
      last != std::string::npos && line[last] == ',')
    return out.size() + 1;
  return 0;
}

Profile read_profile(const ForceProfileSpec& spec, const std::string& path,
                     const std::string& key) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw SpecError(key, "the force profile " + path +
                             " is not a regular file (a FIFO or a device cannot be read as one)");
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > max_profile_bytes)
    throw SpecError(key, "the force profile " + path + " has " + std::to_string(bytes) +
                             " bytes; at most 32 MiB are read (docs/hardening.md)");
  std::ifstream in(path);
  if (!in) {
    const int why = errno;  // what ifstream's open left: ENOENT, EACCES, ...
    throw SpecError(key, "cannot read the force profile " + path +
                             (why != 0 ? " (" + std::string(std::strerror(why)) + ")" : ""));
  }
  Profile p{spec.on, static_cast<std::size_t>(spec.vehicle) - 1, {}, {}};
  std::string line;
  std::vector<double> v;
  bool header = false;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (const std::size_t bad = parse_row(line, v)) {
      if (p.t.empty() && number == 1) {  // a header row
        header = true;
        continue;
      }
      // The line itself is not echoed: the file may be anything the user can name (a
      // terminal's escape sequences, a line of another program's data).
      throw SpecError(key, where + "expected 4 numbers t, F_x, F_y, F_z; cell " +
                               std::to_string(bad) + " is not a number");
    }
    if (v.size() != 4)
      throw SpecError(
          key, where + "expected 4 numbers t, F_x, F_y, F_z, found " + std::to_string(v.size()));
    for (double x : v)
      if (!std::isfinite(x)) throw SpecError(key, where + "every number must be finite");
    if (!p.t.empty() && !(v[0] > p.t.back()))
      throw SpecError(key, where + "times must increase, but t = " + number_text(v[0]) +
                               " follows t = " + number_text(p.t.back()));
    p.t.push_back(v[0]);
    p.F.emplace_back(v[1], v[2], v[3]);
  }
  if (p.t.empty())
    throw SpecError(key, path + ": no rows of t, F_x, F_y, F_z, separated by commas" +
                             (header ? std::string(" (line 1, not such numbers, was taken for "
                                                   "a header)")
                                     : std::string()));
  return p;
}

class ForceProfiles final : public Disturbance {
 public:
  explicit ForceProfiles(std::vector<Profile> p) : profiles_(std::move(p)) {}
  void add(double t, const State&, ExternalForces& F) override {
    for (const Profile& p : profiles_) {
      if (p.on == ForceProfileSpec::Body::payload)
        F.load += p.at(t);
      else
        F.vehicles[p.vehicle] += p.at(t);
    }
  }

 private:
  std::vector<Profile> profiles_;
};

}  // namespace

std::vector<std::string> force_profile_files(const Scenario& s) {
  std::vector<std::string> paths;
  if (!s.has_environment) return paths;
  const std::filesystem::path base =
      s.source.empty() ? std::filesystem::path(".") : std::filesystem::path(s.source).parent_path();
  for (const ForceProfileSpec& f : s.environment.forces) {
    const std::filesystem::path file(f.file);
    paths.push_back((file.is_absolute() ? file : base / file).string());
  }
  return paths;
}

std::unique_ptr<Disturbance> make_force_profiles(const Scenario& s, const Model&) {
  if (!s.has_environment || s.environment.forces.empty()) return nullptr;
  const std::vector<std::string> paths = force_profile_files(s);
  std::vector<Profile> profiles;
  for (std::size_t i = 0; i < s.environment.forces.size(); ++i)
    profiles.push_back(read_profile(s.environment.forces[i], paths[i],
                                    "environment.forces." + std::to_string(i + 1) + ".file"));
  return std::make_unique<ForceProfiles>(std::move(profiles));
}

void describe_force_profiles(Scenario& s, Archive& a) {
  const std::size_t n = s.vehicles.size();
  SectionList list = section_list(s.environment.forces,
                                  [n](ForceProfileSpec& f, Archive& e) { f.describe(e, n); });
  list.entries = "of force profiles (entries starting with '-')";
  list.entry_doc = "a map with a profile's file, and the body it acts on";
  a.sections({.key = "forces",
              .doc = "measured forces from CSV files, on the load or a vehicle",
              .default_doc = "none"},
             list);
}

}  // namespace multilift

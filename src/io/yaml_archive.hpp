#pragma once
// Reads a spec from a YAML map through its describe(): each value checked as it is
// read, unknown keys rejected with the closest known one, and every message located
// at file, line and key (yaml_reader.hpp).
#include <yaml-cpp/yaml.h>

#include <string>

#include "multilift/spec/archive.hpp"
#include "yaml_reader.hpp"

namespace multilift::detail {

class YamlArchive final : public Archive {
 public:
  // `map`: the section's node; `path`: its key path ("" at the root).
  YamlArchive(const Reader& r, YAML::Node map, std::string path);

  void number(const Field& f, double& v, Bound bound) override;
  void vector(const Field& f, Vec3& v) override;
  void unit_vector(const Field& f, Vec3& v, const char* symbol) override;
  void direction(const Field& f, Vec3& v, const char* symbol) override;
  void inertia(const Field& f, Mat3& v) override;
  void rotation(const Field& f, Mat3& v) override;
  void boolean(const Field& f, bool& v) override;
  void text(const Field& f, std::string& v) override;
  void choice(const Field& f, std::string& v, const std::vector<std::string>& names,
              const char* noun) override;
  void numbers_per_vehicle(const Field& f, std::vector<double>& v, std::size_t n,
                           const char* entries) override;
  void numbers(const Field& f, std::vector<double>& v) override;
  void vectors(const Field& f, std::vector<Vec3>& v) override;
  void vectors_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t n,
                           const char* entries) override;
  void directions_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t n,
                              const char* symbol) override;
  void booleans_per_vehicle(const Field& f, std::vector<bool>& v, std::size_t n,
                            const char* entries) override;
  void unit_vectors_per_vehicle(const Field& f, std::vector<Vec3>& v, std::size_t n,
                                const char* symbol) override;
  void section(const Field& f, const Describe& fields) override;
  void optional_section(const Field& f, bool& present, const Describe& fields) override;
  void sections(const Field& f, const SectionList& list) override;
  void timed_directions_per_vehicle(const Field& f, std::vector<Vec3>& v,
                                    std::vector<TimedDirections>& timed, std::size_t n,
                                    const char* symbol) override;
  void typed_section(const Field& f, TypedSection& s, const SpecContext& c,
                     const char* noun) override;
  void defaults(const std::function<void()>& set) override;
  void check(const std::function<void()>& check) override;

 private:
  // The value of f, or an undefined node when absent (a required field fails here).
  YAML::Node value(const Field& f) const;
  std::string key(const Field& f) const { return child_path(path_, f.key); }

  const Reader& r_;
  YAML::Node map_;
  std::string path_;
};

}  // namespace multilift::detail

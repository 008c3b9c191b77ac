#pragma once
// Writes a spec's resolved values as JSON, with its keys, through its describe(): the
// resolved scenario of summary.json and `multilift validate`, loadable again.
#include <cmath>

#include <nlohmann/json.hpp>

#include "multilift/spec/archive.hpp"

namespace multilift::detail {

using nlohmann::ordered_json;

ordered_json json_of(const Vec3& v);
ordered_json json_rows(const Mat3& M);

class JsonArchive final : public Archive {
 public:
  explicit JsonArchive(ordered_json& out) : out_(out) {}

  // NaN is a number's "off" (termination's bounds), its default: left out, as it reads
  // back, where JSON's null would not.
  void number(const Field& f, double& v, const NumberRule&) override {
    if (!std::isnan(v)) out_[f.key] = v;
  }
  void boolean(const Field& f, bool& v) override { out_[f.key] = v; }
  void text(const Field& f, std::string& v, const TextRule& rule) override;
  void choice(const Field& f, std::string& v, const std::vector<std::string>&,
              const char*) override {
    out_[f.key] = v;
  }
  void vector(const Field& f, Vec3& v, const VectorRule&) override { out_[f.key] = json_of(v); }
  void matrix(const Field& f, Mat3& v, const MatrixRule&) override { out_[f.key] = json_rows(v); }
  void numbers(const Field& f, std::vector<double>& v, const Count&, const NumberRule&) override {
    out_[f.key] = v;
  }
  void vectors(const Field& f, std::vector<Vec3>& v, const Count&, const VectorRule&) override;
  void booleans(const Field& f, std::vector<bool>& v, const Count& count) override;
  void texts(const Field& f, std::vector<std::string>& v, const Count&,
             const TextRule& rule) override;
  void one_of(const Field& f, const Describe& fields) override { section(f, fields); }
  void entries(const Field& f, const Entries& e) override;
  void section(const Field& f, const Describe& fields) override;
  void optional_section(const Field& f, bool& present, const Describe& fields) override {
    if (present) section(f, fields);
  }
  void sections(const Field& f, const SectionList& list) override;
  void typed_section(const Field& f, TypedSection& s, const SpecContext& c,
                     const char* noun) override;

 private:
  ordered_json& out_;
};

}  // namespace multilift::detail

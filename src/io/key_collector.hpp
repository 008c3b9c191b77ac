#pragma once
// The keys a describe() lists, with their documentation: for unknown-key messages
// (did you mean ...?), Python's key lists and the key reference.
#include <string>
#include <vector>

#include "multilift/spec/archive.hpp"

namespace multilift::detail {

struct FieldInfo {
  std::string key, doc, unit;
  bool required = false;
  std::string kind;  // as Python's Scenario.fields() gives it: "number", "unit vector", ...
};

class KeyCollector final : public ForwardingArchive {
 public:
  std::vector<FieldInfo> fields;
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const FieldInfo& f : fields) k.push_back(f.key);
    return k;
  }

 protected:
  void leaf(const Field& f, const char* kind) override {
    fields.push_back({f.key, f.doc, f.unit, f.required, kind});
  }
};

// The keys of a describe function.
inline std::vector<std::string> keys_of(const Describe& d) {
  KeyCollector k;
  d(k);
  return k.keys();
}

}  // namespace multilift::detail

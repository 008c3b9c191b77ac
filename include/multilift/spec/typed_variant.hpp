#pragma once
// TypedSection for a std::variant whose alternatives are the types of a section: each
// alternative T declares
//   static constexpr const char* type_name;   // its `type` in scenario files
//   static constexpr const char* type_doc;    // one line for the key reference
//   void describe(Archive&, const SpecContext&);
// and optionally `static T defaults(const SpecContext&)` (otherwise T{}). The list of
// alternatives is then the registry of that extension point (docs/architecture.md).
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "multilift/spec/archive.hpp"

namespace multilift {

template <class T>
T default_of(const SpecContext& c) {
  if constexpr (requires { T::defaults(c); }) {
    return T::defaults(c);
  } else {
    (void)c;
    return T{};
  }
}

// The `type` name of the alternative a variant holds.
template <class... Ts>
std::string type_name_of(const std::variant<Ts...>& v) {
  return std::visit([](const auto& s) { return std::string(std::decay_t<decltype(s)>::type_name); },
                    v);
}

template <class V>
class TypedVariant;

template <class... Ts>
class TypedVariant<std::variant<Ts...>> final : public TypedSection {
 public:
  explicit TypedVariant(std::variant<Ts...>& v) : v_(v) {}

  std::vector<std::string> types() const override { return {Ts::type_name...}; }
  std::string doc_of(const std::string& type) const override {
    std::string doc;
    (void)((type == Ts::type_name ? (doc = Ts::type_doc, true) : false) || ...);
    return doc;
  }
  std::string type() const override { return type_name_of(v_); }
  void reset(const std::string& type, const SpecContext& c) override {
    (void)((type == Ts::type_name ? (v_ = default_of<Ts>(c), true) : false) || ...);
  }
  void describe(Archive& a, const SpecContext& c) override {
    std::visit([&](auto& s) { s.describe(a, c); }, v_);
  }
  void describe_type(const std::string& type, Archive& a) const override {
    const SpecContext unknown;
    (void)((type == Ts::type_name ? (describe_default<Ts>(a, unknown), true) : false) || ...);
  }

 private:
  template <class T>
  static void describe_default(Archive& a, const SpecContext& c) {
    T value = default_of<T>(c);
    value.describe(a, c);
  }
  std::variant<Ts...>& v_;
};

}  // namespace multilift

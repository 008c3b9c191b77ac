// Desired trajectories: values and derivatives to order 6 against closed forms and
// against central differences of the next lower derivative.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "multilift/reference/reference_spec.hpp"
#include "multilift/spec/typed_variant.hpp"

using namespace multilift;

TEST(Reference, PaperTrajectoryIsAsPrinted) {
  const auto r = paper_reference();
  for (double t : {0.0, 0.7, 3.2, 9.9}) {
    const Vec3 expected = 0.8 * Vec3(std::sin(2 * t), 0.1 * t, 0.5 * std::cos(t));
    EXPECT_LT((r->position(t) - expected).norm(), 1e-15);
    Vec3 d[7];
    r->evaluate(t, 6, d);
    // d⁶/dt⁶: 0.8·(-64 sin 2t, 0, -0.5 cos t)
    EXPECT_LT((d[6] - 0.8 * Vec3(-64 * std::sin(2 * t), 0, -0.5 * std::cos(t))).norm(), 1e-13);
    EXPECT_LT((d[1] - 0.8 * Vec3(2 * std::cos(2 * t), 0.1, -0.5 * std::sin(t))).norm(), 1e-15);
  }
}

namespace {

// 4th-order central differences with Δ = 1e-3: truncation ~Δ⁴|y⁽ᵏ⁺⁵⁾|/30 ≈ 1e-12
// for frequencies up to 3 rad/s, rounding ~ε|y⁽ᵏ⁾|/Δ ≈ 1e-12.
void expect_consistent_derivatives(const Reference& r, const std::string& what,
                                   std::initializer_list<double> instants = {0.0, 1.3, 7.1},
                                   double tolerance = 1e-9) {
  const double delta = 1e-3;
  for (double t : instants) {
    Vec3 at[5][7];
    for (int j = 0; j < 5; ++j) r.evaluate(t + (j - 2) * delta, 6, at[j]);
    for (int k = 0; k < 6; ++k) {
      const Vec3 fd = (at[0][k] - 8.0 * at[1][k] + 8.0 * at[3][k] - at[4][k]) / (12.0 * delta);
      EXPECT_LT((fd - at[2][k + 1]).norm(), tolerance * (1.0 + at[2][k + 1].norm()))
          << what << ", order " << k + 1 << ", t = " << t;
    }
  }
}

template <class... Ts>
void for_each_type(std::variant<Ts...>*, auto f) {
  (f(Ts::example(), Ts::type_name), ...);
}

}  // namespace

TEST(Reference, EachDerivativeIsTheRateOfTheOneBelow) {
  std::array<std::vector<SinusoidTerm>, 3> terms;
  terms[0] = {{0.3, 1.5, 0.2}, {0.1, 3.0, -1.0}};
  terms[1] = {{0.5, 0.7, 2.0}};
  terms[2] = {{0.2, 2.5, 0.0}};
  const SinusoidReference r(Vec3(1, -2, 0.5), Vec3(0.1, 0.2, -0.3), terms);
  expect_consistent_derivatives(r, "sinusoids");
  EXPECT_LT((r.position(0.0) -
             Vec3(1 + 0.3 * std::sin(0.2) + 0.1 * std::sin(-1.0), -2 + 0.5 * std::sin(2.0), 0.5))
                .norm(),
            1e-15);
}

TEST(Reference, EveryRegisteredTypeHasConsistentDerivatives) {
  // Each type of the registry (the alternatives of ReferenceSpec) with its example.
  std::size_t types = 0;
  for_each_type(static_cast<ReferenceSpec*>(nullptr), [&](const auto& spec, const char* name) {
    const ReferenceSpec s = spec;
    EXPECT_EQ(type_name_of(s), name);
    // The references that start from rest are C⁶ only at t = 0 (and at their knots,
    // none of them near 0.2, 1.3 or 7.1 in the examples): the stencil must not straddle.
    // Their ramps and spline pieces have derivatives beyond the 6th of 1e3 to 1e5, so the
    // stencil's truncation Δ⁴|y⁽ᵏ⁺⁵⁾|/30 reaches 1e-9 of |y⁽ᵏ⁾|: they are held to the
    // 1e-6 of test_trajectories.cpp, which checks them at 400 instants each.
    const std::string n = name;
    if (n == "hover" || n == "paper" || n == "sinusoids")
      expect_consistent_derivatives(*make_reference(s), name);
    else
      expect_consistent_derivatives(*make_reference(s), name, {0.2, 1.3, 7.1}, 1e-6);
    ++types;
  });
  EXPECT_EQ(types, std::variant_size_v<ReferenceSpec>);
}

TEST(Reference, HoverHasNoMotion) {
  const HoverReference r(Vec3(1, 2, 3));
  Vec3 d[7];
  r.evaluate(5.0, 6, d);
  EXPECT_EQ(d[0], Vec3(1, 2, 3));
  for (int k = 1; k <= 6; ++k) EXPECT_EQ(d[k], Vec3::Zero());
}

// The controller's estimates: a wrong payload mass leaves a steady offset in hover,
// which must be the one derived in docs/model.md §10. The derivation is implemented
// here on its own, from the static balance of the load and each vehicle, and compared
// with long closed-loop runs of the full and the simplified model.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <string>

#include "multilift/geometry/so3.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {
namespace {

const double g = 9.81, m_y = 0.4, m_i = 0.755, k_y = 12.0, k_q = 16.0;
const double lengths[4] = {0.6, 0.8, 0.6, 1.0};

std::string hover_scenario(const std::string& formation, const std::string& model,
                           double believed_payload) {
  std::string s =
      "name: estimates\nduration: 30\nintegrator: {method: rkmk4, step: 2.0e-3}\n"
      "log: {every: 30}\npayload: {mass: 0.4, position: [0.05, -0.02, 0.03]}\n"
      "reference: {type: hover, point: [0, 0, 0]}\nvehicles:\n";
  for (int i = 0; i < 4; ++i)
    s += "  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: " +
         std::to_string(lengths[i]) + ", link_direction: {theta: " + std::to_string(90 * i - 90) +
         ", phi: 30}}\n";
  s += "controller:\n  type: " + formation + "\n  model: " + model +
       "\n  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}\n"
       "  estimates: {payload_mass: " +
       std::to_string(believed_payload) + "}\n  formation:\n";
  for (int i = 0; i < 4; ++i)
    s += "    - {theta: " + std::to_string(formation == "relative" ? 90 * i : 90 * i - 90) +
         ", phi: 30}\n";
  if (formation == "relative") s += "  heading: [0, -1, 0]\n";
  return s;
}

Vec3 spherical(double theta_deg, double phi_deg) {
  const double t = theta_deg * M_PI / 180.0, p = phi_deg * M_PI / 180.0;
  return {std::cos(t) * std::sin(p), std::sin(t) * std::sin(p), std::cos(p)};
}

// The steady state of docs/model.md §10 for the inertial formation, whose q_id are
// given: with M̂_q = m̂_y I + Σ m_i q_i q_iᵀ and a = (m̂_y - m_y) g M̂_q⁻¹ e3, each link
// settles at q_i ∥ q_id - a/(k_q l_i), and the load at e_y = -a/k_y. A fixed point in
// the links (M̂_q depends on them), which contracts by ~|a|/(k_q l) ≈ 1e-2 per pass.
Vec3 predicted_offset(double mh) {
  Vec3 q[4], q_d[4];
  for (int i = 0; i < 4; ++i) q[i] = q_d[i] = spherical(90 * i - 90, 30);
  Vec3 a = Vec3::Zero();
  for (int iter = 0; iter < 50; ++iter) {
    Mat3 Mq = mh * Mat3::Identity();
    for (const Vec3& qi : q) Mq += m_i * qi * qi.transpose();
    a = (mh - m_y) * g * Mq.inverse() * e3;
    for (int i = 0; i < 4; ++i) q[i] = (q_d[i] - a / (k_q * lengths[i])).normalized();
  }
  return -a / k_y;
}

Vec3 measured_offset(const std::string& formation, const std::string& model,
                     const std::string& feedforward, double mh) {
  std::string yaml = hover_scenario(formation, model, mh);
  yaml += "  feedforward: " + feedforward + "\n";
  Simulator sim(parse_scenario(yaml, "<estimates>"));
  EXPECT_TRUE(sim.run()) << sim.error();
  return sim.state().y();
}

void expect_offset(const std::string& model, const std::string& feedforward, double mh) {
  const Vec3 predicted = predicted_offset(mh);
  const Vec3 measured = measured_offset("inertial", model, feedforward, mh);
  // The offset is of order (g/k_y)·20 % ≈ 0.03 m; after 30 s the transients have
  // decayed far below 1e-6 m (the slowest closed-loop mode decays like e^{-2.5 t}), so
  // 1e-6 m tests the formula, not the run's length.
  EXPECT_LT((measured - predicted).norm(), 1e-6)
      << model << " m̂_y = " << mh << ": measured " << measured.transpose() << ", predicted "
      << predicted.transpose();
  EXPECT_GT(predicted.norm(), 0.02);  // the offset is there to be measured
  ::testing::Test::RecordProperty(
      model + "_" + feedforward + "_" + std::to_string(mh),
      std::to_string(predicted.z()) + " m, off by " + sci_text((measured - predicted).norm()));
}

TEST(Estimates, WrongPayloadMassGivesTheDerivedHoverOffset) {
  // Where the law has no feedforward that could anticipate motion: the simplified
  // model with the inertial formation (constant q_id, so ω_id = 0), and the full model
  // with feedforward none (Ω_c, Ω̇_c dropped, so R_i settles exactly at R_ci).
  for (const double mh : {0.32, 0.5}) {
    expect_offset("simplified", "exact", mh);
    expect_offset("full", "none", mh);
  }
}

TEST(Estimates, TheFeedforwardOfTheBelievedLoopMovesTheOffset) {
  // With exact feedforward the law differentiates the closed loop it believes, in
  // which the load is not at rest (ÿ = g e3 + Σμ_i/m̂_y ≠ 0): the full model then
  // tilts R_i away from R_ci, and the relative formation turns q_id. The offset is
  // then not the formula's; docs/model.md §10 gives the measured figures. This test
  // keeps them honest: the differences are real and of the size stated there.
  const Vec3 predicted = predicted_offset(0.32);
  const double full = (measured_offset("inertial", "full", "exact", 0.32) - predicted).norm();
  const double relative =
      (measured_offset("relative", "simplified", "exact", 0.32) - predicted).norm();
  EXPECT_GT(full, 1e-3);
  EXPECT_LT(full, 5e-3);
  EXPECT_GT(relative, 5e-3);
  EXPECT_LT(relative, 2e-2);
  ::testing::Test::RecordProperty("inertial_full_exact", std::to_string(full));
  ::testing::Test::RecordProperty("relative_simplified_exact", std::to_string(relative));
}

TEST(Estimates, TheTrueValuesGiveTheSameRunAsNoEstimates) {
  std::string with = hover_scenario("relative", "full", m_y);
  std::string without = with;
  without.erase(without.find("  estimates:"), std::string("  estimates: {payload_mass: ").size() +
                                                  std::to_string(m_y).size() + 2);
  Simulator a(parse_scenario(with, "<a>")), b(parse_scenario(without, "<b>"));
  a.step(500);
  b.step(500);
  for (std::size_t k = 0; k < a.state().space().coordinates(); ++k)
    ASSERT_EQ(a.state().data()[k], b.state().data()[k]);
}

}  // namespace
}  // namespace multilift

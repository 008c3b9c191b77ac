// controller.allocation: qp of the rigid-body controller (docs/model.md §19): with no
// inequality active it is the minimum-norm distribution (16.4); every update's solution
// meets the QP's optimality conditions; the Taylor coefficients the KKT sensitivity
// (19.9) gives are the derivatives of the QP's solution where the active set holds, and
// the law's feedforward built on them matches finite differences along its closed loop;
// tension.min keeps the desired link forces taut where the minimum-norm ones dip below it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "../src/control/force_allocation.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/reference/reference.hpp"
#include "allocation_box.hpp"
#include "rigid_start.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;
using detail::ForceAllocation;

namespace {

// The bounds of the runs where the QP binds: a least upward link force T_min [N] above
// the 1.64 N the minimum-norm forces dip to on the tilted start (1.96 N at hover), and a
// cone [deg] that the 35° those forces lean to at the start would leave.
constexpr double kTmin = 1.7, kAngle = 40.0;


}  // namespace

// With tension.min well below every link's share (0.2 N against the 1.1 N or more the
// minimum-norm forces take along this run) and no cone, no inequality is active and the
// QP's solution is Pᵀ(PPᵀ)⁻¹b itself: the law's outputs agree with those of
// pseudo-inverse at every 20th step of a 3 s run from the tilted start on the paper's
// trajectory. The two differ by the rounding of two ways of computing the same vector
// (ε times the condition of P, about 10, and the jets' amplification up to order 4):
// measured below 1e-13 relative; the bound is 1e-12.
TEST(Allocation, QpWithNoInequalityActiveIsThePseudoInverse) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  GeometricController pinv(model, rigid(false), reference);
  GeometricController qp(model, rigid(true, 0.2), reference);
  ClosedLoop closed(model, pinv);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3;
  ControlOutput a, b;
  double worst = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    if (k % 20 == 0) {
      pinv.compute(k * h, x, a);
      qp.compute(k * h, x, b);
      ASSERT_EQ(b.alloc_active, 0) << k;
      for (std::size_t i = 0; i < 4; ++i) {
        worst = std::max(worst, largest_difference(a.vehicles[i], b.vehicles[i]));
      }
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("largest relative difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

// The QP of every update along a run where it binds (tension.min 1.7 N, a cone of 25°;
// the minimum-norm forces dip to 1.1 N and lean up to 35° here): the optimality
// conditions (1.2) of docs/qp.md, each residual relative to the size of its terms, within
// 1e-9. The law's q_id is −R_0 μ̄_i/|μ̄_i| of that solution (to 1e-12).
TEST(Allocation, EveryUpdateMeetsTheKktConditions) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = rigid(true, kTmin, kAngle);
  GeometricController law(model, c, reference);
  ForceAllocation alloc(attachments(model), c.allocation, {});
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3;
  ControlOutput out;
  int updates = 0, binding = 0, most = 0, softened = 0;
  double worst = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    if (k % 10 == 0) {
      law.compute(k * h, x, out);
      alloc.solve(x.R0(), wrench(x, out));
      const Eigen::VectorXd mu_bar = alloc.mu_bar(0);
      softened += alloc.softened();
      worst = std::max(worst, kkt_residual(alloc, mu_bar));
      for (std::size_t i = 0; i < 4; ++i) {
        const Vec3 m = x.R0() * Vec3(mu_bar.segment<3>(3 * i));
        EXPECT_LT((out.vehicles[i].q_d + m.normalized()).norm(), 1e-12) << k << " " << i;
      }
      EXPECT_EQ(out.alloc_active, alloc.active_count()) << k;
      ++updates;
      binding += alloc.active_count() > 0;
      most = std::max(most, alloc.active_count());
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf(
      "%d updates, %d with active inequalities (up to %d), %d softened, largest "
      "residual %.2e\n",
      updates, binding, most, softened, worst);
  EXPECT_GT(binding, updates / 10);  // the constraints bind: the test means something
  EXPECT_LT(worst, 1e-9);
}

// (19.9) against finite differences of the QP's solution. The inputs move along the
// Taylor polynomials of a trajectory: R_0(τ) = Σ_k R_0 Ω̂^k τ^k/k! (R_0 e^{τΩ̂} to order
// 4, Ω from the run's state) and b(τ) = Σ_k b_k τ^k with b_0 the run's wrench and b_1…b_4
// fixed smooth rates; the QP is the same function of any rows, orthonormal or not. At a
// shifted point τ = s the inputs' coefficients are those of the polynomials re-expanded
// about s, so the allocation gives μ̄ and its coefficients there as well; k c_k(0) is
// compared with the 4th-order central difference of c_{k−1} (step Δ = 1e-3: truncation
// Δ⁴ c⁽⁵⁾/30 ≈ 1e-14 and rounding 1e-16/Δ ≈ 1e-13, both far below the bound 1e-6
// relative), for k = 1, 2, 3, at points of a run where inequalities are active and the
// active set is the same at the five points.
TEST(Allocation, SensitivityDerivativesMatchFiniteDifferences) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = rigid(true, kTmin, kAngle);
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3, delta = 2e-4;
  constexpr int K = ForceAllocation::max_order;
  ControlOutput out;
  int checked = 0;
  double worst = 0.0;
  for (int step = 0; step <= 4000; ++step) {
    if (step % 20 == 0) {
      law.compute(step * h, x, out);
      std::array<Mat3, K + 1> R;
      std::array<ForceAllocation::Vec6, K + 1> b;
      Mat3 W = hat(x.Omega0());
      R[0] = x.R0();
      for (int k = 1; k <= K; ++k) R[k] = R[k - 1] * W / k;
      b[0] = wrench(x, out);
      for (int k = 1; k <= K; ++k)
        for (int r = 0; r < 6; ++r) b[k](r) = std::sin(0.7 * r + k) * (r < 3 ? 2.0 : 0.3) / k;
      // μ̄'s coefficients 0..3 at τ = s.
      const auto at = [&](double s, std::vector<int>& active) {
        const std::array<Mat3, K + 1> Rs = shifted(R, s);
        const std::array<ForceAllocation::Vec6, K + 1> bs = shifted(b, s);
        ForceAllocation alloc(attachments(model), c.allocation, {});
        alloc.solve(Rs[0], bs[0]);
        for (int k = 1; k <= K; ++k) alloc.derive(k, Rs[k], bs[k]);
        active = alloc.active();
        std::sort(active.begin(), active.end());
        std::array<Eigen::VectorXd, 4> cs;
        for (int k = 0; k < 4; ++k) cs[k] = alloc.mu_bar(k);
        return cs;
      };
      const double e = coefficient_differences(at, delta);
      if (e >= 0.0) worst = std::max(worst, e), ++checked;
    }
    integ->step(step * h, h, x, closed);
  }
  std::printf("%d points checked, largest relative difference %.2e\n", checked, worst);
  EXPECT_GE(checked, 5);
  EXPECT_LT(worst, 1e-6);
}

// The law's feedforward with the QP in the loop: ω_id, ω̇_id, Ω_ci, Ω̇_ci against 4th-order
// central differences of q_id, ω_id, R_ci, Ω_ci along the law's own closed loop (the
// simplified model, as RigidBodyControl.FeedforwardMatchesFiniteDifferencesAlongTheClosedLoop
// does for (16.4)), at the instants t0 = 0.1, 0.2, … 3.5 s where the active set (tension.min
// 1.9 N binding on one to three links) is the same at every step of t0 ± 5 ms (19.9 is
// exact on a fixed active set). The loop moves fast while a bound binds, most just after
// one starts to: at 3.2 s the differences' truncation, which falls as Δ⁴ (measured: 3.9e-6,
// 2.5e-7, 1.5e-8 at Δ = 2e-4, 1e-4, 5e-5 s), is the largest error. So Δ = 1e-4 s, the loop
// integrated at h = 5e-5 s (rkmk4's error, which the differences divide by Δ, then stays
// below the truncation; at h = 1e-4 s and Δ = 2e-4 s it left 1e-6); the bound is 1e-6.
// Later this loop heads for infeasibility: at 3.8 s all four links sit at T_min with
// multipliers of 1.7e5 and more, the KKT system is nearly singular, and the differences'
// rounding, amplified by it, grows as Δ shrinks (3.2e-7 at Δ = 2e-4 s, 2.7e-6 at 1e-4 s):
// not a check of (19.9), so the instants stop at 3.5 s.
TEST(Allocation, FeedforwardMatchesFiniteDifferencesOnAFixedActiveSet) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig c = rigid(true, 1.9);
  c.model = AttitudeModel::simplified;
  c.b1_rate = -0.4;
  ControllerConfig c_full = c;
  c_full.model = AttitudeModel::full;
  const int per_delta = 2, window = 100;  // steps: Δ = 1e-4 s, ± 5 ms
  const double h = 5e-5, delta = per_delta * h;
  GeometricController loop(model, c, reference);
  GeometricController full(model, c_full, reference);
  int checked = 0;
  double worst = 0.0;
  const auto active_set = [&](const State& x, const ControlOutput& o) {
    ForceAllocation alloc(attachments(model), c.allocation, {});
    alloc.solve(x.R0(), wrench(x, o));
    std::vector<int> set = alloc.active();
    std::sort(set.begin(), set.end());
    return set;
  };
  around_instants(model, loop, full, tilted_start(model), h, per_delta, window,
                  static_cast<int>(std::lround(0.1 / h)), 35, active_set,
                  [&](const std::vector<ControlOutput>& out, bool same, const std::vector<int>& set) {
                    if (!same || set.empty()) return;
                    ++checked;
                    for (std::size_t i = 0; i < 4; ++i)
                      worst = std::max(worst, feedforward_differences(out, i, delta).largest());
                  });
  std::printf("%d instants checked, largest relative difference %.2e\n", checked, worst);
  EXPECT_GE(checked, 10);
  EXPECT_LT(worst, 1e-6);
}

// tension.min against the minimum-norm distribution on the same run (the full model,
// vehicles with attitude): the desired link forces μ_id = R_0 μ̄_i of pseudo-inverse,
// Pᵀ(PPᵀ)⁻¹b (16.4), ask some link for less than 1.7 N of upward force; with qp and
// tension.min 1.7 N every −e3·μ_id ≥ 1.7 N to the solver's feasibility tolerance (1e-12
// relative; bound 1e-6 N), and the law flies along those forces (q_id to 1e-12).
TEST(Allocation, TensionMinKeepsTheDesiredLinksTaut) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig qp_config = rigid(true, kTmin);
  double lowest[2] = {1e300, 1e300};
  for (int qp = 0; qp < 2; ++qp) {
    GeometricController law(model, qp == 1 ? qp_config : rigid(false), reference);
    ForceAllocation alloc(attachments(model), qp_config.allocation, {});
    const Eigen::MatrixXd P = alloc.Ce();
    const Eigen::MatrixXd pinv = P.transpose() * (P * P.transpose()).inverse();
    ClosedLoop closed(model, law);
    auto integ = make_integrator("rkmk4", model.space_ptr());
    State x = tilted_start(model);
    const double h = 1e-3;
    ControlOutput out;
    for (int k = 0; k <= 4000; ++k) {
      if (k % 10 == 0) {
        law.compute(k * h, x, out);
        alloc.solve(x.R0(), wrench(x, out));
        const Eigen::VectorXd mu_bar =
            qp == 1 ? Eigen::VectorXd(alloc.mu_bar(0)) : Eigen::VectorXd(pinv * wrench(x, out));
        for (std::size_t i = 0; i < 4; ++i) {
          const Vec3 m = x.R0() * Vec3(mu_bar.segment<3>(3 * i));
          lowest[qp] = std::min(lowest[qp], -e3.dot(m));
          EXPECT_LT((out.vehicles[i].q_d + m.normalized()).norm(), 1e-12) << qp << " " << k;
        }
      }
      integ->step(k * h, h, x, closed);
    }
  }
  std::printf("least upward link force: pseudo-inverse %.4f N, qp %.4f N\n", lowest[0], lowest[1]);
  EXPECT_LT(lowest[0], kTmin - 0.05);
  EXPECT_GE(lowest[1], kTmin - 1e-6);
}

// smoothing s (19.1): with no inequality active the minimiser of |μ̄|² + s|μ̄ − μ̄_prev|²
// on P μ̄ = b is the minimum-norm solution plus s/(1 + s) of μ̄_prev's part in the null
// space of P, μ̄ = P⁺b + s/(1 + s) (I − P⁺P) μ̄_prev, P⁺ = Pᵀ(PPᵀ)⁻¹; the second solve
// takes the first's solution as μ̄_prev, which tension.min 1.5 N made leave the
// minimum-norm one (a strong roll moment), where the second's wrench binds nothing. Two
// ways of computing one vector: 1e-12.
TEST(Allocation, SmoothingPullsTowardThePreviousSolutionInTheNullSpace) {
  const Model model = box();
  AllocationConfig c;
  c.method = AllocationMethod::qp;
  c.smoothing = 3.0;
  c.tension_min = 1.5;
  ForceAllocation alloc(attachments(model), c, {});
  const Mat3 R = exp_so3(Vec3(0.1, -0.2, 0.3));
  ForceAllocation::Vec6 b1, b2;
  b1 << 0.5, -0.3, -8.0, 0.6, -0.02, 0.1;
  b2 << -0.4, 0.6, -7.5, -0.08, 0.04, -0.2;
  alloc.solve(R, b1);
  ASSERT_GT(alloc.active_count(), 0);
  const Eigen::VectorXd prev = alloc.mu_bar(0);
  alloc.solve(R, b2);
  ASSERT_EQ(alloc.active_count(), 0);
  const Eigen::MatrixXd P = alloc.Ce();
  const Eigen::MatrixXd pinv = P.transpose() * (P * P.transpose()).inverse();
  const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(12, 12) - pinv * P;
  const Eigen::VectorXd expected = pinv * b2 + (3.0 / 4.0) * N * prev;
  EXPECT_LT((alloc.mu_bar(0) - expected).norm() / expected.norm(), 1e-12);
  // The previous solution is not the minimum-norm one here: the term means something.
  EXPECT_GT((N * prev).norm(), 1e-3);
}

// (19.4) a vehicle's rotors: its link's upward component stays within the thrust left
// after its weight, and a tension.min above that is refused naming the key.
TEST(Allocation, RotorThrustCapsTheUpwardComponent) {
  const Model model = box();
  AllocationConfig c;
  c.method = AllocationMethod::qp;
  c.tension_min = 0.5;
  // Vehicle 1 may give 2.0 N. Unbounded, it would take 2.825 N of a 10 N lift with this
  // moment (the vertical forces alone make roll and pitch here, the attachments all
  // 0.1 m above the centre; f_3 = f_1 − 0.65 N, so the cap leaves f_3 = 1.35 N ≥ T_min).
  const double none = std::numeric_limits<double>::infinity();
  ForceAllocation alloc(attachments(model), c, {2.0, none, none, none});
  ForceAllocation::Vec6 b;
  b << 0.0, 0.0, -10.0, -0.2, 0.2, 0.0;  // up 10 N (e3 down), loading vehicle 1's corner
  alloc.solve(Mat3::Identity(), b);
  ASSERT_FALSE(alloc.softened());
  const double up1 = -alloc.mu_bar(0)(2);
  std::printf("vehicle 1's upward component %.6f N\n", up1);
  EXPECT_NEAR(up1, 2.0, 1e-12);  // at the cap: the bound binds
  EXPECT_GE(alloc.active_count(), 1);
  try {
    ForceAllocation refused(attachments(model), c, {0.4, none, none, none});
    ADD_FAILURE() << "tension.min above the rotors' ceiling accepted";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "controller.allocation.tension.min");
  }
}

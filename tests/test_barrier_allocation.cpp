// controller.allocation.barrier of the rigid-body controller (docs/model.md §19,
// (19.10)–(19.15)): the barrier's solution meets its optimality conditions strictly
// inside every bound; it tends to the QP's as τ → 0, at the rate O(τ); its Taylor
// coefficients by the implicit function theorem (19.13) are its derivatives, and the
// law's feedforward built on them matches finite differences along its closed loop at
// any instant, bounds starting and stopping to bind included; far from every bound it is
// the minimum-norm distribution plus the barrier's first-order pull.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../src/control/barrier_allocation.hpp"
#include "allocation_box.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/reference/reference.hpp"
#include "rigid_start.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;
using detail::BarrierAllocation;
using detail::ForceAllocation;

namespace {

// The bounds of test_allocation.cpp's binding runs (T_min 1.7 N above the 1.64 N the
// minimum-norm forces dip to, a cone of 40°), and a barrier weight τ [N²] whose smoothing
// width √(τ/2) = 0.07 N is small against the link forces (about 2 N).
constexpr double kTmin = 1.7, kAngle = 40.0, kTau = 1e-2;

ControllerConfig barrier(double tension_min, double max_angle, double tau) {
  ControllerConfig c = rigid(true, tension_min, max_angle);
  c.allocation.barrier = tau;
  return c;
}

// The wrench's and R_0's Taylor polynomials at a state, as in
// Allocation.SensitivityDerivativesMatchFiniteDifferences: R_0 e^{sΩ̂} to order 4 and
// fixed smooth rates of the wrench, re-expanded about s.
struct Polynomials {
  static constexpr int K = ForceAllocation::max_order;
  std::array<Mat3, K + 1> R;
  std::array<ForceAllocation::Vec6, K + 1> b;
  Polynomials(const State& x, const ForceAllocation::Vec6& b0) {
    const Mat3 W = hat(x.Omega0());
    R[0] = x.R0();
    for (int k = 1; k <= K; ++k) R[k] = R[k - 1] * W / k;
    b[0] = b0;
    for (int k = 1; k <= K; ++k)
      for (int r = 0; r < 6; ++r) b[k](r) = std::sin(0.7 * r + k) * (r < 3 ? 2.0 : 0.3) / k;
  }
  template <class Allocation>
  void at(double s, Allocation& alloc) const {
    std::array<Mat3, K + 1> Rs;
    std::array<ForceAllocation::Vec6, K + 1> bs;
    for (int k = 0; k <= K; ++k) {
      Rs[k].setZero();
      bs[k].setZero();
      for (int m = k; m <= K; ++m) {
        double binom = 1.0;
        for (int j = 1; j <= k; ++j) binom = binom * (m - k + j) / j;
        const double f = binom * std::pow(s, m - k);
        Rs[k] += f * R[m];
        bs[k] += f * b[m];
      }
    }
    alloc.solve(Rs[0], bs[0]);
    for (int k = 1; k <= K; ++k) alloc.derive(k, Rs[k], bs[k]);
  }
};

}  // namespace

// Along a run from the tilted start where the bounds bind (T_min 1.7 N, cone 40°), at
// every 10th step: the conditions (19.11) of the barrier problem, stationarity
// G μ̄ + a − Pᵀλ − Σ_j (τ/(2 r_j)) c_j = 0 relative to the size of its terms and
// P μ̄ = b relative to |b|, within 1e-9 (Newton stops at 1e-12; the bound leaves room
// for nothing but rounding); every slack r_j > 0 (strictly inside); and the law's q_id
// is −R_0 μ̄_i/|μ̄_i| of that solution (the same computation: 1e-12).
TEST(BarrierAllocation, MeetsItsOptimalityConditionsStrictlyInsideTheBounds) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = barrier(kTmin, kAngle, kTau);
  GeometricController law(model, c, reference);
  BarrierAllocation alloc(attachments(model), c.allocation, {});
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3;
  ControlOutput out;
  int updates = 0, binding = 0;
  double worst = 0.0, least_slack = 1e300;
  for (int k = 0; k <= 4000; ++k) {
    if (k % 10 == 0) {
      law.compute(k * h, x, out);
      const ForceAllocation::Vec6 b = wrench(x, out);
      alloc.solve(x.R0(), b);
      const BarrierCheck check = barrier_check(alloc, b, x.R0(), out, [](int) { return true; });
      alloc.qp().solve(x.R0(), b);
      binding += alloc.qp().active_count() > 0;
      least_slack = std::min(least_slack, check.least_slack);
      worst = std::max(worst, check.residual);
      EXPECT_EQ(check.outside, 0) << k;
      EXPECT_LT(check.q_d, 1e-12) << k;
      ++updates;
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("%d updates, %d where the QP binds; largest residual %.2e, least slack %.3e N\n",
              updates, binding, worst, least_slack);
  EXPECT_GT(binding, updates / 10);  // the bounds bind: the test means something
  EXPECT_LT(worst, 1e-9);
}

// The distance to the QP's solution, d(τ) = |μ̄_τ − μ̄_QP|, at states of the binding run
// where m, the least multiplier of an active inequality and the least slack of the
// others, is at least 0.1 N (strict complementarity, every inactive bound clear): there
// the barrier leaves each active bound at a slack τ/(2μ_j)(1 + O(τ/m²)), and (19.15)
// d(τ) = τ D (1 + O(τ/m²)). Two checks of the order:
//  - the slope of log d against log τ by least squares over τ = 1e-2, 1e-3, 1e-4,
//    1e-5 N², within 0.12 of 1: at τ = 1e-2, τ/m² is up to 1 and the second-order term
//    pulls the fit below 1 (measured 0.90 to 0.99);
//  - the local order log₁₀(d(1e-4)/d(1e-5)) within 2·1e-4/m² of 1: the second-order
//    term moves it by C τ/(m² ln 10), measured C/ln 10 ≈ 0.9, so the bound is more than
//    twice what it leaves. Rounding (1e-15 of |μ̄| against d ≥ 1e-7) is far below both.
TEST(BarrierAllocation, DistanceToTheQpIsOfOrderTau) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = rigid(true, kTmin, kAngle);
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3;
  const double taus[4] = {1e-2, 1e-3, 1e-4, 1e-5};
  ControlOutput out;
  int checked = 0;
  double worst = 0.0, worst_last = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    if (k % 20 == 0) {
      law.compute(k * h, x, out);
      const ForceAllocation::Vec6 b = wrench(x, out);
      ForceAllocation qp(attachments(model), c.allocation, {});
      qp.solve(x.R0(), b);
      const double least = complementarity_margin(qp);
      if (!qp.active().empty() && !qp.softened() && least > 0.1) {
        double sx = 0, sy = 0, sxx = 0, sxy = 0, d[4];
        for (int e = 0; e < 4; ++e) {
          AllocationConfig a = c.allocation;
          a.barrier = taus[e];
          BarrierAllocation alloc(attachments(model), a, {});
          alloc.solve(x.R0(), b);
          d[e] = (alloc.mu_bar(0) - qp.mu_bar(0)).norm();
          const double lx = std::log(taus[e]), ly = std::log(d[e]);
          sx += lx;
          sy += ly;
          sxx += lx * lx;
          sxy += lx * ly;
        }
        const double slope = (4 * sxy - sx * sy) / (4 * sxx - sx * sx);
        const double last = std::log10(d[2] / d[3]);
        worst = std::max(worst, std::abs(slope - 1.0));
        worst_last = std::max(worst_last, std::abs(last - 1.0) / (2e-4 / (least * least)));
        ++checked;
      }
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("%d states checked, largest |order - 1| %.3f; last decade's |order - 1| at "
              "most %.2f of its bound\n", checked, worst, worst_last);
  EXPECT_GE(checked, 5);
  EXPECT_LT(worst, 0.12);
  EXPECT_LT(worst_last, 1.0);
}

// (19.13) against finite differences of the barrier's solution along Taylor polynomials
// of R_0 and the wrench (as for the QP's (19.9) in test_allocation.cpp): k c_k(0) against
// the 4th-order central difference of c_{k−1} for k = 1 … 4, at every 20th step of the
// binding run, whatever the QP's active set does there. Near a bound the coefficients
// grow fast with the order (|c_4| reaches 1e7 where |c_1| is 10: the slacks there are
// 1e-3 N and move at the wrench's rates), so the truncation Δ⁴ c⁽⁵⁾/30 needs a short
// step: measured 2.0e-5 at Δ = 2e-4, 6e-8 at Δ = 2e-5, which is taken (rounding,
// 1e-16 |c_{k−1}|/Δ against k|c_k|, stays below 1e-11). The bound is 1e-6 relative.
TEST(BarrierAllocation, DerivativesMatchFiniteDifferences) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = barrier(kTmin, kAngle, kTau);
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3, delta = 2e-5;
  ControlOutput out;
  int checked = 0, binding = 0;
  double worst = 0.0;
  for (int step = 0; step <= 4000; ++step) {
    if (step % 20 == 0) {
      law.compute(step * h, x, out);
      const Polynomials poly(x, wrench(x, out));
      const auto at = [&](double s) {
        BarrierAllocation alloc(attachments(model), c.allocation, {});
        poly.at(s, alloc);
        std::array<Eigen::VectorXd, 5> cs;
        for (int k = 0; k <= 4; ++k) cs[k] = alloc.mu_bar(k);
        binding += s == 0.0 && alloc.active_count() > 0;
        return cs;
      };
      const auto c0 = at(0.0);
      std::array<std::array<Eigen::VectorXd, 5>, 4> around;
      const double shifts[4] = {-2 * delta, -delta, delta, 2 * delta};
      for (int j = 0; j < 4; ++j) around[j] = at(shifts[j]);
      for (int k = 1; k <= 4; ++k) {
        const Eigen::VectorXd fd = central(around[0][k - 1], around[1][k - 1], around[2][k - 1],
                                           around[3][k - 1], delta);
        const double e = (k * c0[k] - fd).norm() / std::max(1.0, fd.norm());
        worst = std::max(worst, e);
      }
      ++checked;
    }
    integ->step(step * h, h, x, closed);
  }
  std::printf("%d points checked (%d near a bound), largest relative difference %.2e\n",
              checked, binding, worst);
  EXPECT_GT(binding, checked / 10);
  EXPECT_LT(worst, 1e-6);
}

// The law's feedforward with the barrier in the loop: ω_id, ω̇_id, Ω_ci, Ω̇_ci against
// 4th-order central differences of q_id, ω_id, R_ci, Ω_ci along the law's own closed loop
// (the simplified model), at every instant t0 = 0.1, 0.2, … 3.5 s, those where the QP's
// active set changes within t0 ± 5 ms included (counted, and some there must be): the
// barrier's solution is smooth, so no instant is left out. Δ = 1e-4 s and h = 5e-5 s as
// in Allocation.FeedforwardMatchesFiniteDifferencesOnAFixedActiveSet, for the same
// reasons (truncation Δ⁴ and rkmk4's error over Δ both below 1e-7); the bound is 1e-6.
TEST(BarrierAllocation, FeedforwardMatchesFiniteDifferencesAtEveryInstant) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig c = barrier(kTmin, 0.0, kTau);
  c.model = AttitudeModel::simplified;
  c.b1_rate = -0.4;
  ControllerConfig c_full = c;
  c_full.model = AttitudeModel::full;
  const int per_delta = 2, window = 100;  // steps: Δ = 1e-4 s, ± 5 ms
  const double h = 5e-5, delta = per_delta * h;
  GeometricController loop(model, c, reference);
  GeometricController full(model, c_full, reference);
  int checked = 0, changes = 0;
  double worst = 0.0;
  const auto qp_active_set = [&](const State& x, const ControlOutput& o) {
    ForceAllocation qp(attachments(model), rigid(true, kTmin).allocation, {});
    qp.solve(x.R0(), wrench(x, o));
    std::vector<int> set = qp.active();
    std::sort(set.begin(), set.end());
    return set;
  };
  around_instants(model, loop, full, tilted_start(model), h, per_delta, window,
                  static_cast<int>(std::lround(0.1 / h)), 35, qp_active_set,
                  [&](const std::vector<ControlOutput>& out, bool same, const std::vector<int>&) {
                    ++checked;
                    changes += !same;
                    for (std::size_t i = 0; i < 4; ++i)
                      worst = std::max(worst, feedforward_differences(out, i, delta).largest());
                  });
  std::printf("%d instants checked, %d with a change of the QP's active set, largest "
              "relative difference %.2e\n",
              checked, changes, worst);
  EXPECT_EQ(checked, 35);
  EXPECT_GE(changes, 1);  // instants the QP's derivatives would step at are among them
  EXPECT_LT(worst, 1e-6);
}

// Far from every bound (T_min 0.2 N, the link forces 1.1 N or more along the run, no
// cone) the barrier's solution is the minimum-norm one P⁺b plus the first-order pull of
// the barrier, (19.15): μ̄_τ = P⁺b + (I − P⁺P) G⁻¹ Σ_j (τ/(2 r_j)) c_j + O(τ²), r_j the
// slacks of P⁺b. The remainder after that term falls as τ²: at every 100th step of the
// tilted run, rem(1e-2)/rem(1e-3) is between 80 and 120 (the O(τ³) term moves it by about
// τ/r_j² ≤ 1e-2 relative; rounding, 1e-15 of |μ̄| against rem ≥ 1e-9 at τ = 1e-3, is far
// below), and at τ = 1e-3 the first-order term accounts for μ̄_τ − P⁺b to 1e-3 relative.
TEST(BarrierAllocation, FarFromTheBoundsItIsThePseudoInversePlusTheFirstOrderPull) {
  const Model model = box();
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  GeometricController law(model, rigid(false), reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = tilted_start(model);
  const double h = 1e-3;
  ControlOutput out;
  int checked = 0;
  double ratio_lo = 1e300, ratio_hi = 0.0, worst = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    if (k % 100 == 0) {
      law.compute(k * h, x, out);
      const ForceAllocation::Vec6 b = wrench(x, out);
      double rem[2];
      for (int e = 0; e < 2; ++e) {
        const double tau = e == 0 ? 1e-2 : 1e-3;
        BarrierAllocation alloc(attachments(model), barrier(0.2, 0.0, tau).allocation, {});
        alloc.solve(x.R0(), b);
        const Eigen::MatrixXd P = alloc.qp().Ce();
        const Eigen::MatrixXd pinv = P.transpose() * (P * P.transpose()).inverse();
        const Eigen::VectorXd x0 = pinv * b;
        Eigen::VectorXd pull = Eigen::VectorXd::Zero(12);
        for (int j = 0; j < alloc.inequalities(); ++j) {
          const Vec3& cj = alloc.row(j);
          const double r = cj.dot(x0.segment<3>(3 * alloc.link(j))) - alloc.bound(j);
          ASSERT_GT(r, 1.0) << k;  // no bound near active
          pull.segment<3>(3 * alloc.link(j)) += (tau / (2.0 * r)) * cj / alloc.g();
        }
        const Eigen::VectorXd first = (Eigen::MatrixXd::Identity(12, 12) - pinv * P) * pull;
        const Eigen::VectorXd moved = alloc.mu_bar(0) - x0;
        rem[e] = (moved - first).norm();
        if (e == 1) worst = std::max(worst, rem[e] / moved.norm());
      }
      ratio_lo = std::min(ratio_lo, rem[0] / rem[1]);
      ratio_hi = std::max(ratio_hi, rem[0] / rem[1]);
      ++checked;
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("%d states: rem(1e-2)/rem(1e-3) in [%.2f, %.2f]; first-order term leaves %.2e\n",
              checked, ratio_lo, ratio_hi, worst);
  EXPECT_GT(ratio_lo, 80.0);
  EXPECT_LT(ratio_hi, 120.0);
  EXPECT_LT(worst, 1e-3);
}

// A barrier's allocation needs τ > 0 (the loader refuses a negative one and, without qp,
// any; scenario_cases.hpp), and refuses to start where no link forces strictly inside the
// bounds give the wrench, naming the bounds that hold the nearest forces that do off it.
TEST(BarrierAllocation, RefusesTauZeroAndAnInfeasibleWrench) {
  const Model model = box();
  AllocationConfig c;
  c.method = AllocationMethod::qp;
  c.tension_min = 3.0;
  try {
    BarrierAllocation none(attachments(model), c, {});
    ADD_FAILURE() << "tau = 0 accepted";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.key(), "controller.allocation.barrier");
  }
  c.barrier = 1e-2;
  const auto refusal = [](BarrierAllocation& alloc, const ForceAllocation::Vec6& b) {
    try {
      alloc.solve(Mat3::Identity(), b);
    } catch (const ControlSingularity& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  BarrierAllocation alloc(attachments(model), c, {});
  ForceAllocation::Vec6 b;
  b << 0.0, 0.0, -8.0, 0.0, 0.0, 0.0;  // 8 N up: four links cannot each give 3 N or more
  const std::string low = refusal(alloc, b);
  EXPECT_NE(low.find("no link forces within the bounds give the wrench, so none strictly "
                     "inside them do (the nearest that do are held by "
                     "controller.allocation.tension.min)"),
            std::string::npos)
      << low;
  // 5 N sideways against 20 N up: a 5° cone leaves each link at most 20/4 tan 5° ≈ 0.44 N
  // of its 5 N, while T_min 0.5 N is far below the 5 N share up.
  c.tension_min = 0.5;
  c.max_angle = 5.0;
  BarrierAllocation cone(attachments(model), c, {});
  b << 5.0, 0.0, -20.0, 0.0, 0.0, 0.0;
  const std::string steep = refusal(cone, b);
  EXPECT_NE(steep.find("(the nearest that do are held by controller.allocation.max_angle)"),
            std::string::npos)
      << steep;
}

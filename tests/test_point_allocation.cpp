// controller.allocation: qp of the relative formation law (docs/model.md §19, "The point
// load"): with no inequality active it is the formation law itself; every update's
// solution meets the QP's optimality conditions around the formation's link forces,
// computed here from (17)–(19) on their own; the KKT sensitivity (19.17) gives the
// derivatives of the QP's solution where the active set holds, and the law's feedforward
// built on them matches finite differences along its closed loop; tension.min keeps the
// desired link forces taut where the formation's dip below it. With a barrier (19.10) in
// place of the inequalities the solution meets its own conditions strictly inside every
// bound, within O(τ) of the QP's, and the feedforward matches at every instant.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../src/control/barrier_allocation.hpp"
#include "../src/control/force_allocation.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/reference/reference.hpp"
#include "allocation_box.hpp"
#include "paper_team.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;
using detail::ForceAllocation;

namespace {

ControllerConfig with_qp(ControllerConfig c, double tension_min, double max_angle = 0.0) {
  c.has_allocation = true;
  c.allocation.method = AllocationMethod::qp;
  c.allocation.tension_min = tension_min;
  c.allocation.max_angle = max_angle;
  return c;
}

// The formation's link forces at F_d (17)–(19), computed from the paper's equations
// alone: Q = [col2 × col3, −F̂_d s_d/|F̂_d s_d|, −F_d/|F_d|], q_id = Q r_id, and (19) at
// q_i = q_id, μ_i = (F_d·q_id) q_id / ((r_id·e3)|Σ_j r_jd|).
Eigen::VectorXd formation_forces(const ControllerConfig& c, const Vec3& F_d) {
  const Vec3 col3 = -F_d.normalized();
  const Vec3 col2 = -F_d.cross(c.s_d).normalized();
  const Vec3 col1 = col2.cross(col3);
  Vec3 sum = Vec3::Zero();
  for (const Vec3& r : c.r_d) sum += r;
  Eigen::VectorXd mu(3 * c.r_d.size());
  for (std::size_t i = 0; i < c.r_d.size(); ++i) {
    const Vec3& r = c.r_d[i];
    const Vec3 q = r.x() * col1 + r.y() * col2 + r.z() * col3;
    mu.segment<3>(3 * i) = F_d.dot(q) / (r.dot(e3) * sum.norm()) * q;
  }
  return mu;
}

// The least upward component −e3·μ_i of a set of link forces.
double least_upward(const Eigen::VectorXd& mu) {
  double least = 1e300;
  for (Eigen::Index i = 0; i < mu.size() / 3; ++i) least = std::min(least, -mu(3 * i + 2));
  return least;
}

// The paper's four vehicles in the inertial formation (21), q_id at 30° from the vertical,
// fixed (formation_rate 0), b_1i turning.
ControllerConfig inertial_fixed() {
  ControllerConfig c;
  c.formation = Formation::inertial;
  for (std::size_t i = 0; i < 4; ++i) c.q_d.push_back(spherical(90.0 * i - 90.0, 30.0));
  c.b1.assign(4, -e1);
  c.b1_rate = -0.4;
  return c;
}

// The inertial formation's link forces at F_d and time t from (21) alone, at its q_id(t),
// q_id(0) turned about e3 by formation_rate·t: λ = (Σ_j q_jd q_jdᵀ)⁻¹F_d,
// μ_i = (q_id·λ) q_id.
Eigen::VectorXd inertial_forces(const ControllerConfig& c, const Vec3& F_d, double t = 0.0) {
  const Mat3 Rz = Eigen::AngleAxisd(c.q_d_rate * t, e3).toRotationMatrix();
  std::vector<Vec3> q;
  for (const Vec3& q0 : c.q_d) q.push_back(Rz * q0);
  Mat3 M = Mat3::Zero();
  for (const Vec3& qi : q) M += qi * qi.transpose();
  const Vec3 lambda = M.ldlt().solve(F_d);
  Eigen::VectorXd mu(3 * q.size());
  for (std::size_t i = 0; i < q.size(); ++i) mu.segment<3>(3 * i) = q[i].dot(lambda) * q[i];
  return mu;
}

// The QP's solution at τ = s along the polynomials F_d(τ), μ_ref(τ) of coefficients F, m
// (re-expanded at s): its coefficients 0…3 (solve, then derive), its active set, sorted,
// and whether it was softened (19.6).
template <std::size_t N>
std::array<Eigen::VectorXd, 4> along(const ControllerConfig& c, const std::array<Vec3, N>& F,
                                     const std::array<Eigen::VectorXd, N>& m, double s,
                                     std::vector<int>& active, bool* softened = nullptr) {
  const std::array<Vec3, N> Fs = shifted(F, s);
  const std::array<Eigen::VectorXd, N> ms = shifted(m, s);
  ForceAllocation alloc(4, c.allocation, {});
  alloc.solve(Fs[0], ms[0]);
  if (softened) *softened = alloc.slack() > 0.0;
  for (int k = 1; k < static_cast<int>(N); ++k) alloc.derive(k, Fs[k], ms[k]);
  active = alloc.active();
  std::sort(active.begin(), active.end());
  std::array<Eigen::VectorXd, 4> cs;
  for (int k = 0; k < 4; ++k) cs[k] = alloc.mu_bar(k);
  return cs;
}

// The paper's four vehicles on its trajectory from its initial state (1 m off, links at
// 80° from the vertical): along this run the formation's link forces take 0.31 N or more
// upward (0.74 N or more after the first second) and lean up to 67° from the vertical
// (measured by QpWithNoInequalityActiveIsTheFormationLaw). tension.min 0.8 N and a cone of
// 45° bind on part of it; in the first updates F_d's upward component (2.2 N at the start)
// is below 4 T_min, and the QP is softened (19.6).
constexpr double kTmin = 0.8, kAngle = 45.0;

}  // namespace

// With tension.min well below every link's share (0.05 N against the 0.31 N or more the
// formation's forces take along this run) and no cone, no inequality is active and the
// QP's solution is the formation's link forces themselves (it meets Σμ_i = F_d, the
// formation conditions (10)): the law's outputs agree with the formation law's at every
// 20th step of a 4 s run. The two differ by the rounding of the QP's equality step and of
// q_id = −μ_id/|μ_id| against Q r_id, amplified by the jets up to order 4: measured 1.4e-13
// relative; the bound is 1e-12.
TEST(PointAllocation, QpWithNoInequalityActiveIsTheFormationLaw) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig plain = relative_config(4);
  GeometricController formation(model, plain, reference);
  GeometricController qp(model, with_qp(plain, 0.05), reference);
  ClosedLoop closed(model, formation);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = paper_initial_state(4);
  const double h = 1e-3;
  ControlOutput a, b;
  double worst = 0.0, least = 1e300, lean = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    if (k % 20 == 0) {
      formation.compute(k * h, x, a);
      qp.compute(k * h, x, b);
      ASSERT_EQ(b.alloc_active, 0) << k;
      const Eigen::VectorXd mu = formation_forces(plain, a.F_d);
      least = std::min(least, least_upward(mu));
      for (std::size_t i = 0; i < 4; ++i) {
        const Vec3 m = mu.segment<3>(3 * i);
        lean = std::max(lean, std::acos(-m.z() / m.norm()) * 180.0 / std::numbers::pi);
        worst = std::max(worst, largest_difference(a.vehicles[i], b.vehicles[i]));
      }
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("formation's least upward link force %.3f N, largest lean %.1f deg; largest "
              "relative difference %.2e\n",
              least, lean, worst);
  EXPECT_LT(worst, 1e-12);
}

// The QP of every update along a run where it binds (tension.min 0.8 N, a cone of 45°):
// the optimality conditions (1.2) of docs/qp.md of the problem (19.16) rebuilt here with
// the formation's forces of (17)–(19) as its reference, each residual relative to the
// size of its terms, within 1e-9; the law's q_id is −μ_id/|μ_id| of that solution (to
// 1e-12), and every desired link force takes at least T_min upward (the solver's
// feasibility, 1e-12 relative; bound 1e-9 N).
TEST(PointAllocation, EveryUpdateMeetsTheKktConditions) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = with_qp(relative_config(4), kTmin, kAngle);
  GeometricController law(model, c, reference);
  ForceAllocation alloc(4, c.allocation, {});
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = paper_initial_state(4);
  const double h = 1e-3;
  ControlOutput out;
  int updates = 0, binding = 0, most = 0, softened = 0;
  double worst = 0.0, least = 1e300, least_formation = 1e300;
  for (int k = 0; k <= 6000; ++k) {
    if (k % 10 == 0) {
      law.compute(k * h, x, out);
      const Eigen::VectorXd ref = formation_forces(c, out.F_d);
      alloc.solve(out.F_d, ref);
      const Eigen::VectorXd mu = alloc.mu_bar(0);
      softened += alloc.softened();
      worst = std::max(worst, kkt_residual(alloc, mu));
      least = std::min(least, least_upward(mu));
      least_formation = std::min(least_formation, least_upward(ref));
      for (std::size_t i = 0; i < 4; ++i) {
        const Vec3 m = mu.segment<3>(3 * i);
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
      "%d updates, %d with active inequalities (up to %d), %d softened, largest residual "
      "%.2e, least upward link force %.6f N (the formation's there %.3f N)\n",
      updates, binding, most, softened, worst, least, least_formation);
  EXPECT_GT(binding, updates / 10);  // the constraints bind: the test means something
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(least_formation, kTmin - 0.05);  // the formation alone would ask for less
  EXPECT_GE(least, kTmin - 1e-9);
}

// (19.17) against finite differences of the QP's solution. The inputs move along
// polynomials, F_d(τ) = Σ_k F_k τ^k and μ_ref(τ) = Σ_k m_k τ^k, with F_0 and m_0 an
// update of the run above and F_1…F_4, m_1…m_4 fixed smooth rates; re-expanded about a
// shifted point τ = s, the allocation gives the solution's coefficients there too. k c_k(0)
// is compared with the 4th-order central difference of c_{k−1} (Δ = 1e-3: truncation
// Δ⁴ c⁽⁵⁾/30 ≈ 1e-14 and rounding 1e-16/Δ ≈ 1e-13, far below the bound 1e-6 relative),
// k = 1, 2, 3, at points where inequalities are active and the active set is the same at
// the five points.
TEST(PointAllocation, SensitivityDerivativesMatchFiniteDifferences) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const ControllerConfig c = with_qp(relative_config(4), kTmin, kAngle);
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = paper_initial_state(4);
  constexpr int K = ForceAllocation::max_order;
  const double h = 1e-3, delta = 1e-3;
  ControlOutput out;
  int checked = 0;
  double worst = 0.0;
  for (int step = 0; step <= 6000; ++step) {
    if (step % 100 == 0) {
      law.compute(step * h, x, out);
      std::array<Vec3, K + 1> F;
      std::array<Eigen::VectorXd, K + 1> m;
      F[0] = out.F_d;
      m[0] = formation_forces(c, out.F_d);
      for (int k = 1; k <= K; ++k) {
        F[k] = Vec3(0.3 * std::sin(k + 0.1 * step), -0.2 * k, 0.4 * std::cos(2.0 * k)) / k;
        m[k] = Eigen::VectorXd(12);
        for (int j = 0; j < 12; ++j) m[k](j) = 0.1 * std::sin(0.7 * j + k) / k;
      }
      const auto at = [&](double s, std::vector<int>& active) {
        return along(c, F, m, s, active);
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

// The law's feedforward with the QP in the loop, c's (the simplified model) and the full
// law's outputs along it: ω_id, ω̇_id, Ω_ci, Ω̇_ci against 4th-order central differences
// of q_id, ω_id, R_ci, Ω_ci at the instants t0 = 0.1, 0.2, … 6 s where the active set of
// the QP rebuilt at t with the reference ref(t, F_d) is the same at every step of
// t0 ± 5 ms ((19.17) is exact on a fixed active set), and the law's own QP holds as many
// inequalities active; Δ = h = 5e-5 s, the step the loop is integrated at: the
// truncation Δ⁴ c⁽⁵⁾/30 grows where a vehicle's thrust is small (b_3c = −u_i/|u_i|), and
// at t0 = 0.2 s on the relative formation, thrust 0.025 N, it is 3.2e-6 at Δ = 1e-4 s and
// 2.0e-7 at this Δ. The instants where that QP is softened (19.6) are counted
// apart: its weight W = 10⁶ multiplies the solve's rounding, which the differences divide
// by Δ (SoftenedSensitivityMatchesFiniteDifferences checks them at a longer step).
struct FeedforwardCheck {
  int checked = 0, binding = 0, softened = 0;  // instants, with a bound active, softened
  double worst = 0.0, worst_softened = 0.0;
};
template <class Ref>
FeedforwardCheck feedforward_check(ControllerConfig c, Ref&& ref) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  c.model = AttitudeModel::simplified;
  ControllerConfig c_full = c;
  c_full.model = AttitudeModel::full;
  const int per_delta = 1, window = 100;
  const double h = 5e-5, delta = per_delta * h;
  GeometricController loop(model, c, reference);
  GeometricController full(model, c_full, reference);
  FeedforwardCheck r;
  const auto active_set = [&](double t, const State&, const ControlOutput& o) {
    ForceAllocation alloc(4, c.allocation, {});
    alloc.solve(o.F_d, ref(t, o.F_d));
    std::vector<int> set = alloc.active();
    std::sort(set.begin(), set.end());
    // The law's own QP, warm-started, may hold a bound of no multiplier active where this
    // one does not: its count is part of what must stay the same.
    set.push_back(1000 + o.alloc_active);
    if (alloc.slack() > 0.0) set.push_back(-1);  // softened: not the same problem
    return set;
  };
  around_instants(model, loop, full, paper_initial_state(4), h, per_delta, window,
                  static_cast<int>(std::lround(0.1 / h)), 60, active_set,
                  [&](const std::vector<ControlOutput>& out, bool same, const std::vector<int>& set) {
                    if (!same) return;
                    double e = 0.0;
                    for (std::size_t i = 0; i < 4; ++i)
                      e = std::max(e, feedforward_differences(out, i, delta).largest());
                    if (!set.empty() && set.back() == -1) {
                      ++r.softened, r.worst_softened = std::max(r.worst_softened, e);
                      return;
                    }
                    ++r.checked;
                    r.binding += set.size() > 1;
                    r.worst = std::max(r.worst, e);
                  });
  std::printf("%d instants checked (%d with a bound active), largest relative difference "
              "%.2e; %d softened, largest %.2e\n",
              r.checked, r.binding, r.worst, r.softened, r.worst_softened);
  return r;
}

// The relative formation's; the bound is 1e-6 relative.
TEST(PointAllocation, FeedforwardMatchesFiniteDifferencesOnAFixedActiveSet) {
  ControllerConfig c = with_qp(relative_config(4), kTmin, kAngle);
  c.b1_rate = -0.4;
  const FeedforwardCheck r =
      feedforward_check(c, [&](double, const Vec3& F_d) { return formation_forces(c, F_d); });
  EXPECT_GE(r.binding, 10);
  EXPECT_LT(r.worst, 1e-6);
}

// The inertial formation (21) with method qp: with no bound active (tension.min 0.05 N)
// the law's outputs agree with the inertial law's at every 20th step of a 4 s run from the
// paper's start where every formation force takes 0.3 N or more upward (its links come
// down to −0.85 N, pushing, along this run). The two differ by rounding: the QP's, divided
// by |μ_id| in q_id (19.19) at each of the four orders the outputs use, measured 4.1e-12
// relative (2.5e-12 turning) over q_id, ω_id, ω̇_id, μ_i, u_i, M_i, Ω̇_ci and f_i, against
// 1.4e-13 on the relative formation, whose links stay near 1 N; the bound is 1e-11, far
// below any difference of the laws themselves. With tension.min
// 0.8 N and a cone of 45° every update's QP, rebuilt from (21) alone, meets its optimality
// conditions within 1e-9, the law's q_id is −μ_id/|μ_id| of it (1e-12), and every desired
// link force takes at least T_min upward (1e-9 N) where the formation's alone take less.
//
// Turning (formation_rate 0.5 rad/s, two radians over the run) the reference is (19.24),
// and the same comparison with the inertial law, whose q_id(t) turn with it, checks its
// jets: the feedforward of q_id = −μ_id/|μ_id| is the law's only where they are exact.
void inertial_formation(double rate) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig plain = inertial_fixed();
  plain.q_d_rate = rate;
  const ControllerConfig loose = with_qp(plain, 0.05), tight = with_qp(plain, kTmin, kAngle);
  GeometricController formation(model, plain, reference), a(model, loose, reference),
      b(model, tight, reference);
  ForceAllocation alloc(4, tight.allocation, {});
  ClosedLoop closed(model, formation);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = paper_initial_state(4);
  const double h = 1e-3;
  ControlOutput f, u, v;
  double same = 0.0, kkt = 0.0, least = 1e300, least_formation = 1e300;
  int updates = 0, binding = 0, compared = 0;
  for (int k = 0; k <= 4000; ++k) {
    if (k % 20 == 0) {
      formation.compute(k * h, x, f);
      a.compute(k * h, x, u);
      // Where a link's force nears zero, q_id = −μ_id/|μ_id| (19.19) divides the QP's
      // rounding by |μ_id| at every order: compared where each takes 0.3 N or more.
      const bool clear = least_upward(inertial_forces(plain, f.F_d, k * h)) >= 0.3;
      ASSERT_TRUE(!clear || u.alloc_active == 0) << k;
      compared += clear;
      for (std::size_t i = 0; i < 4 && clear; ++i)
        same = std::max(same, largest_difference(f.vehicles[i], u.vehicles[i]));
      b.compute(k * h, x, v);
      const Eigen::VectorXd ref = inertial_forces(plain, v.F_d, k * h);
      alloc.solve(v.F_d, ref);
      const Eigen::VectorXd mu = alloc.mu_bar(0);
      kkt = std::max(kkt, kkt_residual(alloc, mu));
      least = std::min(least, least_upward(mu));
      least_formation = std::min(least_formation, least_upward(ref));
      for (std::size_t i = 0; i < 4; ++i)
        EXPECT_LT((v.vehicles[i].q_d + Vec3(mu.segment<3>(3 * i)).normalized()).norm(), 1e-12)
            << k << " " << i;
      ++updates;
      binding += alloc.active_count() > 0;
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("formation_rate %.1f: no bound active at %d of %d updates: largest relative "
              "difference %.2e; bound: %d binding, largest residual %.2e, least upward link "
              "force %.6f N (the formation's %.3f N)\n",
              rate, compared, updates, same, binding, kkt, least, least_formation);
  EXPECT_LT(same, 1e-11);
  EXPECT_GT(compared, updates / 2);
  EXPECT_GT(binding, updates / 10);
  EXPECT_LT(kkt, 1e-9);
  EXPECT_LT(least_formation, kTmin);  // the bound is needed: (21)'s own forces dip below it
  if (rate == 0.0) {
    EXPECT_LT(least_formation, 0.0);  // they push: docs/model.md (19.23)
  }
  EXPECT_GE(least, kTmin - 1e-9);
}

TEST(PointAllocation, InertialFormation) {
  inertial_formation(0.0);
}

TEST(PointAllocation, InertialFormationTurning) {
  inertial_formation(0.5);
}

// The turning inertial formation's, as the relative one's: its reference (19.24) moves
// with the formation as well as with F_d; measured 1.6e-10 at 57 instants, 46 of them
// with a bound active, and 1.5e-6 at the one softened (left out, feedforward_check).
// The bound is 1e-6.
TEST(PointAllocation, TurningInertialFeedforwardMatchesFiniteDifferences) {
  ControllerConfig c = with_qp(inertial_fixed(), kTmin, kAngle);
  c.q_d_rate = 0.5;
  const FeedforwardCheck r =
      feedforward_check(c, [&](double t, const Vec3& F_d) { return inertial_forces(c, F_d, t); });
  EXPECT_GE(r.checked, 10);
  EXPECT_GE(r.binding, 5);
  EXPECT_LT(r.worst, 1e-6);
}

// Method qp needs taut links: an inverted vehicle is refused, naming the key; and the
// separation planes (19.22), fixed from the formation hovering, with a turning inertial
// formation.
TEST(PointAllocation, RefusesWhatItCannotTake) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig turning = with_qp(inertial_fixed(), 0.5, 60.0);
  turning.q_d_rate = 0.2;
  turning.allocation.separation = 0.5;
  ControllerConfig inverted = with_qp(relative_config(4), 0.5);
  inverted.inverted = {false, true, false, false};
  for (const auto& [c, key] : {std::pair{turning, "allocation.separation"},
                               std::pair{inverted, "allocation"}}) {
    try {
      GeometricController law(model, c, reference);
      ADD_FAILURE() << "accepted " << key;
    } catch (const SpecError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  }
}

// Where F_d's upward component is below n T_min the QP is softened (19.6): its wrench
// slack, weighted W = 10⁶, joins the variables, and (19.17) is the sensitivity of that
// problem. Along polynomials of F_d and μ_ref from softened points, the derivatives
// against 4th-order central differences at δ = 1e-2: truncation is δ⁴-small for these
// coefficients (about 1), and the weight multiplies the solve's rounding, about 1e-16 of
// its size, by W, which the differences divide by δ: about 1e-8 at δ = 1e-2, and some 50
// times more at δ = 1e-4, the step of the closed-loop tests, which leave their softened
// instants out for that reason. Measured 1.4e-8; the bound is 1e-7.
TEST(PointAllocation, SoftenedSensitivityMatchesFiniteDifferences) {
  const ControllerConfig c = with_qp(relative_config(4), kTmin, kAngle);
  constexpr int K = ForceAllocation::max_order;
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 8; ++trial) {
    std::array<Vec3, K + 1> F;
    std::array<Eigen::VectorXd, K + 1> m;
    F[0] = Vec3(0.5 + 0.1 * trial, 0.2 - 0.05 * trial, -1.6 - 0.2 * trial);  // below 3.2 N up
    m[0] = formation_forces(c, F[0]);
    for (int k = 1; k <= K; ++k) {
      F[k] = Vec3(0.3 * std::sin(k + 0.7 * trial), -0.2 * k, 0.4 * std::cos(2.0 * k + trial)) / k;
      m[k] = Eigen::VectorXd(12);
      for (int j = 0; j < 12; ++j) m[k](j) = 0.1 * std::sin(0.7 * j + k + trial) / k;
    }
    bool softened = true;
    const auto at = [&](double s, std::vector<int>& active) {
      bool soft = false;
      const auto cs = along(c, F, m, s, active, &soft);
      softened &= soft;
      return cs;
    };
    const double e = coefficient_differences(at, 1e-2);
    ASSERT_TRUE(softened) << trial;
    if (e >= 0.0) worst = std::max(worst, e), ++checked;
  }
  std::printf("%d softened points checked, largest relative difference %.2e\n", checked, worst);
  EXPECT_GE(checked, 5);
  EXPECT_LT(worst, 1e-7);
}

constexpr double kBarrierTmin = 0.5, kBarrierAngle = 75.0;

// The barrier (19.10) on the point load (19.16): the paper's team in the inertial
// formation (21) (q_id at 30°, whose forces can push, so that tautness binds again and
// again) on its trajectory from its start, with tension.min 0.5 N and a cone of 75° (F_d's
// upward component starts at 2.2 N, so 4 T_min must stay below it for any link forces to
// lie strictly inside), τ = 1e-2 N²: at every 5th step of 2 s, the conditions (19.11) of
// the problem rebuilt here with the forces of (21) as its reference (a = −μ_ref): stationarity
// relative to the size of its terms and Σ μ_i = F_d relative to |F_d|, within 1e-9 (Newton
// stops at 1e-12, as for the rigid body); every slack above 0, so that every desired link
// force takes more than T_min upward; and the law's q_id that solution's −μ_id/|μ_id|
// (1e-12). The QP of the same bounds binds at some of those updates, and there the
// distance between the two falls as τ: at every 10th step, between τ = 1e-3 and 1e-4 its
// local order
// log₁₀(d(1e-3)/d(1e-4)) is within 0.15 of 1 where m, the least multiplier of an active
// bound and slack of an inactive one, is at least 0.1 N (the second-order term moves it
// by about τ/m² = 0.1, as for the rigid body's DistanceToTheQpIsOfOrderTau).
TEST(PointAllocation, BarrierMeetsItsOptimalityConditionsStrictlyInsideTheBounds) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  ControllerConfig c = with_qp(inertial_fixed(), kBarrierTmin, kBarrierAngle);
  c.allocation.barrier = 1e-2;
  GeometricController law(model, c, reference);
  ClosedLoop closed(model, law);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  State x = paper_initial_state(4);
  const double h = 1e-3;
  ControlOutput out;
  int updates = 0, binding = 0, strict = 0;
  double worst = 0.0, least_slack = 1e300, worst_order = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    if (k % 5 == 0) {
      law.compute(k * h, x, out);
      const Eigen::VectorXd ref = inertial_forces(c, out.F_d);
      detail::PointBarrierAllocation alloc(4, c.allocation, {});
      alloc.solve(out.F_d, ref);
      const BarrierCheck check =
          barrier_check(alloc, out.F_d, Mat3::Identity(), out, [](int) { return true; });
      least_slack = std::min(least_slack, check.least_slack);
      worst = std::max(worst, check.residual);
      EXPECT_EQ(check.outside, 0) << k;
      EXPECT_LT(check.q_d, 1e-12) << k;
      ForceAllocation qp(4, c.allocation, {});
      qp.solve(out.F_d, ref);
      binding += !qp.active().empty();
      const double m = complementarity_margin(qp);
      if (k % 10 == 0 && !qp.active().empty() && !qp.softened() && m >= 0.1) {
        double d[2];
        for (int e = 0; e < 2; ++e) {
          AllocationConfig a = c.allocation;
          a.barrier = e == 0 ? 1e-3 : 1e-4;
          detail::PointBarrierAllocation fine(4, a, {});
          fine.solve(out.F_d, ref);
          d[e] = (fine.mu_bar(0) - qp.mu_bar(0)).norm();
        }
        worst_order = std::max(worst_order, std::abs(std::log10(d[0] / d[1]) - 1.0));
        ++strict;
      }
      ++updates;
    }
    integ->step(k * h, h, x, closed);
  }
  std::printf("%d updates, %d where the QP binds; largest residual %.2e, least slack %.3e N; "
              "%d states of strict complementarity, largest |order - 1| %.3f\n",
              updates, binding, worst, least_slack, strict, worst_order);
  EXPECT_GE(binding, 10);  // the bounds bind: the test means something
  EXPECT_LT(worst, 1e-9);
  EXPECT_GE(strict, 3);
  EXPECT_LT(worst_order, 0.15);
}

// The point load's barrier in the loop: ω_id, ω̇_id, Ω_ci, Ω̇_ci against 4th-order central
// differences of q_id, ω_id, R_ci, Ω_ci along the law's own closed loop (the simplified
// model, b_1i turning) of the inertial formation from the paper's start with the bounds
// above, at every instant t0 = 0.1, 0.2, … 3 s: the barrier's solution is smooth, so none
// is left out for an active set that changes (allocation_feedforward: Δ = 1e-4 s at
// h = 5e-5 s). The bound is 1e-6 relative.
TEST(PointAllocation, BarrierFeedforwardMatchesFiniteDifferencesAtEveryInstant) {
  ControllerConfig c = with_qp(inertial_fixed(), kBarrierTmin, kBarrierAngle);
  c.allocation.barrier = 1e-2;
  const AllocationFeedforward r =
      allocation_feedforward(paper_model(4), c, std::shared_ptr<const Reference>(paper_reference()),
                             paper_initial_state(4), 0.1, 30, [](bool, int) { return true; });
  std::printf("%d instants checked (%d with a bound in effect), largest relative difference "
              "%.2e\n", r.checked, r.binding, r.worst);
  EXPECT_EQ(r.checked, 30);
  EXPECT_GE(r.binding, 10);
  EXPECT_LT(r.worst, 1e-6);
}

// (19.20) with the links along the QP's q_id: every μ_i is μ_id, so that they add up to
// F_d and the load is driven as (16) asks. The paper's team, in the relative formation
// and in the inertial one (whose (21) is then taken at the QP's q_id), from its start with
// tension.min 0.3 N, a cone of 80° (never softened on this run) and separation 0.6 m,
// whose planes bind all along (the desired forces then differ from the formation's): at
// every 100th step of 10 s the state is taken with each q_i set to the law's q_id (F_d,
// which depends on the load alone, and the QP's solution stay the same), and there
// |Σ_i μ_i − F_d| is within 1e-12 |F_d| (rounding: measured 8e-16). Along the run itself
// the load then settles as under the paper's law: |e_y| at 10 s within twice the paper's
// law's from the same start (the two differ where the planes bind); with μ_ref,i in
// (19.20) in place of (19) at q_i = q_id, Σ_i μ_i missed F_d there and the load stayed
// off the trajectory (0.15 m at 10 s on paper-relative-n4-qp with these planes, a trial
// run).
TEST(PointAllocation, LinksAlongTheQpsDirectionsCarryItsForces) {
  const Model model = paper_model(4);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  const auto final_error = [&](const ControllerConfig& config, bool check) {
    GeometricController law(model, config, reference);
    ClosedLoop closed(model, law);
    auto integ = make_integrator("rkmk4", model.space_ptr());
    State x = paper_initial_state(4);
    const double h = 1e-3;
    ControlOutput out, along;
    int checked = 0, binding = 0, softened = 0;
    double worst = 0.0;
    for (int k = 0; k <= 10000; ++k) {
      if (check && k % 100 == 0) {
        law.compute(k * h, x, out);
        State y = x;
        for (std::size_t i = 0; i < 4; ++i) y.q(i) = out.vehicles[i].q_d;
        law.compute(k * h, y, along);
        Vec3 sum = Vec3::Zero();
        for (std::size_t i = 0; i < 4; ++i) {
          sum += along.vehicles[i].mu;
          EXPECT_LT((along.vehicles[i].q_d - out.vehicles[i].q_d).norm(), 1e-12) << k;
        }
        worst = std::max(worst, (sum - along.F_d).norm() / along.F_d.norm());
        binding += out.alloc_active > 0;
        softened += out.alloc_slack > 0.0;
        ++checked;
        law.compute(k * h, x, out);  // the law's warm start back at the loop's state
      }
      integ->step(k * h, h, x, closed);
    }
    law.compute(10.0, x, out);
    if (check) {
      std::printf("%d states, %d with a bound active, %d softened: largest |sum mu_i - F_d| / "
                  "|F_d| %.2e\n", checked, binding, softened, worst);
      EXPECT_GE(binding, checked / 2);
      EXPECT_EQ(softened, 0);
      EXPECT_LT(worst, 1e-12);
    }
    return out.e_y.norm();
  };
  for (const ControllerConfig& paper : {relative_config(4), inertial_fixed()}) {
    ControllerConfig c = with_qp(paper, 0.3, 80.0);
    c.allocation.separation = 0.6;
    const double with = final_error(c, true);
    const double without = final_error(paper, false);
    std::printf("|e_y| at 10 s: %.3e m with the planes, %.3e m under the paper's law\n", with,
                without);
    EXPECT_LT(with, 2.0 * without + 1e-12);
  }
}

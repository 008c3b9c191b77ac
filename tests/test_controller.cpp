// The controller's pieces: Taylor-jet arithmetic against known derivatives, every
// feedforward term against finite differences along a simulated closed loop, the
// equilibrium, and the singularities of the law.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "../src/control/jet.hpp"
#include "../src/control/law_kernel.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "paper_team.hpp"
#include "scenario_run.hpp"
#include "support.hpp"

using namespace multilift;
using namespace multilift::testing;
using multilift::detail::Jet;

namespace {

ControllerConfig inertial_config(std::size_t n) {
  ControllerConfig c;
  c.formation = Formation::inertial;
  for (std::size_t i = 0; i < n; ++i) c.q_d.push_back(spherical(90.0 * i - 90.0, 30.0));
  c.q_d_rate = 0.7;  // q_id(t) turning: its derivatives enter ω_id and ω̇_id
  c.b1.assign(n, -e1);
  c.b1_rate = -0.4;  // b_1i(t) turning: its derivatives enter Ω_c and Ω̇_c
  return c;
}

}  // namespace

TEST(Jet, ArithmeticGivesExactTaylorCoefficients) {
  // f(t) = sqrt(1 + t²) / (2 + t) about t = 0.3, against its series from a finer
  // computation: derivatives of the exact function by repeated differentiation are
  // replaced by comparing with products and quotients whose series are known.
  Jet t;
  t.c[0] = 0.3;
  t.c[1] = 1.0;
  const Jet e =
      Jet(1.0) / (Jet(1.0) - 0.5 * t);  // 1/(1 - t/2): coefficients (1/2)^k/(1-0.15)^(k+1)
  for (int k = 0; k <= Jet::N; ++k)
    EXPECT_NEAR(e.c[k], std::pow(0.5, k) / std::pow(0.85, k + 1), 1e-15 * std::pow(0.6, k) * 10);
  const Jet s = sqrt(Jet(1.0) + t * t);
  const Jet back = s * s;  // must be 1 + t² = 1.09 + 0.6 s + s²
  EXPECT_NEAR(back.c[0], 1.09, 1e-15);
  EXPECT_NEAR(back.c[1], 0.6, 1e-15);
  EXPECT_NEAR(back.c[2], 1.0, 1e-15);
  for (int k = 3; k <= Jet::N; ++k) EXPECT_NEAR(back.c[k], 0.0, 1e-15);
  // d/dt sqrt(1+t²) = t / sqrt(1+t²)
  EXPECT_NEAR(s.derivative(1), 0.3 / std::sqrt(1.09), 1e-15);
  const Jet ds = d_dt(s);
  EXPECT_NEAR(ds.c[0], 0.3 / std::sqrt(1.09), 1e-15);
  EXPECT_NEAR(ds.derivative(1), 1.0 / std::pow(1.09, 1.5), 1e-14);  // (1+t²)^(-3/2)
}

// Relative, inertial, relative with the bounded load error of controller.error_bound
// (b = 0.3 m, below the initial |e_y| of about 1.1 m: the saturation is active), and
// relative with the heading s_d(t) turning at controller.heading_rate, and relative with
// the formation r_id(t) changing.
enum class Law { relative, inertial, bounded, turning_heading, changing_formation };
class FeedforwardAgainstFiniteDifferences : public ::testing::TestWithParam<Law> {};
INSTANTIATE_TEST_SUITE_P(Modes, FeedforwardAgainstFiniteDifferences,
                         ::testing::Values(Law::relative, Law::inertial, Law::bounded,
                                           Law::turning_heading, Law::changing_formation),
                         [](const ::testing::TestParamInfo<Law>& p) {
                           return p.param == Law::relative   ? std::string("relative")
                                  : p.param == Law::inertial ? std::string("inertial")
                                  : p.param == Law::bounded  ? std::string("bounded_error")
                                  : p.param == Law::turning_heading
                                      ? std::string("turning_heading")
                                      : std::string("changing_formation");
                         });

TEST_P(FeedforwardAgainstFiniteDifferences, AlongTheSimplifiedClosedLoop) {
  // docs/model.md §4: ω_id, ω̇_id, Ω_ci, Ω̇_ci are the time derivatives along the closed loop of
  // the simplified model. Simulate that loop (paper's trajectory, n = 4, large initial
  // errors) and compare each term at t = 0.6 s with 4th-order central differences of
  // the same controller's lower-order quantities, Δ = 2e-3 s: truncation ~Δ⁴ f⁽⁵⁾/30
  // and rounding ~1e-16/Δ both stay below 1e-8 relative; the bound is 1e-6.
  const bool inertial = GetParam() == Law::inertial;
  const std::size_t n = 4;
  const Model model = paper_model(n);
  ControllerConfig c = inertial ? inertial_config(n) : relative_config(n);
  if (GetParam() == Law::bounded) c.error_bound = 0.3;
  if (GetParam() == Law::turning_heading) c.s_d_rate = 0.9;  // s_d(t): its derivatives enter (17)
  if (GetParam() == Law::changing_formation) {
    // r_id(t) from 30° to 45° between 0.2 s and 1 s: at t0 = 0.6 s its derivatives enter
    // (18) and (19)
    std::vector<Vec3> wide;
    for (std::size_t i = 0; i < n; ++i) wide.push_back(spherical(90.0 * i, 45.0));
    c.r_d_schedule = {{0.0, c.r_d}, {0.2, c.r_d}, {1.0, wide}};
  }
  c.model = AttitudeModel::simplified;
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  GeometricController loop(model, c, reference);
  ControllerConfig c_full = c;
  c_full.model = AttitudeModel::full;
  GeometricController full(model, c_full, reference);
  const double h = 1e-4, t0 = 0.6, delta = 2e-3;
  const std::vector<ControlOutput> out =  // at t0 + (j - 2) Δ
      outputs_around(model, loop, full, paper_initial_state(n), h, t0, 20);
  if (GetParam() == Law::bounded) {
    // the bound acts at t0 (|e_y| > b), and F_d is (16) with σ(e_y) in place of e_y
    const ControlOutput& o = out[2];
    ASSERT_GT(o.e_y.norm(), c.error_bound);
    Vec3 d[3];
    reference->evaluate(t0, 2, d);
    const Vec3 sigma = o.e_y / std::sqrt(1.0 + o.e_y.squaredNorm() / (0.3 * 0.3));
    const Vec3 F_d =
        model.m_y() * (-c.gains.k_y * sigma - c.gains.k_ydot * o.e_ydot + d[2] - model.g() * e3);
    EXPECT_LT((o.F_d - F_d).norm(), 1e-13 * F_d.norm());
    EXPECT_LT(sigma.norm(), c.error_bound);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const VehicleControl& v = out[2].vehicles[i];
    const FeedforwardDifferences d = feedforward_differences(out, i, delta);
    EXPECT_LT(d.omega_d, 1e-6) << "ω_d, vehicle " << i + 1;
    EXPECT_LT(d.omega_d_dot, 1e-6) << "ω̇_d, vehicle " << i + 1;
    EXPECT_LT(d.Omega_c, 1e-6) << "Ω_c, vehicle " << i + 1;
    EXPECT_LT(d.Omega_c_dot, 1e-6) << "Ω̇_c, vehicle " << i + 1;
    // The terms are not trivially small here: the comparison means something.
    EXPECT_GT(v.omega_d_dot.norm(), 1e-2);
    EXPECT_GT(v.Omega_c_dot.norm(), 1e-2);
  }
}

// A state away from the formation for n vehicles: links tilted at 70-85°, spinning,
// bodies turned, load moving (seeded, so that every run checks the same states).
State odd_state(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  State x(n);
  x.y() = Vec3(1.0, 0.2, -0.3);
  x.y_dot() = Vec3(0.3, -0.1, 0.2);
  for (std::size_t i = 0; i < n; ++i) {
    x.q(i) = spherical(360.0 * i / n + 10.0 * U(rng), 77.5 + 7.5 * U(rng));
    x.omega(i) = x.q(i).cross(draw3([&] { return U(rng); }));
    x.R(i) = exp_so3(0.5 * draw3([&] { return U(rng); }));
    x.Omega(i) = draw3([&] { return U(rng); });
  }
  return x;
}

TEST(Controller, OddFormationsFillTheirLastPairAndCountEachVehicleOnce) {
  // The law goes through the vehicles two at a time (formation_law.hpp); an odd n
  // repeats the last vehicle in a lane that no sum may count. (19) and (22) would break
  // if it were counted: μ_i = (F_d·q_i) q_i/((r_id·e3)|Σ r_jd|), Σ μ_i = F_d. Both hold to
  // rounding (1e-12 of |F_d|: a few operations on numbers of that size).
  for (const std::size_t n : {1u, 3u, 5u}) {
    const Model model = paper_model(n);
    const State x = odd_state(n, 11 + n);
    auto reference = std::shared_ptr<const Reference>(paper_reference());
    ControllerConfig rel;
    for (std::size_t i = 0; i < n; ++i)
      rel.r_d.push_back(spherical(360.0 * i / n, n == 1 ? 0.0 : 30.0));
    rel.s_d = -e2;
    rel.b1.assign(n, -e1);
    GeometricController relative(model, rel, reference);
    ControlOutput o;
    relative.compute(0.3, x, o);
    Vec3 sum_r = Vec3::Zero();
    for (const Vec3& r : rel.r_d) sum_r += r;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 q = x.q(i);
      const Vec3 mu = o.F_d.dot(q) * q / (rel.r_d[i].z() * sum_r.norm());
      EXPECT_LT((o.vehicles[i].mu - mu).norm(), 1e-12 * o.F_d.norm()) << "n " << n << ", " << i;
      EXPECT_TRUE(std::isfinite(o.vehicles[i].f) && o.vehicles[i].M.allFinite());
    }
    if (n < 3) continue;
    ControllerConfig in;
    in.formation = Formation::inertial;
    for (std::size_t i = 0; i < n; ++i) in.q_d.push_back(spherical(360.0 * i / n, 30.0));
    in.b1.assign(n, -e1);
    GeometricController inertial(model, in, reference);
    inertial.compute(0.3, x, o);
    Vec3 sum = Vec3::Zero();
    for (const VehicleControl& v : o.vehicles) sum += v.mu;
    EXPECT_LT((sum - o.F_d).norm(), 1e-12 * o.F_d.norm()) << "(22), n " << n;
  }
}

TEST(Controller, TheLawDoesNotDependOnTheOrderOfTheVehicles) {
  // Five vehicles of four link lengths, listed as 1, 5, 4, 3, 2 (the first stays first,
  // as (10) asks of r_1d): each other vehicle lands in another lane and pair, and its own
  // terms must be the same, in both modes. Only the order of the sums over the vehicles
  // changes, so they agree to rounding (1e-12 relative).
  const std::size_t n = 5;
  const std::size_t order[n] = {0, 4, 3, 2, 1};
  const Model model = paper_model(n);
  const State x = odd_state(n, 5);
  ModelParameters p = model.parameters(), pp = p;
  State xp(n);
  xp.y() = x.y();
  xp.y_dot() = x.y_dot();
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = order[j];
    pp.vehicles[j] = p.vehicles[i];
    xp.q(j) = x.q(i), xp.omega(j) = x.omega(i), xp.R(j) = x.R(i), xp.Omega(j) = x.Omega(i);
  }
  const Model permuted_model(pp);
  auto reference = std::shared_ptr<const Reference>(paper_reference());
  for (const Formation mode : {Formation::relative, Formation::inertial}) {
    ControllerConfig c;
    c.formation = mode;
    std::vector<Vec3>& dirs = mode == Formation::relative ? c.r_d : c.q_d;
    for (std::size_t i = 0; i < n; ++i) dirs.push_back(spherical(360.0 * i / n, 30.0));
    c.s_d = -e2;
    c.b1.assign(n, -e1);
    ControllerConfig cp = c;
    std::vector<Vec3>& dirs_p = mode == Formation::relative ? cp.r_d : cp.q_d;
    for (std::size_t j = 0; j < n; ++j) dirs_p[j] = dirs[order[j]];
    GeometricController plain(model, c, reference), permuted(permuted_model, cp, reference);
    ControlOutput a, b;
    plain.compute(0.3, x, a);
    permuted.compute(0.3, xp, b);
    const auto close = [](const Vec3& u, const Vec3& v) {
      return (u - v).norm() <= 1e-12 * std::max(1.0, v.norm());
    };
    for (std::size_t j = 0; j < n; ++j) {
      const VehicleControl &v = a.vehicles[order[j]], &w = b.vehicles[j];
      EXPECT_TRUE(close(v.u, w.u)) << j;
      EXPECT_TRUE(close(v.mu, w.mu)) << j;
      EXPECT_TRUE(close(v.omega_d_dot, w.omega_d_dot)) << j;
      EXPECT_TRUE(close(v.Omega_c_dot, w.Omega_c_dot)) << j;
      EXPECT_TRUE(close(v.M, w.M)) << j;
      EXPECT_NEAR(v.f, w.f, 1e-12 * std::abs(w.f)) << j;
    }
  }
}

namespace {
// The paper's reference, counting the times it is asked at.
class CountingReference final : public Reference {
 public:
  void evaluate(double t, int order, Vec3* d) const override {
    ++calls;
    inner_->evaluate(t, order, d);
  }
  mutable int calls = 0;

 private:
  std::unique_ptr<const Reference> inner_{paper_reference()};
};
}  // namespace

TEST(Controller, TheReferenceIsReusedAtTheSameTimeOnly) {
  // The reference's jets depend on t alone and are kept between evaluations at one time
  // (the stages of a step share times). A controller asked at (t, x1), (t, x2), (t2, x2)
  // must give, bit for bit, what fresh controllers give at (t, x2) and (t2, x2), and ask
  // its reference at two times only; -0 and 0 count as two times.
  const std::size_t n = 4;
  const Model model = paper_model(n);
  const State x1 = odd_state(n, 3), x2 = odd_state(n, 4);
  const ControllerConfig c = relative_config(n);
  auto counting = std::make_shared<CountingReference>();
  GeometricController reused(model, c, counting);
  ControlOutput a, b;
  const auto same = [&](double t, const State& x) {
    GeometricController fresh(model, c, std::shared_ptr<const Reference>(paper_reference()));
    reused.compute(t, x, a);
    fresh.compute(t, x, b);
    EXPECT_EQ(a.F_d, b.F_d) << t;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(a.vehicles[i].u, b.vehicles[i].u) << t << " " << i;
      EXPECT_EQ(a.vehicles[i].M, b.vehicles[i].M) << t << " " << i;
      EXPECT_EQ(a.vehicles[i].omega_d_dot, b.vehicles[i].omega_d_dot) << t << " " << i;
    }
  };
  reused.compute(0.3, x1, a);
  same(0.3, x2);
  same(0.7, x2);
  EXPECT_EQ(counting->calls, 2);
  reused.compute(0.0, x2, a);
  reused.compute(-0.0, x2, a);
  EXPECT_EQ(counting->calls, 4);
}

TEST(Controller, BothLaneWidthsGiveTheSameNumbers) {
  // The law for pairs of vehicles (SSE2) and for four at a time (AVX) does the same
  // operations on each vehicle's numbers, and sums over vehicles one by one in order
  // (law_kernel.hpp): every output must agree bit for bit, for 1 to 9 vehicles (full and
  // partly filled groups of both widths), in every mode of the law, along the stages of
  // several times (the reference jets kept between them).
  const auto reference = std::shared_ptr<const Reference>(paper_reference());
  {
    const Model model = paper_model(4);
    const ControllerConfig c = relative_config(4);
    if (!detail::make_quad_kernel(model, c, *reference))
      GTEST_SKIP() << "no AVX kernel in this build or on this CPU";
  }
  enum Variant { plain, bounded, turning, changing, inverted, no_feedforward, simplified };
  int compared = 0;
  for (std::size_t n = 1; n <= 9; ++n) {
    const Model model = paper_model(n);
    for (const bool inertial : {false, true})
      for (const Variant v :
           {plain, bounded, turning, changing, inverted, no_feedforward, simplified}) {
        if (inertial && (v == changing || n < 3)) continue;  // (21) needs 3 links not coplanar
        ControllerConfig c = inertial ? inertial_config(n) : relative_config(n);
        if (inertial)  // spread in azimuth whatever n is, so that S Sᵀ stays regular
          for (std::size_t i = 0; i < n; ++i) c.q_d[i] = spherical(360.0 * i / n, 30.0);
        else
          for (std::size_t i = 0; i < n; ++i) c.r_d[i] = spherical(360.0 * i / n, 30.0);
        if (!inertial && n == 1) c.r_d[0] = e3;
        if (v == bounded) c.error_bound = 0.3;
        if (v == turning) c.s_d_rate = 0.9, c.b1_rate = 0.4;
        if (v == changing) {
          std::vector<Vec3> wide;
          for (std::size_t i = 0; i < n; ++i) wide.push_back(spherical(360.0 * i / n, 45.0));
          if (n == 1) wide[0] = e3;
          c.r_d_schedule = {{0.0, c.r_d}, {0.2, c.r_d}, {1.0, wide}};
        }
        if (v == inverted) {
          c.inverted.assign(n, false);
          c.inverted[n - 1] = true;
        }
        if (v == no_feedforward) c.feedforward = Feedforward::none;
        if (v == simplified) c.model = AttitudeModel::simplified;
        validate(c, n);
        auto pairs = detail::make_pair_kernel(model, c, *reference);
        auto quads = detail::make_quad_kernel(model, c, *reference);
        ASSERT_TRUE(pairs && quads);
        EXPECT_EQ(pairs->lanes(), 2u);
        EXPECT_EQ(quads->lanes(), 4u);
        for (const double t : {0.3, 0.35, 0.35, 0.4, 0.7})
          for (const std::uint64_t seed : {1u, 2u}) {
            const State x = odd_state(n, 100 * n + seed);
            ControlOutput a, b;
            a.vehicles.resize(n), b.vehicles.resize(n);
            pairs->solve(t, x, a, true);
            quads->solve(t, x, b, true);
            const std::string at = "n " + std::to_string(n) +
                                   (inertial ? " inertial" : " relative") + " variant " +
                                   std::to_string(v) + " t " + std::to_string(t);
            EXPECT_EQ(a.F_d, b.F_d) << at;
            EXPECT_EQ(a.e_y, b.e_y) << at;
            for (std::size_t i = 0; i < n; ++i) {
              const VehicleControl &p = a.vehicles[i], &q = b.vehicles[i];
              EXPECT_EQ(p.q_d, q.q_d) << at << " vehicle " << i;
              EXPECT_EQ(p.omega_d, q.omega_d) << at << " vehicle " << i;
              EXPECT_EQ(p.omega_d_dot, q.omega_d_dot) << at << " vehicle " << i;
              EXPECT_EQ(p.e_q, q.e_q) << at << " vehicle " << i;
              EXPECT_EQ(p.e_omega, q.e_omega) << at << " vehicle " << i;
              EXPECT_EQ(p.mu, q.mu) << at << " vehicle " << i;
              EXPECT_EQ(p.u, q.u) << at << " vehicle " << i;
              EXPECT_EQ(p.R_c, q.R_c) << at << " vehicle " << i;
              EXPECT_EQ(p.Omega_c, q.Omega_c) << at << " vehicle " << i;
              EXPECT_EQ(p.Omega_c_dot, q.Omega_c_dot) << at << " vehicle " << i;
              EXPECT_EQ(p.e_R, q.e_R) << at << " vehicle " << i;
              EXPECT_EQ(p.e_Omega, q.e_Omega) << at << " vehicle " << i;
              EXPECT_EQ(p.f, q.f) << at << " vehicle " << i;
              EXPECT_EQ(p.M, q.M) << at << " vehicle " << i;
            }
            ++compared;
          }
      }
  }
  EXPECT_EQ(compared, (9 * 7 + 7 * 6) * 10);
}

TEST(Controller, BothLaneWidthsGiveTheSameNumbersWithIntegralTerms) {
  // The integral terms (docs/model.md §17) on both lane widths: Δ̄_y's part of F_d
  // (16.2'), (17.1), each link's Δ̄_i, its rate (17.3) and the part of it across the link
  // taken from u_i (16.6'), bit for bit, for 1 to 9 vehicles. The estimates are drawn
  // around the bound `limit` of (17.4): below half of it (where the lanes are not taken
  // apart), between half and the bound, and beyond it, where a rate pointing outward
  // loses its outward part, so that a group of either width mixes the three.
  const auto reference = std::shared_ptr<const Reference>(paper_reference());
  {
    const Model model = paper_model(4);
    if (!detail::make_quad_kernel(model, relative_config(4), *reference))
      GTEST_SKIP() << "no AVX kernel in this build or on this CPU";
  }
  const double limit = 1.0;
  int compared = 0, at_bound = 0;
  for (std::size_t n = 1; n <= 9; ++n)
    for (const bool inertial : {false, true})
      for (const bool simplified : {false, true}) {
        if (inertial && n < 3) continue;  // (21) needs 3 links not coplanar
        ControllerConfig c = inertial ? inertial_config(n) : relative_config(n);
        for (std::size_t i = 0; i < n; ++i)
          (inertial ? c.q_d[i] : c.r_d[i]) = spherical(360.0 * i / n, 30.0);
        if (!inertial && n == 1) c.r_d[0] = e3;
        if (simplified) c.model = AttitudeModel::simplified;
        c.has_integral = true;
        c.integral.limit = limit;
        validate(c, n);
        const Model model = paper_model(n, controller_blocks(c, n));
        auto pairs = detail::make_pair_kernel(model, c, *reference);
        auto quads = detail::make_quad_kernel(model, c, *reference);
        ASSERT_TRUE(pairs && quads);
        EXPECT_EQ(detail::make_law_kernel(model, c, *reference)->lanes(), n >= 3 ? 4u : 2u);
        const std::size_t load = model.space().find("integral")->x;
        const std::size_t links = model.space().find("integral_links")->x;
        for (const double t : {0.3, 0.35, 0.35, 0.7})
          for (const std::uint64_t seed : {1u, 2u}) {
            const State odd = odd_state(n, 100 * n + seed);
            State x(model.space_ptr());
            std::copy(odd.data(), odd.data() + odd.space().coordinates(), x.data());
            std::mt19937_64 rng(7 * n + seed);
            std::uniform_real_distribution<double> U(-1.0, 1.0);
            const auto estimate = [&](std::size_t at) {
              const double size = std::array{0.3, 0.8, 1.2}[rng() % 3] * limit;
              const Vec3 d = draw3([&] { return U(rng); }).normalized() * size;
              std::copy(d.data(), d.data() + 3, x.data() + at);
            };
            estimate(load);
            for (std::size_t i = 0; i < n; ++i) estimate(links + 3 * i);
            ControlOutput a, b;
            a.vehicles.resize(n), b.vehicles.resize(n);
            pairs->solve(t, x, a, true);
            quads->solve(t, x, b, true);
            const std::string at = "n " + std::to_string(n) +
                                   (inertial ? " inertial" : " relative") +
                                   (simplified ? " simplified" : "") + " t " + std::to_string(t);
            EXPECT_EQ(a.F_d, b.F_d) << at;
            EXPECT_EQ(a.Dhat_y, b.Dhat_y) << at;
            EXPECT_EQ(a.Dhat_y_rate, b.Dhat_y_rate) << at;
            for (std::size_t i = 0; i < n; ++i) {
              const VehicleControl &p = a.vehicles[i], &q = b.vehicles[i];
              EXPECT_EQ(p.Dhat, q.Dhat) << at << " vehicle " << i;
              EXPECT_EQ(p.Dhat_rate, q.Dhat_rate) << at << " vehicle " << i;
              EXPECT_EQ(p.mu, q.mu) << at << " vehicle " << i;
              EXPECT_EQ(p.u, q.u) << at << " vehicle " << i;
              EXPECT_EQ(p.Omega_c_dot, q.Omega_c_dot) << at << " vehicle " << i;
              EXPECT_EQ(p.f, q.f) << at << " vehicle " << i;
              EXPECT_EQ(p.M, q.M) << at << " vehicle " << i;
              // (17.4): at the bound no estimate's rate points outward.
              if (p.Dhat.norm() >= limit) {
                const double outward = p.Dhat.normalized().dot(p.Dhat_rate);
                EXPECT_LE(outward, 1e-12 * p.Dhat_rate.norm()) << at << " vehicle " << i;
                at_bound += std::abs(outward) <= 1e-12 * p.Dhat_rate.norm();
              }
            }
            ++compared;
          }
      }
  EXPECT_EQ(compared, (9 * 2 + 7 * 2) * 8);
  EXPECT_GT(at_bound, 50);  // the projection of (17.4) was made, in many lanes
}

TEST(Controller, TheLawTakesFourLanesFromThreeVehiclesWhereTheCpuHasAvx) {
  // With or without the integral terms (§17).
  const auto reference = std::shared_ptr<const Reference>(paper_reference());
  for (std::size_t n = 1; n <= 5; ++n)
    for (const bool integral : {false, true}) {
      ControllerConfig c = relative_config(n);
      c.has_integral = integral;
      const Model model = paper_model(n, integral ? controller_blocks(c, n) : std::vector<FactorBlock>{});
      const bool avx = detail::make_quad_kernel(model, c, *reference) != nullptr;
      EXPECT_EQ(detail::make_law_kernel(model, c, *reference)->lanes(), avx && n >= 3 ? 4u : 2u)
          << n << " " << integral;
    }
}

TEST(Controller, FormationEquilibriumHoldsWithConstantThrust) {
  // Hover with n = 4 in the paper's formation, started at the equilibrium: q_i = q_id,
  // R_i = R_ci, all at rest. Errors stay at rounding level and thrusts constant.
  const std::size_t n = 4;
  const Model model = paper_model(n);
  ControllerConfig c = relative_config(n);
  c.s_d = e1;
  c.b1.assign(n, e1);
  const Vec3 point(0.0, 0.0, -2.0);
  GeometricController ctl(model, c, std::make_shared<HoverReference>(point));
  State x(n);
  x.y() = point;
  for (std::size_t i = 0; i < n; ++i) x.q(i) = c.r_d[i];  // Q = I at hover, s_d = e1
  ControlOutput out;
  ctl.compute(0.0, x, out);
  for (std::size_t i = 0; i < n; ++i) x.R(i) = out.vehicles[i].R_c;
  ctl.compute(0.0, x, out);
  std::vector<double> f0;
  for (const auto& v : out.vehicles) f0.push_back(v.f);
  ClosedLoop closed(model, ctl);
  auto integ = make_integrator("rkmk4", model.space_ptr());
  for (int k = 0; k < 3000; ++k) {
    integ->step(k * 1e-3, 1e-3, x, closed);
    if (k % 100 != 99) continue;
    ctl.compute((k + 1) * 1e-3, x, out);
    EXPECT_LT(out.e_y.norm(), 1e-12);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_LT(out.vehicles[i].e_q.norm(), 1e-12);
      EXPECT_LT(out.vehicles[i].e_R.norm(), 1e-12);
      EXPECT_NEAR(out.vehicles[i].f, f0[i], 1e-12 * f0[i]);
    }
  }
}

TEST(Controller, SingularitiesAreReportedByName) {
  const std::size_t n = 4;
  const Model model = paper_model(n);
  const auto hover = std::make_shared<HoverReference>(Vec3::Zero());
  State x(n);
  for (std::size_t i = 0; i < n; ++i) x.q(i) = spherical(90.0 * i, 30.0);
  Inputs u(n);
  const auto message = [&](ControllerConfig c, const State& s, const Model& m = paper_model(4)) {
    try {
      GeometricController ctl(m, c, hover);
      ctl.evaluate(0.0, s, u);
    } catch (const ControlSingularity& e) {
      return std::string(e.what());
    }
    return std::string("no singularity");
  };
  // (17): at hover F_d = -m_y g e3, so s_d = e3 is parallel to it.
  ControllerConfig c = relative_config(n);
  c.s_d = e3;
  EXPECT_NE(message(c, x).find("s_d is parallel to F_d"), std::string::npos);
  // (28): at hover b3 ≈ q_i ≈ tilted; b1 along the first link's thrust axis.
  c = relative_config(n);
  c.s_d = e1;
  GeometricController probe(model, c, hover);
  ControlOutput out;
  probe.compute(0.0, x, out);
  c.b1[2] = out.vehicles[2].R_c.col(2);
  EXPECT_NE(message(c, x).find("vehicle 3: b1 is parallel"), std::string::npos) << message(c, x);
  // (21): all actual links in the vertical plane x-z.
  c = inertial_config(n);
  State flat = x;
  for (std::size_t i = 0; i < n; ++i) flat.q(i) = spherical(i % 2 ? 180.0 : 0.0, 20.0 + 10.0 * i);
  EXPECT_NE(message(c, flat).find("S Sᵀ in (21) is singular"), std::string::npos);
  // (27): no gravity, at rest on the desired directions: nothing to push, u_i = 0.
  ModelParameters p = paper_model(n).parameters();
  p.g = 0.0;
  c = inertial_config(n);
  c.q_d_rate = 0.0;
  State rest(n);
  for (std::size_t i = 0; i < n; ++i) rest.q(i) = c.q_d[i];
  EXPECT_NE(message(c, rest, Model(p)).find("vehicle 1: the desired force u_i is zero"),
            std::string::npos);
}

TEST(Controller, InputsOfAnySizeAreSizedByTheController) {
  // A default-constructed Inputs is sized to the model's vehicles, not indexed out of
  // range; a state of another size is an error, not a crash.
  const std::size_t n = 4;
  const Model model = paper_model(n);
  GeometricController ctl(model, relative_config(n),
                          std::shared_ptr<const Reference>(paper_reference()));
  Inputs u, sized(n), wrong(7);
  ctl.evaluate(0.0, paper_initial_state(n), u);
  ctl.evaluate(0.0, paper_initial_state(n), sized);
  ctl.evaluate(0.0, paper_initial_state(n), wrong);
  ASSERT_EQ(u.vehicles.size(), n);
  ASSERT_EQ(wrong.vehicles.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(u.vehicles[i].f, sized.vehicles[i].f);
    EXPECT_EQ(wrong.vehicles[i].M, sized.vehicles[i].M);
  }
  EXPECT_THROW(ctl.evaluate(0.0, paper_initial_state(3), u), std::invalid_argument);
  EXPECT_THROW(GeometricController(model, relative_config(n), nullptr), std::invalid_argument);
}

TEST(Controller, ConfigErrorsNameTheKeyTheyConcern) {
  const std::size_t n = 4;
  const auto key_of = [&](const ControllerConfig& c, std::size_t count) {
    try {
      validate(c, count);
    } catch (const SpecError& e) {
      return e.key();
    }
    return std::string("accepted");
  };
  ControllerConfig c = relative_config(n);
  c.gains.k_q = -1.0;
  EXPECT_EQ(key_of(c, n), "gains.k_q");
  c = relative_config(n);
  c.r_d[1] = spherical(90.0, 90.0);
  EXPECT_EQ(key_of(c, n), "formation.2");
  c = relative_config(n);
  c.b1[2] = Vec3(0, 2, 0);
  EXPECT_EQ(key_of(c, n), "b1.3");
  c = relative_config(n);
  c.inverted = {true};
  EXPECT_EQ(key_of(c, n), "inverted");
  EXPECT_EQ(key_of(inertial_config(2), 2), "type");
  EXPECT_EQ(key_of(relative_config(n), n), "accepted");
}

TEST(Controller, ConfigViolatingTheFormationAssumptionsIsRejected) {
  const std::size_t n = 4;
  ControllerConfig c = relative_config(n);
  c.r_d[0] = spherical(10.0, 30.0);  // r_1d·e2 ≠ 0, (10)
  EXPECT_THROW(validate(c, n), std::invalid_argument);
  c = relative_config(n);
  c.r_d[1] = spherical(90.0, 90.0);  // r_2d·e3 = 0, (11); the sum is then off e3 too
  EXPECT_THROW(validate(c, n), std::invalid_argument);
  c = inertial_config(3);
  EXPECT_THROW(validate(c, 2), std::invalid_argument);  // inertial needs n ≥ 3
  EXPECT_NO_THROW(validate(relative_config(n), n));
  EXPECT_NO_THROW(validate(inertial_config(n), n));
}

TEST(Controller, RateHoldsTheInputsBetweenSamples) {
  // controller.rate = 100 Hz with h = 1 ms: inputs change only every 10 steps, at the
  // state of that instant. Logged every step for 0.5 s; a vehicle's thrust changes at
  // every sample and never in between. Over 10 s the hold's delay of up to 10 ms
  // leaves a residual error (about 4 mm on [9, 10] s) where continuous control
  // reaches 1e-10: it must stay below 1 cm, and above what continuous control leaves.
  const auto r = run_scenario("paper-relative-n4-simplified",
                              {"controller.rate=100", "log.every=0.001", "duration=0.5"});
  ASSERT_TRUE(r.outcome.ok) << r.outcome.error;
  std::size_t changes = 0;
  for (std::size_t k = 1; k < r.rows.size(); ++k) {
    const bool sample_time = std::lround(r.t(k) * 1000.0) % 10 == 0;
    const bool changed = r.at(k, "f1") != r.at(k - 1, "f1");
    ASSERT_TRUE(!changed || sample_time) << "thrust changed between samples at t = " << r.t(k);
    changes += changed;
  }
  EXPECT_EQ(changes, 50u);
  const auto held = run_scenario("paper-relative-n4-simplified", {"controller.rate=100"});
  ASSERT_TRUE(held.outcome.ok) << held.outcome.error;
  EXPECT_LT(held.max_over("e_y", 9.0, 10.0), 1e-2);
  EXPECT_GT(held.max_over("e_y", 9.0, 10.0), 1e-6);
}

TEST(Controller, ASampledDataRunConvergesAtTheIntegratorsOrder) {
  // A zero-order hold samples at t_k = k/rate at the state the step starts from, and
  // holds that input on every stage of every step of the period: on each step the field
  // is smooth, so the run converges at the order of the method (rkmk4, 4). A sample
  // taken at a stage inside a step, at x_n + h K_3 instead of x_{n+1}, and applied to
  // that stage, costs an O(h) error per period: order about 1.4 (measured 1.50 and 1.26
  // here before the hold sampled at step starts).
  // Measured: y(2 s) of paper-relative-n4 at controller.rate = 100 Hz, with h = 1e-3,
  // 5e-4, 2.5e-4 and 1.25e-4 s (10, 20, 40 and 80 steps per period); d_j = |y_j - y_{j+1}|
  // of successive runs, and the order log2(d_j / d_{j+1}) of the two pairs. For order 4,
  // d_j shrinks 16-fold; 3.5 leaves room for the asymptotic range starting late on this
  // run's fast initial transient (body rates up to 150 rad/s) while staying far above
  // what any first- or second-order error gives. Rounding (~1e-13 m over 16000 steps)
  // is far below the smallest d_j.
  const std::string path = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";
  std::vector<Vec3> y;
  for (const char* h : {"1e-3", "5e-4", "2.5e-4", "1.25e-4"}) {
    Simulator sim(load_scenario_file(
        path, {"controller.rate=100", std::string("integrator.step=") + h, "duration=2"}));
    ASSERT_TRUE(sim.run()) << sim.error();
    y.emplace_back(sim.state().y());
  }
  std::vector<double> d;
  for (std::size_t j = 0; j + 1 < y.size(); ++j) d.push_back((y[j] - y[j + 1]).norm());
  for (std::size_t j = 0; j + 1 < d.size(); ++j) {
    const double order = std::log2(d[j] / d[j + 1]);
    EXPECT_GE(order, 3.5) << "differences " << d[j] << " -> " << d[j + 1];
  }
}

TEST(Controller, ABoundedLoadErrorTakesA5mStepThatStopsOn28Without) {
  // One vehicle, relative law, a hover 5 m away: the paper's (16) asks for a force that
  // tips the vehicle over, and (28) becomes singular within half a second; with
  // controller.error_bound = 0.5 m the force stays bounded and the step converges.
  const std::string path =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/hover-equilibrium-n1.yaml";
  const std::vector<std::string> step{"controller={type: relative}",
                                      "reference={type: hover, point: [5, 0, -2]}", "duration=20"};
  {
    Simulator sim(load_scenario_file(path, step));
    EXPECT_FALSE(sim.run());
    EXPECT_NE(sim.error().find("(28)"), std::string::npos) << sim.error();
    EXPECT_LT(sim.time(), 1.0);
  }
  std::vector<std::string> bounded = step;
  bounded.push_back("controller.error_bound=0.5");
  Simulator sim(load_scenario_file(path, bounded));
  ASSERT_TRUE(sim.run()) << sim.error();
  // converged: |e_y| at the end within 1e-9 m (measured 3e-14)
  EXPECT_LT((sim.state().y() - Vec3(5, 0, -2)).norm(), 1e-9);
}

// docs/model.md §17 on the point load: the paper's four vehicles (relative formation,
// full model) hover against a constant force on the load with `controller.integral`
// at its defaults; the estimate Δ̄_y converges to the force and the load to the
// reference, the links' estimates keep nothing across their links (no force acts on
// the vehicles). As run, |e_y| decays at about 0.17/s: at 120 s it is 1.6e-10 m (full
// model) and 2.2e-10 m (simplified), the estimate within 5e-9 and 6e-9 N: the bounds
// 1e-6 (N, and m for e_y) leave a factor 100 or more. Without the terms the same force
// leaves the load 0.1 m or more off.
TEST(Controller, IntegralTermsCancelAConstantForceOnThePointLoad) {
  const Vec3 force(2.0, -1.0, 1.5);
  for (const char* model : {"full", "simplified"}) {
    const std::vector<std::string> sets = {
        "duration=120", "reference.type=hover", std::string("controller.model=") + model,
        "payload.external_force=[2, -1, 1.5]"};
    std::vector<std::string> with = sets;
    with.push_back("controller.integral.limit=0");
    const ScenarioRun r = run_scenario("paper-relative-n4", with);
    ASSERT_FALSE(r.rows.empty()) << model;
    const std::size_t last = r.rows.size() - 1;
    std::printf("%s: |e_y| %.2e m, |Dhat_y - D| %.2e N\n", model, r.at(last, "e_y"),
                (r.vec(last, "Dhat_y") - force).norm());
    EXPECT_LT(r.at(last, "e_y"), 1e-6) << model;
    EXPECT_LT((r.vec(last, "Dhat_y") - force).norm(), 1e-6) << model;
    for (std::size_t i = 1; i <= 4; ++i) {
      const std::string v = std::to_string(i);
      const Vec3 q = r.vec(last, "q" + v), D = r.vec(last, "Dhat" + v);
      EXPECT_LT((D - D.dot(q) * q).norm(), 1e-6) << model << " vehicle " << i;
    }
    const ScenarioRun without = run_scenario("paper-relative-n4", sets);
    EXPECT_GT(without.at(without.rows.size() - 1, "e_y"), 0.1) << model;
  }
}

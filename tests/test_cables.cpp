// Cables that go slack (docs/model.md §13): the free flight of a slack cable's load
// against the ballistic law, the event time against its analytic root, the tautening
// impulse against momentum and the inelastic energy loss, the impulse problem against
// enumeration, and a cable that stays taut against the rigid link.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <tuple>
#include <vector>

#include "../src/sim/crossing_root.hpp"
#include "multilift/control/open_loop.hpp"
#include "multilift/io/scenario_yaml.hpp"
#include "multilift/model/dynamics.hpp"
#include "multilift/model/link_problems.hpp"
#include "multilift/sim/simulator.hpp"

using namespace multilift;

namespace {

constexpr double g = 9.81, m_y = 0.4, m_v = 0.755, l = 1.0;

std::shared_ptr<const Model> one_cable(double restitution) {
  ModelParameters p;
  p.m_y = m_y;
  p.g = g;
  p.vehicles.push_back({m_v, Vec3(0.082, 0.0845, 0.1377).asDiagonal(), l, {}, {}});
  p.vehicles.back().link = {.type = "cable", .restitution = restitution};
  return std::make_shared<Model>(p);
}

// The vehicle hovers (f = m g, R = I) with its cable slack at distance ell0 below it, the
// load thrown up toward it at v0 (e3 points down).
Simulator thrown_load(const std::shared_ptr<const Model>& model, double ell0, double v0,
                      double duration) {
  State x(model->space_ptr());
  x.y() = Vec3(0, 0, 0);
  x.y_dot() = Vec3(0, 0, -v0);
  x.q(0) = Vec3(0, 0, 1);
  x.omega(0).setZero();
  x.R(0).setIdentity();
  x.Omega(0).setZero();
  double* c = x.data() + model->link_x(0);
  Eigen::Map<Vec3>{c} = ell0 * Vec3::UnitZ();     // r = y - x: the load below the vehicle
  Eigen::Map<Vec3>{c + 3} = -v0 * Vec3::UnitZ();  // ṙ = ẏ - ẋ with the vehicle at rest
  x.set_mode(model->link_mode(0), slack_mode);
  Inputs u(1);
  u.vehicles[0].f = m_v * g;
  return Simulator(model, std::make_unique<OpenLoop>(u), x, "rkmk4", {duration, 1e-3, 1});
}

// Every active set of the problem z >= 0, w = b - A z <= 0, z·w = 0 tried in turn: the
// solutions found (a P-matrix problem has exactly one), the last one in `z`.
int enumerate_lcp(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& z,
                  double tol) {
  const int m = static_cast<int>(b.size());
  int found = 0;
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> in;
    for (int j = 0; j < m; ++j)
      if (mask >> j & 1) in.push_back(j);
    Eigen::VectorXd zz = Eigen::VectorXd::Zero(m);
    if (!in.empty()) {
      Eigen::MatrixXd Ab(in.size(), in.size());
      Eigen::VectorXd bb(in.size());
      for (std::size_t r = 0; r < in.size(); ++r) {
        bb(r) = b(in[r]);
        for (std::size_t c = 0; c < in.size(); ++c) Ab(r, c) = A(in[r], in[c]);
      }
      const Eigen::VectorXd s = Ab.ldlt().solve(bb);
      for (std::size_t r = 0; r < in.size(); ++r) zz(in[r]) = s(r);
    }
    const Eigen::VectorXd w = b - A * zz;
    bool ok = true;
    for (int j = 0; j < m; ++j) ok &= (mask >> j & 1) ? zz(j) >= -tol : w(j) <= tol;
    if (ok) {
      ++found;
      z = zz;
    }
  }
  return found;
}

double momentum_z(const Model& m, const State& x) {
  return m.m_y() * x.y_dot().z() + m.m(0) * vehicle_velocity(m, x, 0).z();
}

}  // namespace

TEST(Cables, ASlackLoadFliesBallisticallyAndTheEventIsAtTheRoot) {
  // ℓ(t) = ℓ0 - v0 t + ½ g t² reaches l at t* = (v0 + sqrt(v0² + 2 g (l - ℓ0))) / g. RK4 is
  // exact on this quadratic, so y(t) agrees with y0 + v0 t + ½ g t² e3 to rounding
  // (1e-12), and the event, located to 1e-13 s, to 1e-10 s.
  const auto model = one_cable(0.0);
  const double ell0 = 0.5, v0 = 1.0;
  const double t_star = (v0 + std::sqrt(v0 * v0 + 2 * g * (l - ell0))) / g;
  Simulator sim = thrown_load(model, ell0, v0, 1.0);
  while (sim.time() < t_star - 2e-3) {
    ASSERT_TRUE(sim.step()) << sim.error();
    const double t = sim.time();
    EXPECT_NEAR(sim.state().y().z(), -v0 * t + 0.5 * g * t * t, 1e-12) << t;
    EXPECT_NEAR(sim.state().y().x(), 0.0, 1e-15);
    EXPECT_TRUE(link_free(*model, sim.state(), 0));
  }
  while (sim.time() < t_star + 2e-3) ASSERT_TRUE(sim.step()) << sim.error();
  // Slack from t = 0 (the state says so), then taut once.
  ASSERT_EQ(sim.cable_events().size(), 2u);
  EXPECT_FALSE(sim.cable_events().front().taut);
  EXPECT_EQ(sim.cable_events().front().t, 0.0);
  const CableEvent& e = sim.cable_events().back();
  EXPECT_TRUE(e.taut);
  EXPECT_NEAR(e.t, t_star, 1e-10);
  // e = 0: the load and the vehicle move together along the cable after it.
  EXPECT_FALSE(link_free(*model, sim.state(), 0));
  const double rate = -v0 + g * t_star;  // ℓ̇⁻ at the event
  const double mu = 1.0 / (1.0 / m_y + 1.0 / m_v);
  EXPECT_NEAR(e.impulse, mu * rate, 1e-9);
}

TEST(Cables, TheImpulseConservesMomentumAndLosesTheInelasticEnergy) {
  // Across the impact alone: m_y ẏ + m_i ẋ_i conserved to 1e-12; the post-impact rate is
  // -e times the pre-impact one; the kinetic energy lost is ½ μ (1 - e²) ℓ̇⁻², with the
  // reduced mass μ = (1/m_y + 1/m_i)⁻¹.
  for (double e : {0.0, 0.3, 1.0}) {
    const auto model = one_cable(e);
    Simulator sim = thrown_load(model, 0.999, -0.5, 0.1);  // lengthening at 0.5 m/s
    State x = sim.state();
    x.data()[model->link_x(0) + 2] = l;  // r = l e3: at the instant it reaches l
    const double before_p = momentum_z(*model, x);
    const double before_T = 0.5 * m_y * x.y_dot().squaredNorm() +
                            0.5 * m_v * vehicle_velocity(*model, x, 0).squaredNorm();
    const double rate = Vec3::UnitZ().dot(x.y_dot() - vehicle_velocity(*model, x, 0));
    const Tautening r = apply_tautening(*model, x, {1});
    const double after_T = 0.5 * m_y * x.y_dot().squaredNorm() +
                           0.5 * m_v * vehicle_velocity(*model, x, 0).squaredNorm();
    const double after_rate = Vec3(x.q(0)).dot(x.y_dot() - vehicle_velocity(*model, x, 0));
    const double mu = 1.0 / (1.0 / m_y + 1.0 / m_v);
    EXPECT_NEAR(momentum_z(*model, x), before_p, 1e-12) << e;
    EXPECT_NEAR(after_rate, -e * rate, 1e-12) << e;
    EXPECT_NEAR(before_T - after_T, 0.5 * mu * (1 - e * e) * rate * rate, 1e-12) << e;
    EXPECT_NEAR(r.impulse[0], mu * (1 + e) * rate, 1e-12) << e;
    EXPECT_EQ(static_cast<bool>(r.slack[0]), e > 0) << e;  // a bounce leaves it slack
  }
}

TEST(Cables, TheImpulseProblemMatchesEnumeration) {
  // Random symmetric positive-definite problems of 2 and 3 links, some rows pointing
  // away: the pivoting solution satisfies the conditions, and equals the one subset of
  // the 2^m that does (found by trying them all).
  std::srand(7);
  auto uniform = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::MatrixXd G = Eigen::MatrixXd::NullaryExpr(m, m, [&] { return uniform(); });
      const Eigen::MatrixXd A = G * G.transpose() + 0.1 * Eigen::MatrixXd::Identity(m, m);
      const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(m, [&] { return uniform(); });
      const Eigen::VectorXd z = solve_impulse_lcp(A, b, std::vector<char>(m, 0));
      Eigen::VectorXd brute;
      const int found = enumerate_lcp(A, b, brute, 1e-12);
      ASSERT_EQ(found, 1) << "a P-matrix problem has exactly one solution";
      EXPECT_LT((z - brute).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Cables, ACableThatStaysTautIsTheRigidLink) {
  // The hover equilibrium keeps its tension m_y g > 0: on a cable it never goes slack,
  // and the run equals the rigid one to 1e-12 (the same operations on the taut path).
  const std::string base =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/hover-equilibrium-n1.yaml";
  Simulator rigid(load_scenario_file(base, {"duration=2", "payload.velocity=[0.3, 0, 0]"}));
  Simulator cable(load_scenario_file(
      base, {"duration=2", "payload.velocity=[0.3, 0, 0]", "vehicles.1.link={type: cable}"}));
  ASSERT_TRUE(rigid.run());
  ASSERT_TRUE(cable.run());
  EXPECT_TRUE(cable.cable_events().empty());
  for (std::size_t k = 0; k < rigid.state().size(); ++k)
    EXPECT_NEAR(cable.state().data()[k], rigid.state().data()[k], 1e-12) << k;
}

TEST(Cables, ThePaperRunOnCablesKeepsItsCablesWithinLengthAndPulling) {
  // |x_i - y| <= l_i (1 + 1e-9) and tension >= 0 at every logged instant; events happen
  // (the paper's start compresses links 1 and 2) and the run still converges.
  const std::string base = std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/paper-relative-n4.yaml";
  std::vector<std::string> sets = {"duration=4"};
  for (int i = 1; i <= 4; ++i)
    sets.push_back("vehicles." + std::to_string(i) + ".link={type: cable}");
  Simulator sim(load_scenario_file(base, sets));
  struct Check final : SampleSink {
    const Simulator* sim;
    std::size_t rows = 0;
    void write(std::span<const double> row) override {
      ++rows;
      const LogSchema& s = sim->schema();
      for (std::size_t i = 0; i < 4; ++i) {
        const std::string k = std::to_string(i + 1);
        const double l_i = sim->model().l(i);
        EXPECT_LE(row[s.column("distance" + k)], l_i * (1 + 1e-9));
        EXPECT_GE(row[s.column("tension" + k)], 0.0);
        const Vec3 x(row[s.column("x" + k + "_x")], row[s.column("x" + k + "_y")],
                     row[s.column("x" + k + "_z")]);
        const Vec3 y(row[s.column("y_x")], row[s.column("y_y")], row[s.column("y_z")]);
        EXPECT_NEAR((x - y).norm(), row[s.column("distance" + k)], 1e-12);
      }
    }
  } check;
  check.sim = &sim;
  ASSERT_TRUE(sim.run(&check)) << sim.error();
  EXPECT_EQ(check.rows, 401u);
  EXPECT_GE(sim.cable_events().size(), 4u);
}

TEST(Cables, WithoutInputsEnergyIsKeptBetweenEventsAndNeverGainedAtOne) {
  // Two vehicles on cables in free fall (no thrust), thrown apart from the load so that
  // both cables snap taut (e = 0.5) and the system tumbles: the kinetic energy about the
  // centre of mass is constant between events (to the integrator's 1e-9 over the run)
  // and does not grow at an event (beyond rounding, 1e-12).
  ModelParameters p;
  p.m_y = m_y;
  p.g = g;
  for (int i = 0; i < 2; ++i) {
    p.vehicles.push_back({m_v, Vec3(0.082, 0.0845, 0.1377).asDiagonal(), l, {}, {}});
    p.vehicles.back().link = {.type = "cable", .restitution = 0.5};
  }
  const auto model = std::make_shared<Model>(p);
  State x(model->space_ptr());
  x.y_dot() = Vec3(0.1, 0, 0);
  const Vec3 q[2] = {Vec3(1, 0, 0), Vec3(0, -0.6, 0.8)};
  for (std::size_t i = 0; i < 2; ++i) {
    x.q(i) = q[i];
    x.R(i).setIdentity();
    x.Omega(i) = Vec3(0.1, 0.2, 0.3);
    double* c = x.data() + model->link_x(i);
    const Vec3 across = q[i].unitOrthogonal() * 0.7;  // ω
    Eigen::Map<Vec3>{c} = 0.6 * q[i];
    Eigen::Map<Vec3>{c + 3} =
        (0.8 + 0.3 * static_cast<double>(i)) * q[i] + 0.6 * across.cross(q[i]);  // lengthening
    x.set_mode(model->link_mode(i), slack_mode);
  }
  Simulator sim(model, std::make_unique<OpenLoop>(Inputs(2)), x, "rkmk4", {3.0, 1e-3, 1});
  double T = internal_kinetic_energy(*model, sim.state()), drift = 0.0;
  std::size_t events = 0;
  while (sim.time() < 3.0 - 1e-9) {
    ASSERT_TRUE(sim.step()) << sim.error();
    const double T_next = internal_kinetic_energy(*model, sim.state());
    if (sim.cable_events().size() > events) {
      EXPECT_LE(T_next, T + 1e-12) << "an event at t = " << sim.time();
      events = sim.cable_events().size();
    } else {
      drift += std::abs(T_next - T);
    }
    T = T_next;
  }
  EXPECT_GE(events, 2u);
  EXPECT_LT(drift, 1e-9);
  RecordProperty("events", static_cast<int>(events));
  RecordProperty("drift", std::to_string(drift));
}

TEST(Cables, LinksSnappingTautTogetherTakeTheEnumeratedImpulses) {
  // Two and three cables reach their length at the same instant, lengthening at
  // different rates in different directions (one already taut when there are three):
  // the impulses equal those of the one active set that enumeration finds for the same
  // A and b (built here from the definitions), momentum is kept to 1e-12, and every
  // link ends taut or separating.
  for (std::size_t n : {2u, 3u}) {
    ModelParameters p;
    p.m_y = m_y;
    p.g = g;
    for (std::size_t i = 0; i < n; ++i) {
      p.vehicles.push_back(
          {m_v + 0.1 * static_cast<double>(i), Mat3::Identity() * 0.08, l, {}, {}});
      p.vehicles.back().link = {.type = "cable", .restitution = 0.2};
    }
    const Model model(p);
    State x(model.space_ptr());
    x.y_dot() = Vec3(0.3, -0.2, 0.5);
    const Vec3 q[3] = {Vec3(1, 0, 0), Vec3(0, 0.6, 0.8), Vec3(-0.6, 0, 0.8)};
    const double rates[3] = {0.9, 0.4, 0.0};
    std::vector<char> snapping(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 w = q[i].unitOrthogonal() * 0.5;
      x.q(i) = q[i];
      x.R(i).setIdentity();
      snapping[i] = rates[i] > 0;
      if (!snapping[i]) {  // the third is taut already
        x.omega(i) = w;
        continue;
      }
      double* c = x.data() + model.link_x(i);
      Eigen::Map<Vec3>{c} = l * q[i];
      Eigen::Map<Vec3>{c + 3} = rates[i] * q[i] + l * w.cross(q[i]);
      x.set_mode(model.link_mode(i), slack_mode);
    }
    Vec3 p_before = m_y * x.y_dot();
    for (std::size_t i = 0; i < n; ++i) p_before += model.m(i) * vehicle_velocity(model, x, i);
    Eigen::MatrixXd A(n, n);
    Eigen::VectorXd b(n);
    for (std::size_t r = 0; r < n; ++r) {
      b(r) = snapping[r] ? (1 + 0.2) * rates[r] : 0.0;
      for (std::size_t c = 0; c < n; ++c)
        A(r, c) = q[r].dot(q[c]) / m_y + (r == c ? 1.0 / model.m(r) : 0.0);
    }
    Eigen::VectorXd brute;
    const int found = enumerate_lcp(A, b, brute, 1e-15);
    ASSERT_EQ(found, 1);
    const Tautening r = apply_tautening(model, x, snapping);
    Vec3 p_after = m_y * x.y_dot();
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(r.impulse[i], brute(static_cast<Eigen::Index>(i)), 1e-12) << n << " " << i;
      p_after += model.m(i) * vehicle_velocity(model, x, i);
      const double after = Vec3(x.q(i)).dot(x.y_dot() - vehicle_velocity(model, x, i));
      EXPECT_LE(after, 1e-12);  // no link left lengthening beyond its length
    }
    EXPECT_LT((p_after - p_before).norm(), 1e-12) << n;
  }
}

TEST(Cables, AVehiclePassingThroughItsLoadLeavesNothingNonFinite) {
  // Without inputs, load and vehicle fly at each other on a slack cable and pass at
  // 1e-9 m (and, in a second run, exactly through one another): the relative motion is
  // straight, r(t) = r0 + ṙ0 t to rounding, every logged number stays finite, the
  // logged direction stays a unit vector, and the cable snaps taut on the far side.
  for (double miss : {1e-9, 0.0}) {
    const auto model = one_cable(0.0);
    State x(model->space_ptr());
    x.q(0) = Vec3(0, 0, 1);
    x.R(0).setIdentity();
    double* c = x.data() + model->link_x(0);
    const Vec3 r0(miss, 0, 0.5), r_dot(0, 0, -1);
    Eigen::Map<Vec3>{c} = r0;
    Eigen::Map<Vec3>{c + 3} = r_dot;
    x.set_mode(model->link_mode(0), slack_mode);
    x.y_dot() = Vec3(0, 0, -0.5);
    Simulator sim(model, std::make_unique<OpenLoop>(Inputs(1)), x, "rkmk4", {1.6, 1e-3, 1});
    struct Finite final : SampleSink {
      const Simulator* sim;
      void write(std::span<const double> row) override {
        for (double v : row) ASSERT_TRUE(std::isfinite(v));
        const LogSchema& s = sim->schema();
        EXPECT_NEAR(
            Vec3(row[s.column("q1_x")], row[s.column("q1_y")], row[s.column("q1_z")]).norm(), 1.0,
            1e-12);
      }
    } finite;
    finite.sim = &sim;
    while (sim.time() < 1.0 - 1e-9) {
      ASSERT_TRUE(sim.step()) << sim.error();
      finite.write(sim.sample());
      if (link_free(*model, sim.state(), 0) && sim.time() < 1.4) {
        const Vec3 r = free_r(*model, sim.state(), 0);
        EXPECT_LT((r - (r0 + sim.time() * r_dot)).norm(), 1e-12) << sim.time();
      }
    }
    ASSERT_TRUE(sim.run(&finite)) << sim.error();
    // |r| = l again on the far side at t = (0.5 + 1) / 1 s (miss² is below rounding).
    bool caught = false;
    for (const CableEvent& e : sim.cable_events())
      caught |= e.taut && std::abs(e.t - 1.5) < 1e-10 && e.impulse > 0;
    EXPECT_TRUE(caught);
  }
}

namespace {

// One link's margin as a function of the step length s, for the root finder alone.
struct Margins {
  std::vector<double (*)(double)> links;
  int calls = 0;
  void operator()(double s, std::vector<double>& g) {
    ++calls;
    for (std::size_t i = 0; i < links.size(); ++i) g[i] = links[i](s);
  }
};

// Brackets the first crossing in [0, 1e-2] to 1e-13 s from the margins at both ends.
std::pair<double, double> bracket(Margins& m, int& trials) {
  std::vector<double> g_a(m.links.size()), g_b(m.links.size()), g_c(m.links.size());
  for (std::size_t i = 0; i < m.links.size(); ++i)
    g_a[i] = m.links[i](0.0), g_b[i] = m.links[i](1e-2);
  CrossingBracket w{0.0, 1e-2, g_a, g_b, g_c};
  trials = bracket_crossing(m, w, 1e-13, 64);
  EXPECT_FALSE(crossed(g_a)) << "the margins at a are the ones at its end";
  EXPECT_TRUE(crossed(g_b));
  return {w.a, w.b};
}

constexpr double s_star = 3.7e-3;  // where the margins below cross [s]

// [a, b] holds the root and is at most the tolerance, 1e-13 s, wide.
void expect_brackets(double a, double b, double root) {
  EXPECT_LE(b - a, 1e-13);
  EXPECT_LE(a, root);
  EXPECT_GT(b, root);
}

}  // namespace

TEST(CableEvents, TheRootFinderBracketsASmoothCrossingInAFewTrials) {
  // A curved margin (a lengthening cable, ℓ - l = v (s - s*) + ½ a (s - s*)² with
  // v = 0.5 m/s, a = 40 m/s²): the bracket [a, b] holds s*, is at most 1e-13 s wide, and
  // took at most 12 trials, where halving 1e-2 s to 1e-13 s takes 37. TOMS 748 converges
  // superlinearly (order 1.65 per trial): from a first secant error of ~1e-4 s, 1e-13 s
  // is about 6 trials on; 12 leaves room for the closing steps.
  Margins m{{[](double s) { return 0.5 * (s - s_star) + 20.0 * (s - s_star) * (s - s_star); }}};
  int trials = 0;
  const auto [a, b] = bracket(m, trials);
  expect_brackets(a, b, s_star);
  EXPECT_LE(trials, 12);
  EXPECT_EQ(trials, m.calls);
  RecordProperty("trials", trials);
}

TEST(CableEvents, TheFirstLinkToCrossIsFoundNotTheOneWithTheLargestMargin) {
  // Link 1 crosses at s* slowly (1e-3 m/s); link 2 crosses at 2 s* fast (100 N/s, a
  // tension), so at the end of the step its margin is 1e5 times larger, and the largest
  // margin over the links has a kink at 2 s*. The bracket holds s*, the first crossing,
  // to 1e-13 s; on these straight margins link 1's secant is s* itself, so at most 4
  // trials (one on s*, the rest to close the bracket).
  Margins m{{[](double s) { return 1e-3 * (s - s_star); },
             [](double s) { return 100.0 * (s - 2.0 * s_star); }}};
  int trials = 0;
  const auto [a, b] = bracket(m, trials);
  expect_brackets(a, b, s_star);
  EXPECT_LE(trials, 4);
  RecordProperty("trials", trials);
}

TEST(CableEvents, AMarginFlatAtZeroBesideItsRootIsBracketedWhereItTurnsPositive) {
  // |r| - l rounds to multiples of 2^-52 m (the spacing of doubles at 1 m), so a cable
  // lengthening at 1e-4 m/s has a margin of exactly 0 for 2.2e-12 s before it crosses:
  // 22 tolerances in which no slope is seen. The bracket ends where the margin turns
  // positive, 1e-13 s wide, in fewer trials than halving (37).
  Margins m{{[](double s) {
    const double q = std::ldexp(1.0, -52);
    return q * std::floor(1e-4 * (s - s_star) / q);
  }}};
  int trials = 0;
  const auto [a, b] = bracket(m, trials);
  EXPECT_LE(b - a, 1e-13);
  EXPECT_FALSE(m.links[0](a) > 0.0);
  EXPECT_GT(m.links[0](b), 0.0);
  EXPECT_LT(trials, 37);
  RecordProperty("trials", trials);
}

TEST(CableEvents, AMarginThatDipsOrIsNotFiniteStillGivesABracket) {
  // A cable just let go (margin -1e-13 m) that first shortens, then lengthens and
  // crosses: far from linear on the step, the worst case for interpolation, bracketed in
  // fewer trials than halving (37); and a margin that is NaN before s* (a failed
  // evaluation), which leaves nothing to interpolate: the bracket still holds the
  // crossing, by halving (37 trials).
  Margins dip{{[](double s) { return -1e-13 - 0.2 * s + 40.0 * s * s; }}};
  int trials = 0;
  const double root = (0.2 + std::sqrt(0.04 + 160e-13)) / 80.0;
  auto [a, b] = bracket(dip, trials);
  expect_brackets(a, b, root);
  EXPECT_LT(trials, 37);
  RecordProperty("dip_trials", trials);
  Margins nan{{[](double s) { return s < s_star ? std::nan("") : s - s_star; }}};
  std::tie(a, b) = bracket(nan, trials);
  expect_brackets(a, b, s_star);
  EXPECT_LE(trials, 37);
  RecordProperty("nan_trials", trials);
}

TEST(CableEvents, BouncesAccumulateAtTheRatioOfRestitutionWithoutAZenoStop) {
  // The hovering vehicle is not accelerated while its cable is slack and the load falls
  // at g: ℓ is a ball bouncing under g with restitution e = 0.5 on a floor at l. A bounce
  // leaves the cable at ℓ = l shortening at u = e ℓ̇⁻ (ℓ̇⁻ = Λ / (μ (1 + e)) from the
  // logged impulse), and it snaps again at l (1 + 1e-13), the snap margin: the flight is
  // (u + sqrt(u² + 2 g l 1e-13)) / g, about 2u/g, and a flight is about e times the one
  // before. RK4 is exact on the quadratic and each event is switched 1e-13 to 2e-13 s
  // after its root, so every flight agrees with the law to 1e-12 s. The bounces
  // accumulate (flights down to 2e-5 s, each still 2e4 times the 1e-9 s of the Zeno rule)
  // and stop where the rate left is below 0.1 mm/s: the run ends taut.
  const double e = 0.5, mu = 1.0 / (1.0 / m_y + 1.0 / m_v);
  const auto model = one_cable(e);
  Simulator sim = thrown_load(model, 0.5, 1.0, 2.0);
  ASSERT_TRUE(sim.run()) << sim.error();
  std::vector<CableEvent> snaps;
  for (const CableEvent& ev : sim.cable_events())
    if (ev.taut) snaps.push_back(ev);
  ASSERT_GE(snaps.size(), 10u);
  for (std::size_t k = 1; k < snaps.size(); ++k) {
    const double u = e * snaps[k - 1].impulse / (mu * (1 + e));
    const double flight = (u + std::sqrt(u * u + 2 * g * l * 1e-13)) / g;
    EXPECT_NEAR(snaps[k].t - snaps[k - 1].t, flight, 1e-12) << k;
  }
  EXPECT_LT(snaps.back().t - snaps[snaps.size() - 2].t, 1e-4);
  EXPECT_FALSE(link_free(*model, sim.state(), 0));
  RecordProperty("bounces", static_cast<int>(snaps.size()));
}

TEST(CableEvents, CrossingsWithinTheToleranceAreOneEvent) {
  // The tossed load's cables 2 and 3 are mirror images and snap taut together at
  // t = 0.3111 s, lengthening at about 2.8 m/s. Cable 3 made 1e-13 m longer reaches its
  // length 3.6e-14 s later, within the 1e-13 s tolerance: still one instant, and the
  // two impulses equal to 1e-9 (the mirror pair's). Made 1e-9 m longer (3.6e-10 s
  // later), it is an event of its own after cable 2's.
  const std::string base =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/tossed-load-n3-cables.yaml";
  for (const char* longer : {"1.0000000000001", "1.000000001"}) {
    Simulator sim(load_scenario_file(
        base, {"duration=0.32", std::string("vehicles.3.link_length=") + longer}));
    ASSERT_TRUE(sim.run()) << sim.error();
    const CableEvent *two = nullptr, *three = nullptr;
    for (const CableEvent& ev : sim.cable_events()) {
      if (ev.taut && ev.link == 1 && !two) two = &ev;
      if (ev.taut && ev.link == 2 && !three) three = &ev;
    }
    ASSERT_TRUE(two && three) << longer;
    const bool together = std::string(longer) == "1.0000000000001";
    EXPECT_NEAR(two->t, 0.31113, 1e-5);
    if (together) {
      EXPECT_EQ(two->t, three->t);
      EXPECT_NEAR(two->impulse, three->impulse, 1e-9 * two->impulse);
    } else {
      EXPECT_GT(three->t - two->t, 1e-10);
    }
  }
}

TEST(CableEvents, AZenoSequenceStopsTheRunAtOnce) {
  // The tossed load put 111 km (and, in a second run, 222 km) below its reference: the
  // controller's forces swing two cables taut in turn at intervals halving toward an
  // instant (t = 3.25e-5 s; 2.185e-3 s), then every 3e-11 s (alternately 8e-10 and
  // 1.4e-9 s). The run fails naming a Zeno sequence once 64 events fall within 1e-6 s,
  // not after the 1024 events of a step (which took 30 times as long under the
  // sanitizers).
  const std::string base =
      std::string(MULTILIFT_SOURCE_DIR) + "/scenarios/tossed-load-n3-cables.yaml";
  for (const auto& [position, at] :
       {std::pair{"[0, 1011, 111112e3]", "3.25"}, std::pair{"[5, 0, 222224]", "0.00218"}}) {
    Simulator sim(load_scenario_file(base, {std::string("payload.position=") + position}));
    sim.run();
    EXPECT_EQ(sim.status(), Status::failed);
    EXPECT_NE(sim.error().find("a Zeno sequence: 64 events within 1e-6 s, the last at t = " +
                               std::string(at)),
              std::string::npos)
        << sim.error();
  }
}

// Where a vehicle may start is the link kind's to say (LinkKind::check_start), with these
// messages: a cable spans at most its length and starts taut at rest along it; a rod
// spans its length.
TEST(CableSpec, TheStartingSpanIsCheckedByTheLinksKind) {
  const std::string yaml = R"(
name: spans
duration: 0.1
payload: {mass: 0.4}
vehicles:
  - {mass: 0.755, inertia: [0.082, 0.0845, 0.1377], link_length: 0.6, link: {type: cable}}
controller: {type: open-loop, thrust: [11]}
)";
  const auto rejection = [&](const std::string& set) -> std::string {
    try {
      parse_scenario(yaml, "spans.yaml", {set});
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(rejection("vehicles.1.link.distance=2")
                .find("a cable cannot span more than its link_length = 0.6 m, found 2"),
            std::string::npos);
  EXPECT_NE(
      rejection("vehicles.1.link.distance_rate=1").find("a taut cable's span does not change"),
      std::string::npos);
  EXPECT_EQ(rejection("vehicles.1.link.distance=0.5"), "") << "a cable may start slack";
  EXPECT_NE(rejection("vehicles.1.link={type: rigid, distance: 0.5}")
                .find("applies to a cable (type: cable) only: a rigid link spans link_length"),
            std::string::npos);
  EXPECT_NE(rejection("vehicles.1.link={type: rigid, distance: 2}").find("cannot span more"),
            std::string::npos);
  EXPECT_EQ(rejection("vehicles.1.link={type: elastic, stiffness: 100, distance: 2}"), "")
      << "an elastic cable may start stretched";
}

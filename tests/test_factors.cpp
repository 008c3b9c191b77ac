// The factors of the state space (model/state_space.hpp, docs/model.md §6) against the
// axioms of a Lie group acting on a manifold, in the spirit of manif's and Sophus' test
// suites, for every factor the library offers: the action by ξ = 0 is the identity, the
// derivative of t ↦ exp(tξ)·x at 0 is the time derivative of the field whose algebra
// element is ξ, the action and the projection keep the constraints, the bracket is a Lie
// bracket and the one of the action (exp(a)·exp(b)·x = exp(a + b + ½[a, b] + …)·x), and
// finite() flags every non-finite coordinate. Every check works on blocks of several
// elements drawn from fixed seeds, as the integrators call the factors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "multilift/geometry/so3.hpp"
#include "multilift/model/state_space.hpp"

using namespace multilift;

namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();
using Vector = std::vector<double>;

// Every factor the library offers, one line each: a new factory is a new line here. Rⁿ
// is made by two classes (a kernel for n = 3 and 6, a run-time dimension otherwise), so
// both are listed.
struct FactorCase {
  const char* label;
  std::shared_ptr<const Factor> (*make)();
};
void PrintTo(const FactorCase& c, std::ostream* os) {
  *os << c.label;
}
const FactorCase factor_cases[] = {
    {"R1", [] { return euclidean_factor(1); }},
    {"R3", [] { return euclidean_factor(3); }},
    {"R4", [] { return euclidean_factor(4); }},  // lagged rotors
    {"R6", [] { return euclidean_factor(6); }},  // the load
    {"R7", [] { return euclidean_factor(7); }},  // slack cables
    {"TS2", sphere_tangent_factor},
    {"SO3", rotation_factor},
    {"Vehicle", vehicle_factor},
};

// What the tests know of each kind of manifold, by the name its factor reports (a
// bundle's name joins its kernels' with " x "): its sizes, how far a point is from it
// (0 on it), and how a field written in its slot is made one that is tangent to it.
struct Kernel {
  std::size_t nx = 0, na = 0;
  bool abelian = false;
  double (*violation)(const double* x) = nullptr;
  void (*tangent)(const double* x, double* f) = nullptr;
};

double no_constraint(const double*) {
  return 0.0;
}
void any_field(const double*, double*) {}

// |q| = 1 and q·ω = 0, the latter relative to |ω|.
double sphere_tangent_violation(const double* x) {
  const Eigen::Map<const Vec3> q(x), omega(x + 3);
  return std::max(std::abs(q.norm() - 1.0), std::abs(q.dot(omega)) / (1.0 + omega.norm()));
}
// A field on TS² has ω̇ ⊥ q (d/dt q·ω = q·ω̇ on the manifold); the first half of the
// slot is not read (state_space.hpp), so it is left as drawn.
void sphere_tangent_field(const double* x, double* f) {
  const Eigen::Map<const Vec3> q(x);
  Eigen::Map<Vec3> omega_dot(f + 3);
  omega_dot -= q.dot(omega_dot) * q;
}
// RᵀR = I and det R = 1.
double rotation_violation(const double* x) {
  const Eigen::Map<const Mat3> R(x);
  return std::max(orthogonality_error(R), std::abs(R.determinant() - 1.0));
}

bool kernel_named(const std::string& name, Kernel& k) {
  if (name == "TS^2") {
    k = {6, 6, false, sphere_tangent_violation, sphere_tangent_field};
    return true;
  }
  if (name == "SO(3)") {
    k = {9, 3, false, rotation_violation, any_field};
    return true;
  }
  if (name.size() > 2 && name.rfind("R^", 0) == 0 &&
      std::all_of(name.begin() + 2, name.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const std::size_t d = std::stoul(name.substr(2));
    k = {d, d, true, no_constraint, any_field};
    return true;
  }
  return false;
}

// The kernels of a factor, from its name; empty if one is unknown to these tests.
std::vector<Kernel> kernels_of(const Factor& f) {
  std::vector<Kernel> out;
  const std::string name = f.name(), sep = " x ";
  for (std::size_t begin = 0;;) {
    const std::size_t end = name.find(sep, begin);
    Kernel k;
    if (!kernel_named(name.substr(begin, end - begin), k)) return {};
    out.push_back(k);
    if (end == std::string::npos) return out;
    begin = end + sep.size();
  }
}

double max_abs(const Vector& v) {
  double m = 0.0;
  for (double e : v) m = std::max(m, std::abs(e));
  return m;
}
double max_difference(const Vector& a, const Vector& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

class FactorAxioms : public ::testing::TestWithParam<FactorCase> {
 protected:
  // Every check works on a block of `count` elements, as the integrators call it.
  static constexpr std::size_t count = 3;
  // Random points and algebra elements per test.
  static constexpr int draws = 20;

  void SetUp() override {
    f = GetParam().make();
    kernels = kernels_of(*f);
    ASSERT_FALSE(kernels.empty()) << "describe the manifold of '" << f->name()
                                  << "' in kernel_named()";
    nx = f->coordinates();
    na = f->algebra();
  }

  // An algebra element per element of the block, each number uniform in [-s, s].
  Vector algebra_element(double s = 1.0) {
    Vector xi(count * na);
    for (double& v : xi) v = s * U(rng);
    return xi;
  }
  // A point: the default point moved by a random group element. The groups act
  // transitively (translations on Rⁿ, SE(3) on TS², SO(3) on itself), so this reaches
  // every point; each is checked to be on the manifold before it is used.
  Vector point() {
    Vector x0(count * nx), x(count * nx);
    f->initial(count, x0.data());
    const Vector xi = algebra_element(2.0);
    f->act(count, xi.data(), x0.data(), x.data());
    EXPECT_LT(violation(x), 1e-14) << "a drawn point is off the manifold";
    return x;
  }
  // A field on the manifold at x, in the slot layout its factor documents.
  Vector field(const Vector& x) {
    Vector fld = algebra_element();
    each_kernel([&](const Kernel& k, std::size_t i, std::size_t ox, std::size_t oa) {
      k.tangent(x.data() + i * nx + ox, fld.data() + i * na + oa);
    });
    return fld;
  }
  // The field's algebra element, as the integrators make it.
  Vector algebra_of(const Vector& x, const Vector& fld) {
    Vector xi = fld;
    if (f->completes_algebra()) f->complete_algebra(count, x.data(), xi.data());
    return xi;
  }
  Vector act(const Vector& xi, const Vector& x0, double s = 1.0) {
    Vector sxi(xi.size()), x(x0.size());
    for (std::size_t k = 0; k < xi.size(); ++k) sxi[k] = s * xi[k];
    f->act(count, sxi.data(), x0.data(), x.data());
    return x;
  }
  Vector bracket(const Vector& a, const Vector& b, double s = 1.0) {
    Vector u(count * na, 0.0);
    f->add_bracket(count, s, a.data(), b.data(), u.data());
    return u;
  }
  // The largest violation of the constraints over the block's elements and kernels.
  double violation(const Vector& x) {
    double worst = 0.0;
    each_kernel([&](const Kernel& k, std::size_t i, std::size_t ox, std::size_t) {
      worst = std::max(worst, k.violation(x.data() + i * nx + ox));
    });
    return worst;
  }

  template <class F>
  void each_kernel(F&& fn) {
    for (std::size_t i = 0; i < count; ++i) {
      std::size_t ox = 0, oa = 0;
      for (const Kernel& k : kernels) {
        fn(k, i, ox, oa);
        ox += k.nx;
        oa += k.na;
      }
    }
  }

  std::shared_ptr<const Factor> f;
  std::vector<Kernel> kernels;
  std::size_t nx = 0, na = 0;
  std::mt19937 rng{11};
  std::uniform_real_distribution<double> U{-1.0, 1.0};
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Factors, FactorAxioms, ::testing::ValuesIn(factor_cases),
                         [](const auto& info) { return std::string(info.param.label); });

TEST_P(FactorAxioms, SizesAreThoseOfItsKernels) {
  std::size_t kx = 0, ka = 0;
  bool abelian = true;
  for (const Kernel& k : kernels) {
    kx += k.nx;
    ka += k.na;
    abelian = abelian && k.abelian;
  }
  EXPECT_EQ(nx, kx) << f->name();
  EXPECT_EQ(na, ka) << f->name();
  EXPECT_EQ(f->abelian(), abelian) << f->name();
}

TEST_P(FactorAxioms, DefaultPointIsOnTheManifold) {
  Vector x(count * nx, 7.0);
  f->initial(count, x.data());
  EXPECT_EQ(violation(x), 0.0);  // zeros, q = e3, R = I: exact
}

TEST_P(FactorAxioms, ActionOfZeroIsTheIdentity) {
  // exp(0) = I and (I, 0) on TS² are exact, and products with 1 and 0 are exact in
  // IEEE arithmetic; 1e-15 relative allows a kernel that rounds once.
  const Vector zero(count * na, 0.0);
  for (int d = 0; d < draws; ++d) {
    const Vector x0 = point();
    EXPECT_LE(max_difference(act(zero, x0), x0), 1e-15 * max_abs(x0)) << f->name();
  }
}

TEST_P(FactorAxioms, GeneratorOfTheFieldsAlgebraElementIsItsTimeDerivative) {
  // ξ = complete_algebra(x0, f) for a field f at x0, then d/dt exp(tξ)·x0 at t = 0, by
  // central differences with step δ = 1e-5, against to_derivative(x0, f). With every
  // number of f in [-1, 1], |ξ| ≲ 3 and |x0| ≲ 3, so the third derivative of the curve
  // is ≲ |ξ|³|x0| ≈ 80: the truncation δ²/6·80 ≈ 1.3e-9, the rounding ε·|x0|/δ ≈ 7e-11.
  // 1e-8 leaves a factor of 7; a wrong algebra element or derivative is off by O(1).
  const double delta = 1e-5;
  for (int d = 0; d < draws; ++d) {
    const Vector x0 = point(), fld = field(x0), xi = algebra_of(x0, fld);
    const Vector plus = act(xi, x0, delta), minus = act(xi, x0, -delta);
    Vector fd(count * nx), dx(count * nx);
    for (std::size_t k = 0; k < fd.size(); ++k) fd[k] = (plus[k] - minus[k]) / (2.0 * delta);
    f->to_derivative(count, x0.data(), fld.data(), dx.data());
    EXPECT_LT(max_difference(fd, dx), 1e-8) << f->name() << ", draw " << d;
  }
}

TEST_P(FactorAxioms, ActionKeepsTheConstraints) {
  // Large elements too (numbers up to 3: rotations past π). The action is orthogonal by
  // construction; Rodrigues' formula and the product round to ~20ε ≈ 4e-15.
  for (int d = 0; d < draws; ++d) {
    const Vector x0 = point();
    for (double s : {1e-3, 1.0, 3.0})
      EXPECT_LT(violation(act(algebra_element(s), x0)), 1e-14) << f->name() << ", scale " << s;
  }
}

TEST_P(FactorAxioms, ProjectionRestoresTheConstraintsNearby) {
  // A point moved off the manifold by up to 1e-6 (an embedded step's drift) and 5e-2 per
  // coordinate comes back onto it to rounding, and near where it was: the normalisation,
  // the tangent projection and the polar factor move it by at most a few times the
  // perturbation, relative to the size of the point (ω's correction is (q·ω)q, so it
  // scales with |ω|); 10(1 + |x0|) times the perturbation bounds all three.
  for (int d = 0; d < draws; ++d) {
    const Vector x0 = point();
    for (double s : {1e-6, 5e-2}) {
      Vector x = x0;
      for (double& v : x) v += s * U(rng);
      f->project(count, x.data());
      EXPECT_LT(violation(x), 1e-14) << f->name() << ", perturbation " << s;
      EXPECT_LT(max_difference(x, x0), 10.0 * (1.0 + max_abs(x0)) * s) << f->name();
    }
  }
}

TEST_P(FactorAxioms, ProjectionLeavesAPointOnTheManifold) {
  // Points on the manifold to rounding (drawn by the action, and projected ones) move by
  // rounding only: a normalisation of a unit vector, a tangent correction of size
  // (q·ω)q ≈ ε|ω|, one polar iteration (R(I - E/2), |E| ≈ 1e-15). 8ε relative.
  for (int d = 0; d < draws; ++d) {
    Vector x0 = point();
    Vector x = x0;
    f->project(count, x.data());
    EXPECT_LE(max_difference(x, x0), 8 * eps * (1.0 + max_abs(x0))) << f->name();
    for (double& v : x0) v += 1e-3 * U(rng);
    f->project(count, x0.data());
    x = x0;
    f->project(count, x.data());
    EXPECT_LE(max_difference(x, x0), 8 * eps * (1.0 + max_abs(x0))) << f->name() << ", twice";
  }
}

TEST_P(FactorAxioms, BracketIsBilinearAndAntisymmetric) {
  // [a, b] = -[b, a] holds exactly in IEEE arithmetic for cross products (products
  // commute, fl(x - y) = -fl(y - x)); 4ε|a||b| allows a contracted multiply-add. Linear
  // in s and in a to rounding of the products, of size |a||b| ≤ 6 with numbers in
  // [-1, 1]: 1e-14. add_bracket adds to u: a u drawn first must be there after.
  for (int d = 0; d < draws; ++d) {
    const Vector a = algebra_element(), b = algebra_element(), c = algebra_element();
    const Vector ab = bracket(a, b), ba = bracket(b, a);
    for (std::size_t k = 0; k < ab.size(); ++k) EXPECT_LE(std::abs(ab[k] + ba[k]), 4 * eps * 6);
    const Vector ab3 = bracket(a, b, -3.0);
    for (std::size_t k = 0; k < ab.size(); ++k) EXPECT_NEAR(ab3[k], -3.0 * ab[k], 3e-14);
    Vector a_c(a.size());
    for (std::size_t k = 0; k < a.size(); ++k) a_c[k] = a[k] + c[k];
    const Vector sum = bracket(a_c, b), cb = bracket(c, b);
    for (std::size_t k = 0; k < ab.size(); ++k) EXPECT_NEAR(sum[k], ab[k] + cb[k], 2e-14);
    Vector u = algebra_element();
    const Vector u0 = u;
    f->add_bracket(count, 0.5, a.data(), b.data(), u.data());
    for (std::size_t k = 0; k < u.size(); ++k) EXPECT_NEAR(u[k], u0[k] + 0.5 * ab[k], 1e-14);
  }
}

TEST_P(FactorAxioms, BracketSatisfiesJacobi) {
  // [a, [b, c]] + [b, [c, a]] + [c, [a, b]] = 0. Each term is ≤ 4|a||b||c| ≈ 60 for
  // numbers in [-1, 1] (se(3): two cross products in the translation part), computed
  // with a few roundings each: 1e-13 ≈ 8ε·60.
  for (int d = 0; d < draws; ++d) {
    const Vector a = algebra_element(), b = algebra_element(), c = algebra_element();
    Vector sum(count * na, 0.0);
    const Vector bc = bracket(b, c), ca = bracket(c, a), ab = bracket(a, b);
    f->add_bracket(count, 1.0, a.data(), bc.data(), sum.data());
    f->add_bracket(count, 1.0, b.data(), ca.data(), sum.data());
    f->add_bracket(count, 1.0, c.data(), ab.data(), sum.data());
    EXPECT_LT(max_abs(sum), 1e-13) << f->name();
  }
}

TEST_P(FactorAxioms, BracketIsThatOfTheAction) {
  // exp(εa)·(exp(εb)·x) = exp(εa + εb + ε²/2 [a, b] + O(ε³))·x (Baker–Campbell–
  // Hausdorff), which fixes the sign of the bracket the integrators use: a right action
  // (SO(3)) reverses it, and antisymmetry and Jacobi cannot tell -[,] from [,]. The
  // third-order term of BCH is (1/12)([a, [a, b]] + [b, [b, a]]), ≤ 1.5 for numbers in
  // [-1, 1], moved by the action as much as a point of size ≲ 3: ε³·1.5·3 ≈ 5e-12 at
  // ε = 1e-4, rounding 3ε ≈ 1e-15; the bound is 1e-10. A bracket of the wrong sign (or
  // none on a non-abelian factor) leaves ε²|[a, b]·x| ≈ 1e-8, which the second check
  // requires to be visible at the points drawn.
  const double e = 1e-4;
  for (int d = 0; d < draws; ++d) {
    const Vector x0 = point(), a = algebra_element(), b = algebra_element();
    const Vector lhs = act(a, act(b, x0, e), e);
    const Vector ab = bracket(a, b);
    Vector bch(a.size()), first(a.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      first[k] = e * (a[k] + b[k]);
      bch[k] = first[k] + 0.5 * e * e * ab[k];
    }
    EXPECT_LT(max_difference(lhs, act(bch, x0)), 1e-10) << f->name() << ", draw " << d;
    if (!f->abelian())
      EXPECT_GT(max_difference(lhs, act(first, x0)), 1e-9) << f->name() << ", draw " << d;
  }
}

TEST_P(FactorAxioms, AbelianFactorsAddNoBracket) {
  if (!f->abelian()) GTEST_SKIP() << f->name() << " is not abelian";
  for (int d = 0; d < draws; ++d) {
    const Vector a = algebra_element(), b = algebra_element();
    Vector u = algebra_element();
    const Vector u0 = u;
    f->add_bracket(count, 1.0, a.data(), b.data(), u.data());
    EXPECT_EQ(u, u0) << f->name();
  }
}

TEST_P(FactorAxioms, FactorsThatDoNotCompleteLeaveTheirAlgebraAlone) {
  // The integrators skip complete_algebra() when completes_algebra() is false, so the
  // field of such a factor must be its algebra element already: the call changes nothing.
  if (f->completes_algebra()) GTEST_SKIP() << f->name() << " completes its algebra";
  const Vector x = point();
  Vector xi = algebra_element();
  const Vector xi0 = xi;
  f->complete_algebra(count, x.data(), xi.data());
  EXPECT_EQ(xi, xi0) << f->name();
}

TEST_P(FactorAxioms, FiniteFlagsEveryNonFiniteCoordinate) {
  // Points of size ≲ 3. finite() sums the coordinates (state_space.cpp), so finite
  // numbers whose sum overflows, two coordinates of 1e308, are flagged too: a false alarm
  // on states no run reaches, which this test does not cover.
  const Vector x = point();
  EXPECT_TRUE(f->finite(count, x.data())) << f->name();
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()})
    for (std::size_t k = 0; k < x.size(); ++k) {
      Vector y = x;
      y[k] = bad;
      EXPECT_FALSE(f->finite(count, y.data())) << f->name() << ", coordinate " << k << " = " << bad;
      // Only the elements asked for are read: those before the bad one pass.
      EXPECT_TRUE(f->finite(k / nx, y.data())) << f->name() << ", coordinate " << k;
    }
}

TEST_P(FactorAxioms, BlockIsItsElementsOneByOne) {
  // Each element of a block is computed alone, with the same numbers: bit for bit.
  const Vector x0 = point(), fld = field(x0), a = algebra_element(), b = algebra_element();
  Vector moved(x0.size()), dx(x0.size()), u(a.size(), 0.0), xi = fld, proj = x0;
  f->act(count, a.data(), x0.data(), moved.data());
  f->to_derivative(count, x0.data(), fld.data(), dx.data());
  f->add_bracket(count, 0.7, a.data(), b.data(), u.data());
  f->complete_algebra(count, x0.data(), xi.data());
  for (double& v : proj) v += 1e-3;
  Vector proj0 = proj;
  f->project(count, proj.data());
  for (std::size_t i = 0; i < count; ++i) {
    const double *xi0 = x0.data() + i * nx, *ai = a.data() + i * na, *bi = b.data() + i * na;
    Vector m(nx), d(nx), ui(na, 0.0), ci(fld.begin() + i * na, fld.begin() + (i + 1) * na),
        pi(proj0.begin() + i * nx, proj0.begin() + (i + 1) * nx);
    f->act(1, ai, xi0, m.data());
    f->to_derivative(1, xi0, fld.data() + i * na, d.data());
    f->add_bracket(1, 0.7, ai, bi, ui.data());
    f->complete_algebra(1, xi0, ci.data());
    f->project(1, pi.data());
    EXPECT_TRUE(std::equal(m.begin(), m.end(), moved.begin() + i * nx)) << "act, element " << i;
    EXPECT_TRUE(std::equal(d.begin(), d.end(), dx.begin() + i * nx)) << "to_derivative, " << i;
    EXPECT_TRUE(std::equal(ui.begin(), ui.end(), u.begin() + i * na)) << "add_bracket, " << i;
    EXPECT_TRUE(std::equal(ci.begin(), ci.end(), xi.begin() + i * na)) << "complete, " << i;
    EXPECT_TRUE(std::equal(pi.begin(), pi.end(), proj.begin() + i * nx)) << "project, " << i;
  }
}

TEST_P(FactorAxioms, BlockActsAsItsElementsAtTheStepsOfAnIntegrator) {
  // An integrator's increments are small (h |ω| ≪ 1): the factors then act on pairs of
  // elements in vector lanes (src/model/factors/lanes.hpp), which must give each
  // element's numbers bit for bit; also a pair with one large increment, which leaves the
  // lanes for the closed forms.
  for (int draw = 0; draw < draws; ++draw)
    for (const double s : {1e-3, 1e-6, 0.0}) {
      const Vector x0 = point();
      Vector a = algebra_element(s), moved(x0.size());
      if (draw % 2) std::fill(a.begin(), a.begin() + static_cast<long>(na), 0.3);
      f->act(count, a.data(), x0.data(), moved.data());
      for (std::size_t i = 0; i < count; ++i) {
        Vector m(nx);
        f->act(1, a.data() + i * na, x0.data() + i * nx, m.data());
        EXPECT_TRUE(std::equal(m.begin(), m.end(), moved.begin() + i * nx))
            << f->name() << ", increments of " << s << ", draw " << draw << ", element " << i;
      }
    }
}

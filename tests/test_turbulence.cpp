// Dryden turbulence (MIL-F-8785C; docs/model.md §9): the statistics of the samples
// against the analytic variance, autocorrelation and spectra, the determinism of the
// counter-based noise, the Catmull–Rom interpolation, the low-altitude intensities and
// scale lengths, and the rejection of invalid parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "../src/sim/disturbances/dryden.hpp"

// The global allocator counts, so that at() can be shown not to allocate. Not inlined:
// GCC would otherwise see malloc and free paired with new and delete and warn of a
// mismatch (-Wmismatched-new-delete) that the replacement makes harmless.
namespace {
std::atomic<long> allocations{0};
}

[[gnu::noinline]] void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace multilift;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Correlation times T = L/V of 1, 0.5 and 0.1 s on a grid of 0.02 s: Δ/T = 0.02, 0.04 and
// 0.2, so w is far from the small-step limit where an approximate (Euler) discretisation
// would pass the statistical tests too (its variance would be ~10 % off for w).
DrydenParameters test_parameters(std::uint64_t seed = 2024) {
  DrydenParameters p;
  p.sigma = Vec3(1.5, 1.0, 0.5);
  p.scale_length = Vec3(10.0, 5.0, 1.0);
  p.airspeed = 10.0;
  p.grid_step = 0.02;
  p.seed = seed;
  return p;
}

// 2^20 grid samples, T_obs = 20972 s, shared by the statistical tests.
constexpr std::size_t kSamples = std::size_t{1} << 20;

const std::vector<Vec3>& long_run() {
  static const std::vector<Vec3> run = [] {
    DrydenTurbulence d(test_parameters());
    std::vector<Vec3> x(kSamples);
    for (std::size_t k = 0; k < kSamples; ++k) x[k] = d.grid_value(k);
    return x;
  }();
  return run;
}

double correlation_time(int c) {
  const DrydenParameters p = test_parameters();
  return p.scale_length[c] / p.airspeed;
}

// The normalised analytic autocorrelations: e^{−τ/T} for u (first order) and
// (1 − τ/(2T)) e^{−τ/T} for v and w (the inverse transforms of Φ_u and Φ_v).
double rho(int c, double tau) {
  const double T = correlation_time(c);
  return c == 0 ? std::exp(-tau / T) : (1.0 - tau / (2.0 * T)) * std::exp(-tau / T);
}

long allocations_during(const auto& f) {
  const long before = allocations.load();
  f();
  return allocations.load() - before;
}

}  // namespace

TEST(DrydenStatistics, VarianceOfEachComponentIsSigmaSquared) {
  // For a Gaussian process the variance estimate over T_obs has a relative standard
  // deviation sqrt((2/T_obs)∫ρ²dτ) (∫ over the whole line): sqrt(2T/T_obs) for u's
  // exponential ρ, and sqrt(1.25 T/T_obs) for v and w (∫ρ² = 5T/8). Here 0.98 %, 0.55 %
  // and 0.24 %: the 5 % bound is at least 5 standard errors.
  const std::vector<Vec3>& x = long_run();
  const double T_obs = kSamples * test_parameters().grid_step;
  const Vec3 sigma = test_parameters().sigma;
  for (int c = 0; c < 3; ++c) {
    double mean = 0.0;
    for (const Vec3& v : x) mean += v[c];
    mean /= kSamples;
    double var = 0.0;
    for (const Vec3& v : x) var += (v[c] - mean) * (v[c] - mean);
    var /= kSamples - 1;
    const double rel_se = std::sqrt((c == 0 ? 2.0 : 1.25) * correlation_time(c) / T_obs);
    ASSERT_LT(rel_se, 0.015) << "the run is too short for the bound";
    const double error = var / (sigma[c] * sigma[c]) - 1.0;
    EXPECT_LT(std::abs(error), 0.05) << "component " << c;
    std::printf("[ figures  ] variance of component %d: relative error %+.4f (s.e. %.4f)\n", c,
                error, rel_se);
  }
}

TEST(DrydenStatistics, MeanOfEachComponentIsZero) {
  // The variance of the time average is (1/T_obs)∫R dτ = πΦ(0)/T_obs: 2σ²T/T_obs for u and
  // σ²T/T_obs for v and w (their integral scale is half of u's).
  const std::vector<Vec3>& x = long_run();
  const double T_obs = kSamples * test_parameters().grid_step;
  const Vec3 sigma = test_parameters().sigma;
  for (int c = 0; c < 3; ++c) {
    double mean = 0.0;
    for (const Vec3& v : x) mean += v[c];
    mean /= kSamples;
    const double se = sigma[c] * std::sqrt((c == 0 ? 2.0 : 1.0) * correlation_time(c) / T_obs);
    EXPECT_LT(std::abs(mean), 4.0 * se) << "component " << c;
    std::printf("[ figures  ] mean of component %d: %+.5f m/s = %+.2f s.e.\n", c, mean, mean / se);
  }
}

TEST(DrydenStatistics, AutocorrelationMatchesTheAnalyticOne) {
  // At one grid step (which checks the exact one-step map, e.g. ρ_w(Δ) = 0.737) and at
  // T/2, T and 2T. The estimate of ρ(τ) has a standard deviation below that of the
  // variance estimate above (≤ 1 %); the bound 0.05 on ρ is 5 of them.
  const std::vector<Vec3>& x = long_run();
  const double dt = test_parameters().grid_step;
  const Vec3 sigma = test_parameters().sigma;
  for (int c = 0; c < 3; ++c) {
    const auto lag_T = static_cast<std::size_t>(std::lround(correlation_time(c) / dt));
    for (std::size_t m : {std::size_t{1}, lag_T / 2, lag_T, 2 * lag_T}) {
      double r = 0.0;
      for (std::size_t k = 0; k + m < kSamples; ++k) r += x[k][c] * x[k + m][c];
      r /= static_cast<double>(kSamples - m) * sigma[c] * sigma[c];
      EXPECT_NEAR(r, rho(c, m * dt), 0.05) << "component " << c << ", lag " << m;
    }
  }
}

TEST(DrydenStatistics, PsdMatchesTheAnalyticShape) {
  // Welch: segments of 4096 samples (81.92 s, bins of 2π/81.92 s = 0.0767 rad/s), Hann
  // window, 50 % overlap, 511 segments. One-sided PSD in rad/s:
  //   Φ̂(ω_k) = (Δ/π) |Σ_n w_n x_n e^{−2πikn/N}|² / Σ_n w_n²,   ω_k = 2πk/(NΔ),
  // whose integral over [0, π/Δ] is the variance. Per bin its relative scatter is
  // sqrt(1.056/511) = 4.5 % (Welch 1967, Hann at 50 % overlap); averaging 16 adjacent
  // bins (adjacent Hann bins correlate by 4/9, next-adjacent by 1/36) brings it to 1.6 %,
  // and the analytic Φ is averaged over the same bins so that the band's width does not
  // bias the ratio.
  //
  // The band is from bin 4 (0.31 rad/s, clear of the leakage of the segment means) to
  // ω = 0.2π/Δ = 31.4 rad/s: there the aliases of the sampled process add at most 3.9 %
  // (w; Σ_m Φ(2mπ/Δ ± ω)/Φ(ω)), to the continuous Φ compared with here. Bias plus 3
  // standard errors is 9 %, under the 15 % bound; a factor-2 error of normalisation or
  // u's shape for v breaks it by far.
  const std::vector<Vec3>& x = long_run();
  const DrydenParameters p = test_parameters();
  const double dt = p.grid_step;
  constexpr std::size_t N = 4096, hop = N / 2, group = 16, first_bin = 4;
  const std::size_t segments = (kSamples - N) / hop + 1;
  ASSERT_EQ(segments, 511u);
  std::vector<double> window(N);
  double window_power = 0.0;
  for (std::size_t n = 0; n < N; ++n) {
    window[n] = 0.5 * (1.0 - std::cos(2.0 * kPi * n / N));
    window_power += window[n] * window[n];
  }
  const double bin = 2.0 * kPi / (N * dt);
  const auto last_bin = static_cast<std::size_t>(0.2 * kPi / dt / bin);

  Eigen::FFT<double> fft;
  std::vector<double> segment(N);
  std::vector<std::complex<double>> spectrum;
  double worst = 1.0;
  for (int c = 0; c < 3; ++c) {
    std::vector<double> psd(N / 2 + 1, 0.0);
    for (std::size_t s = 0; s < segments; ++s) {
      for (std::size_t n = 0; n < N; ++n) segment[n] = window[n] * x[s * hop + n][c];
      fft.fwd(spectrum, segment);
      for (std::size_t k = 0; k <= N / 2; ++k) psd[k] += std::norm(spectrum[k]);
    }
    for (double& v : psd) v *= dt / (kPi * window_power * segments);

    double worst_c = 1.0, worst_omega = 0.0;
    for (std::size_t k0 = first_bin; k0 + group - 1 <= last_bin; k0 += group) {
      double estimate = 0.0, analytic = 0.0;
      for (std::size_t k = k0; k < k0 + group; ++k) {
        const double omega = k * bin;
        estimate += psd[k];
        analytic +=
            c == 0 ? DrydenTurbulence::psd_u(p.sigma[c], p.scale_length[c], p.airspeed, omega)
                   : DrydenTurbulence::psd_vw(p.sigma[c], p.scale_length[c], p.airspeed, omega);
      }
      const double ratio = estimate / analytic;
      EXPECT_NEAR(ratio, 1.0, 0.15)
          << "component " << c << " at " << (k0 + group / 2) * bin << " rad/s";
      if (std::abs(ratio - 1.0) > std::abs(worst_c - 1.0)) {
        worst_c = ratio;
        worst_omega = (k0 + group / 2) * bin;
      }
    }
    if (std::abs(worst_c - 1.0) > std::abs(worst - 1.0)) worst = worst_c;
    std::printf(
        "[ figures  ] PSD of component %d over [%.2f, %.1f] rad/s: worst ratio %.4f at %.2f "
        "rad/s\n",
        c, first_bin * bin, last_bin * bin, worst_c, worst_omega);
  }
}

TEST(DrydenStatistics, StationaryFromTheStart) {
  // Across 4000 seeds, the variance of the first grid value (and of the one after) is σ²:
  // the filters start from their stationary distribution, not from rest (from rest, u's
  // would be σ²(1 − e^{−2Δ/T}) = 0.04 σ²). The relative standard deviation of a variance
  // from n independent normal samples is sqrt(2/n) = 2.2 %; the bound is 10 %.
  const int seeds = 4000;
  const Vec3 sigma = test_parameters().sigma;
  for (std::size_t k : {std::size_t{0}, std::size_t{1}}) {
    Vec3 sum_sq = Vec3::Zero();
    for (int s = 0; s < seeds; ++s) {
      DrydenTurbulence d(test_parameters(1000 + s));
      sum_sq += d.grid_value(k).cwiseAbs2();
    }
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(sum_sq[c] / seeds / (sigma[c] * sigma[c]), 1.0, 0.1)
          << "grid point " << k << ", component " << c;
  }
}

TEST(DrydenStatistics, AnalyticPsdsIntegrateToSigmaSquared) {
  // With ω = (V/L) tan θ both integrands become smooth on [0, π/2] (Φ_u dω = (2σ²/π) dθ,
  // Φ_v dω = (σ²/π)(cos²θ + 3 sin²θ) dθ), so the midpoint rule is accurate to ~1e-12.
  const double sigma = 1.7, L = 40.0, V = 12.0;
  const int n = 20000;
  double iu = 0.0, iv = 0.0;
  for (int i = 0; i < n; ++i) {
    const double theta = (i + 0.5) * (kPi / 2) / n;
    const double omega = V / L * std::tan(theta);
    const double jacobian = V / L / (std::cos(theta) * std::cos(theta)) * (kPi / 2) / n;
    iu += DrydenTurbulence::psd_u(sigma, L, V, omega) * jacobian;
    iv += DrydenTurbulence::psd_vw(sigma, L, V, omega) * jacobian;
  }
  EXPECT_NEAR(iu, sigma * sigma, 1e-9);
  EXPECT_NEAR(iv, sigma * sigma, 1e-9);
  // The low-frequency levels: 2σ²L/(πV) and σ²L/(πV).
  EXPECT_DOUBLE_EQ(DrydenTurbulence::psd_u(sigma, L, V, 0.0), 2 * sigma * sigma * L / (kPi * V));
  EXPECT_DOUBLE_EQ(DrydenTurbulence::psd_vw(sigma, L, V, 0.0), sigma * sigma * L / (kPi * V));
}

TEST(DrydenDeterminism, SameParametersGiveTheSameBitsWhateverTheQueries) {
  // One object at steps of 1e-4 s, another at 1e-3 s, over 30 s (1500 grid points, more
  // than the ring holds). The common instants are the same doubles, i·1e-4 with i a
  // multiple of 10.
  DrydenTurbulence fine(test_parameters()), coarse(test_parameters());
  const int n = 300000;
  std::vector<Vec3> at_common;
  at_common.reserve(n / 10 + 1);
  for (int i = 0; i <= n; ++i) {
    const Vec3 v = fine.at(i * 1e-4);
    if (i % 10 == 0) at_common.push_back(v);
  }
  int mismatches = 0;
  for (int i = 0; i <= n; i += 10) {
    const Vec3 v = coarse.at(i * 1e-4);
    for (int c = 0; c < 3; ++c)
      if (!(v[c] == at_common[i / 10][c])) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(fine.at(0.5)[2], coarse.at(0.5)[2]);  // and back in time (within the ring)
}

TEST(DrydenDeterminism, GoingBackBeyondTheRingRegeneratesTheSameValues) {
  DrydenTurbulence far(test_parameters()), fresh(test_parameters());
  const Vec3 late = far.at(200.0);  // 10000 grid points on
  for (double t : {0.123, 0.0, 57.31, 199.99, 200.0}) {
    const Vec3 a = far.at(t), b = fresh.at(t);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c], b[c]) << "t = " << t << ", component " << c;
  }
  EXPECT_EQ(far.at(200.0)[0], late[0]);
}

TEST(DrydenDeterminism, DifferentSeedGivesDifferentValues) {
  DrydenTurbulence a(test_parameters(1)), b(test_parameters(2));
  for (double t : {0.0, 0.37, 5.0, 61.02}) {
    const Vec3 va = a.at(t), vb = b.at(t);
    for (int c = 0; c < 3; ++c) EXPECT_NE(va[c], vb[c]) << "t = " << t << ", component " << c;
  }
}

TEST(DrydenDeterminism, ResetGivesTheSameSequenceAgain) {
  DrydenTurbulence d(test_parameters());
  std::vector<Vec3> first;
  for (int i = 0; i < 5000; ++i) first.push_back(d.at(i * 0.0037));
  d.reset();
  int mismatches = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 v = d.at(i * 0.0037);
    for (int c = 0; c < 3; ++c)
      if (!(v[c] == first[i][c])) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(d.parameters().seed, 2024u);
  EXPECT_EQ(d.parameters().grid_step, 0.02);
}

TEST(DrydenDeterminism, AtDoesNotAllocate) {
  DrydenTurbulence d(test_parameters());
  std::vector<double>* volatile probe = nullptr;
  ASSERT_GE(allocations_during([&] { probe = new std::vector<double>(16); }), 2)
      << "the counting allocator is not in use";
  delete probe;
  volatile double sink = 0.0;
  EXPECT_EQ(allocations_during([&] {
              for (int i = 0; i < 20000; ++i) sink = sink + d.at(i * 1e-3)[0];
              sink = sink + d.at(100.0)[1];  // a jump ahead
              sink = sink + d.at(1.0)[2];    // back beyond the ring: regenerated
              d.reset();
              sink = sink + d.at(0.01)[0] + d.grid_value(3)[1];
            }),
            0);
}

TEST(DrydenInterpolation, KnotsAreTheGridValuesExactly) {
  // Δ = 0.01 is not a binary fraction: for thousands of k, (kΔ)/Δ rounds below k, so a
  // plain floor would pick the wrong interval; the knots must still be hit exactly.
  DrydenParameters p = test_parameters();
  p.grid_step = 0.01;
  DrydenTurbulence by_time(p), by_index(p);
  int rounds_below = 0, mismatches = 0;
  for (std::size_t k = 0; k < 20000; ++k) {
    const double t = static_cast<double>(k) * p.grid_step;
    if (std::floor(t / p.grid_step) != static_cast<double>(k)) ++rounds_below;
    const Vec3 a = by_time.at(t), b = by_index.grid_value(k);
    for (int c = 0; c < 3; ++c)
      if (!(a[c] == b[c])) ++mismatches;
  }
  EXPECT_GT(rounds_below, 0);
  EXPECT_EQ(mismatches, 0);
}

TEST(DrydenInterpolation, MidpointsAreCatmullRom) {
  // Halfway, the cubic with tangents (x_{k+1} − x_{k−1})/(2Δ) is
  // (−x_{k−1} + 9x_k + 9x_{k+1} − x_{k+2})/16; linear interpolation differs from it by
  // (x_{k−1} − x_k − x_{k+1} + x_{k+2})/16, ~0.01 m/s. The bound, 1e-11 m/s, allows for the
  // rounding of (k + ½)Δ: the fraction of the interval is then ½ only to ulp(t)/Δ ≈ 1e-13
  // at t = 10 s, times differences x_{k+1} − x_k of up to a few m/s.
  DrydenTurbulence d(test_parameters()), g(test_parameters());
  const double dt = test_parameters().grid_step;
  for (std::size_t k = 1; k < 500; ++k) {
    const Vec3 expected = (-g.grid_value(k - 1) + 9.0 * g.grid_value(k) +
                           9.0 * g.grid_value(k + 1) - g.grid_value(k + 2)) /
                          16.0;
    const Vec3 v = d.at((k + 0.5) * dt);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(v[c], expected[c], 1e-11) << "k = " << k;
  }
}

TEST(DrydenInterpolation, ValueAndSlopeAreContinuousAcrossKnots) {
  // One-sided differences with h = 1e-6 Δ on each side of knots k = 1..999. For a C¹
  // cubic the slopes differ by O(h |x''|) ≈ 1e-5 of the slope scale, with rounding of
  // ~1e-16/h ≈ 1e-8 m/s²; a kink (C⁰ only, e.g. linear interpolation) would jump by the
  // second difference over Δ, of the order of the slopes themselves. Bounds: a value jump
  // below 1e-4 of the largest first difference, and a slope jump below 1e-3 of the largest
  // second difference over Δ.
  DrydenTurbulence d(test_parameters()), g(test_parameters());
  const double dt = test_parameters().grid_step, h = 1e-6 * dt;
  for (int c = 0; c < 3; ++c) {
    double max_first = 0.0, max_second = 0.0, value_jump = 0.0, slope_jump = 0.0;
    for (std::size_t k = 1; k < 1000; ++k) {
      const double xm = g.grid_value(k - 1)[c], x0 = g.grid_value(k)[c],
                   xp = g.grid_value(k + 1)[c];
      max_first = std::max(max_first, std::abs(xp - x0));
      max_second = std::max(max_second, std::abs(xp - 2.0 * x0 + xm) / dt);
      const double t = static_cast<double>(k) * dt;
      const double left = d.at(t - h)[c], knot = d.at(t)[c], right = d.at(t + h)[c];
      value_jump = std::max({value_jump, std::abs(left - knot), std::abs(right - knot)});
      slope_jump = std::max(slope_jump, std::abs((right - knot) / h - (knot - left) / h));
    }
    EXPECT_LT(value_jump, 1e-4 * max_first) << "component " << c;
    EXPECT_LT(slope_jump, 1e-3 * max_second) << "component " << c;
  }
  // The first interval: at t → 0⁺ the value tends to the first grid value.
  DrydenTurbulence e(test_parameters());
  EXPECT_NEAR(e.at(h)[0], g.grid_value(0)[0], 1e-5);
}

TEST(DrydenLowAltitude, MatchesMilF8785cAtTenMetres) {
  // h = 10 m = 32.808 ft, moderate (W20 = 30 kn = 15.433 m/s):
  // σ_w = 1.543332 m/s, 0.177 + 0.000823 h = 0.204001, σ_u = σ_v = σ_w / 0.204001^0.4
  // = 2.914783 m/s, L_u = L_v = 32.808 ft / 0.204001^1.2 = 67.36595 m, L_w = 10 m.
  Vec3 sigma, L;
  dryden_low_altitude(TurbulenceIntensity::moderate, 10.0, sigma, L);
  const double h_ft = 10.0 / 0.3048;
  const double r = 0.177 + 0.000823 * h_ft;
  const double sigma_w = 0.1 * 30.0 * 0.514444;
  EXPECT_NEAR(sigma[2], sigma_w, 1e-12);
  EXPECT_NEAR(sigma[0], sigma_w / std::pow(r, 0.4), 1e-12);
  EXPECT_NEAR(sigma[1], sigma_w / std::pow(r, 0.4), 1e-12);
  EXPECT_NEAR(L[0], h_ft / std::pow(r, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(L[1], h_ft / std::pow(r, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(L[2], 10.0, 1e-12);
  EXPECT_NEAR(sigma[0], 2.914783, 1e-6);
  EXPECT_NEAR(L[0], 67.36595, 1e-5);
}

TEST(DrydenLowAltitude, IntensityScalesSigmaOnly) {
  Vec3 s_light, L_light, s_mod, L_mod, s_sev, L_sev;
  dryden_low_altitude(TurbulenceIntensity::light, 120.0, s_light, L_light);
  dryden_low_altitude(TurbulenceIntensity::moderate, 120.0, s_mod, L_mod);
  dryden_low_altitude(TurbulenceIntensity::severe, 120.0, s_sev, L_sev);
  EXPECT_NEAR(s_light[2], 0.1 * 15.0 * 0.514444, 1e-12);
  EXPECT_NEAR(s_sev[2], 0.1 * 45.0 * 0.514444, 1e-12);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(s_mod[c], 2.0 * s_light[c], 1e-12);
    EXPECT_NEAR(s_sev[c], 3.0 * s_light[c], 1e-12);
    EXPECT_EQ(L_light[c], L_mod[c]);
    EXPECT_EQ(L_sev[c], L_mod[c]);
  }
}

TEST(DrydenLowAltitude, ClampsBelowTenFeetAndRejectsAbove1000Feet) {
  Vec3 s_clamped, L_clamped, s_ten, L_ten;
  dryden_low_altitude(TurbulenceIntensity::severe, 10 * 0.3048, s_ten, L_ten);
  for (double h : {0.0, 1.0, 3.0}) {
    dryden_low_altitude(TurbulenceIntensity::severe, h, s_clamped, L_clamped);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(s_clamped[c], s_ten[c]) << "h = " << h;
      EXPECT_EQ(L_clamped[c], L_ten[c]) << "h = " << h;
    }
  }
  EXPECT_NEAR(L_ten[2], 3.048, 1e-12);
  Vec3 s, L;
  EXPECT_NO_THROW(dryden_low_altitude(TurbulenceIntensity::light, 304.8, s, L));
  try {
    dryden_low_altitude(TurbulenceIntensity::light, 305.0, s, L);
    ADD_FAILURE() << "305 m accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("304.8 m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(dryden_low_altitude(TurbulenceIntensity::light, -1.0, s, L), std::invalid_argument);
  EXPECT_THROW(dryden_low_altitude(TurbulenceIntensity::light, kNaN, s, L), std::invalid_argument);
}

TEST(DrydenRejections, InvalidParameters) {
  const auto rejected = [](auto change, const std::string& mention) {
    DrydenParameters p = test_parameters();
    change(p);
    try {
      DrydenTurbulence d(p);
      ADD_FAILURE() << "accepted; expected a complaint about " << mention;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  rejected([](DrydenParameters& p) { p.sigma[0] = -0.1; }, "sigma_u");
  rejected([](DrydenParameters& p) { p.sigma[1] = kNaN; }, "sigma_v");
  rejected([](DrydenParameters& p) { p.sigma[2] = kInf; }, "sigma_w");
  rejected([](DrydenParameters& p) { p.scale_length[0] = 0.0; }, "L_u");
  rejected([](DrydenParameters& p) { p.scale_length[1] = kInf; }, "L_v");
  rejected([](DrydenParameters& p) { p.scale_length[2] = -1.0; }, "L_w");
  rejected([](DrydenParameters& p) { p.scale_length[2] = kNaN; }, "L_w");
  rejected([](DrydenParameters& p) { p.airspeed = 0.0; }, "airspeed");
  rejected([](DrydenParameters& p) { p.airspeed = -5.0; }, "airspeed");
  rejected([](DrydenParameters& p) { p.airspeed = kNaN; }, "airspeed");
  rejected([](DrydenParameters& p) { p.grid_step = 0.0; }, "grid step");
  rejected([](DrydenParameters& p) { p.grid_step = -0.01; }, "grid step");
  rejected([](DrydenParameters& p) { p.grid_step = kNaN; }, "grid step");
  rejected([](DrydenParameters& p) { p.grid_step = kInf; }, "grid step");
}

TEST(DrydenRejections, InvalidTimes) {
  DrydenTurbulence d(test_parameters());
  EXPECT_THROW(d.at(-1e-9), std::invalid_argument);
  EXPECT_THROW(d.at(kNaN), std::invalid_argument);
  EXPECT_THROW(d.at(kInf), std::invalid_argument);
  EXPECT_NO_THROW(d.at(0.0));
}

TEST(DrydenRejections, ZeroSigmaIsAllowedAndGivesZero) {
  DrydenParameters p = test_parameters();
  p.sigma = Vec3(1.0, 0.0, 0.0);
  DrydenTurbulence d(p);
  for (double t : {0.0, 0.013, 7.5}) {
    const Vec3 v = d.at(t);
    EXPECT_NE(v[0], 0.0);
    EXPECT_EQ(v[1], 0.0);
    EXPECT_EQ(v[2], 0.0);
  }
}

// The dense QP solver of src/control/qp (docs/qp.md §5) on the force allocation it is
// for (docs/model.md §19): n links on a rigid-body load, the 3n link forces μ minimising
// Σ|μ_i|² + s|μ − μ_prev|² subject to the wrench P μ = [F; M] (6 equalities) and, per link,
// tautness and a ceiling on the force along the link (e3ᵀμ_i ≥ T_min, ≤ T_max) and the
// four or eight faces of a friction pyramid around it (6 or 10 inequalities per link).
// The wrench follows a brisk trajectory sampled at 100 Hz; each solve is timed on its
// own, and the median, 90th percentile, steps and active constraints per solve are the
// counters. "warm:0" solves each update from the unconstrained minimum, "warm:1" from the
// previous update's active set; "kept:1" starts from the factors of G and P kept from the
// last update (both are the same at every update), "kept:0" factorises them again.
// Targets: median ≤ 10 µs for n = 4, ≤ 25 µs for n = 6.
// Run with `make bench`.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "../src/control/qp/dense_qp.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double pi = 3.141592653589793;

struct Allocation {
  int links;
  MatrixXd G, Ce, Ci;
  VectorXd bi;
  std::vector<VectorXd> wrench;  // be of each update
  double smoothing = 0.1;
};

// Links at the corners of a regular polygon of radius 0.4 m, 0.1 m above the load's
// centre; a 3 kg load following a circle of radius 1.5 m at 1.2 rad/s (2.2 m/s², so the
// pyramid faces bind), rocking ±0.6 N·m about its horizontal axes and ±0.3 N·m about the
// vertical one, over 2000 updates (20 s).
Allocation allocation(int links, int faces) {
  Allocation p;
  p.links = links;
  const int nv = 3 * links, mi = links * (2 + faces);
  p.G = 2.0 * (1.0 + p.smoothing) * MatrixXd::Identity(nv, nv);
  p.Ce = MatrixXd::Zero(6, nv);
  p.Ci = MatrixXd::Zero(mi, nv);
  p.bi = VectorXd::Zero(mi);
  const double m = 3.0, g = 9.81, t_min = 0.5 * m * g / links, t_max = 2.0 * m * g / links;
  const double k = 0.25;  // tan of the pyramid's half angle (14°)
  int row = 0;
  for (int i = 0; i < links; ++i) {
    const double th = 2.0 * pi * i / links;
    const Eigen::Vector3d r(0.4 * std::cos(th), 0.4 * std::sin(th), 0.1);
    p.Ce.block(0, 3 * i, 3, 3).setIdentity();
    p.Ce.block(3, 3 * i, 3, 3) << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    p.Ci(row, 3 * i + 2) = 1.0;
    p.bi[row++] = t_min;
    p.Ci(row, 3 * i + 2) = -1.0;
    p.bi[row++] = -t_max;
    for (int f = 0; f < faces; ++f) {
      const double phi = 2.0 * pi * f / faces + 0.3;
      p.Ci(row, 3 * i + 0) = -std::cos(phi);
      p.Ci(row, 3 * i + 1) = -std::sin(phi);
      p.Ci(row, 3 * i + 2) = k;
      p.bi[row++] = 0.0;
    }
  }
  for (int u = 0; u < 2000; ++u) {
    const double t = 0.01 * u, w = 1.15, rad = 1.5;
    VectorXd be(6);
    be << -m * rad * w * w * std::cos(w * t), -m * rad * w * w * std::sin(w * t), m * g,
        2.4 * std::sin(1.7 * t), 2.4 * std::cos(1.3 * t), 0.8 * std::sin(0.9 * t);
    p.wrench.push_back(be);
  }
  return p;
}

void BM_Allocation(benchmark::State& state) {
  const int links = static_cast<int>(state.range(0));
  const int faces = static_cast<int>(state.range(1));
  const bool warm = state.range(2) != 0;
  multilift::qp::Options options;
  options.reuse_factors = state.range(3) != 0;
  const Allocation p = allocation(links, faces);
  const int nv = 3 * links;
  multilift::qp::DenseQp qp(nv, 6, static_cast<int>(p.Ci.rows()));
  VectorXd mu_prev = VectorXd::Zero(nv), a(nv);
  std::vector<int> set;
  set.reserve(nv);
  std::vector<double> times;
  times.reserve(1 << 20);
  long steps = 0, active = 0, solves = 0, failed = 0;
  std::size_t u = 0;
  for (auto _ : state) {
    a = -2.0 * p.smoothing * mu_prev;
    const auto t0 = std::chrono::steady_clock::now();
    const auto s = qp.solve(p.G, a, p.Ce, p.wrench[u], p.Ci, p.bi, set, options);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(s);
    if (times.size() < times.capacity())
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    failed += s.status != multilift::qp::Status::optimal;
    steps += s.iterations;
    active += static_cast<long>(qp.active().size());
    ++solves;
    mu_prev = qp.x();
    if (warm) set.assign(qp.active().begin(), qp.active().end());
    if (++u == p.wrench.size()) {
      u = 0;
      mu_prev.setZero();
      set.clear();
    }
  }
  std::sort(times.begin(), times.end());
  state.counters["median_us"] = times[times.size() / 2];
  state.counters["p90_us"] = times[times.size() * 9 / 10];
  state.counters["steps"] = double(steps) / double(solves);
  state.counters["active"] = double(active) / double(solves);
  state.counters["not_optimal"] = double(failed);
}

}  // namespace

// Arguments: links, pyramid faces, warm start, factors of G and P kept between updates.
BENCHMARK(BM_Allocation)
    ->ArgNames({"links", "faces", "warm", "kept"})
    ->ArgsProduct({{4, 6, 12}, {4, 8}, {0, 1}, {0, 1}});

BENCHMARK_MAIN();

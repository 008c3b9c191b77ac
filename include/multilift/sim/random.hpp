#pragma once
// Counter-based random numbers: draw k of stream s under a seed is a pure function of
// (seed, s, k). Sensor noise and turbulence are then the same whatever the order of
// evaluation, the number of threads or a restart, and each vehicle (a stream of its
// own) is independent of the others. The mixing function is SplitMix64 (Steele, Lea and
// Flood, OOPSLA 2014), whose output passes BigCrush; normals are by Box–Muller.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace multilift {

// SplitMix64's finaliser: a bijection of 64-bit words with full avalanche.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A uniform number in (0, 1), never 0 or 1: the top 53 bits of the word, centred.
inline double uniform_open(std::uint64_t w) {
  return (static_cast<double>(w >> 11) + 0.5) * 0x1.0p-53;
}

// Standard normal draw k of stream s under `seed`.
inline double normal_draw(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  const std::uint64_t key = mix64(seed ^ mix64(stream ^ 0x6a09e667f3bcc909ULL));
  const std::uint64_t w1 = mix64(key ^ (2 * k)), w2 = mix64(key ^ (2 * k + 1));
  const double r = std::sqrt(-2.0 * std::log(uniform_open(w1)));
  return r * std::cos(2.0 * std::numbers::pi * uniform_open(w2));
}

}  // namespace multilift

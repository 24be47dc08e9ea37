#pragma once
/// \file
/// Portable seeded random numbers for the phantom generator: std::mt19937_64 (its output sequence is
/// fixed by the C++ standard) with our own mapping to [a, b), so the same seed gives the same phantom
/// with every standard library (std::uniform_real_distribution is implementation-defined).

#include <cstdint>
#include <random>

namespace toothprep::phantom::detail {

/// SplitMix64 finaliser: derives independent seeds for sub-streams (the tooth, each neighbour).
constexpr std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  /// Uniform in [0, 1) from the top 53 bits of one draw.
  double unit() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * unit(); }
  /// Uniform in [c·(1-f), c·(1+f)).
  double around(double c, double f) { return c * uniform(1.0 - f, 1.0 + f); }

 private:
  std::mt19937_64 g_;
};

}  // namespace toothprep::phantom::detail

// A small seeded generator (xoshiro256++) with its own normal draw, so a random stream is part of an
// explicit State (copyable, comparable) and gives the same numbers on every compiler and standard
// library. std::normal_distribution is neither portable nor stateless (it caches a second value).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace snnpilot {

struct Rng {
  std::uint64_t s[4] = {0, 0, 0, 0};

  /// Seeds the four words from one 64-bit seed (splitmix64), as the xoshiro authors recommend.
  static Rng from_seed(std::uint64_t seed) {
    Rng r;
    std::uint64_t x = seed;
    for (auto& w : r.s) {
      x += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      w = z ^ (z >> 31);
    }
    return r;
  }

  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s[0] + s[3], 23) + s[0];
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box–Muller, one value per call: no cached half).
  double normal() {
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

  bool operator==(const Rng&) const = default;

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
};

}  // namespace snnpilot

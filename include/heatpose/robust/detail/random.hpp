// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file robust/detail/random.hpp
/// A small, fully specified random generator for RANSAC (xoshiro256**, Blackman and Vigna
/// 2018, seeded through splitmix64). Unlike std::uniform_int_distribution, its output is the
/// same on every standard library, so a seed gives the same result everywhere.
#pragma once

#include <cstdint>

namespace heatpose {
namespace detail {

class RansacRng {
 public:
  explicit RansacRng(std::uint64_t seed) {
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      word = z ^ (z >> 31);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  /// Uniform in [0, n) for 0 < n < 2^32 (multiply-shift; bias below 2^-32 * n).
  int below(int n) {
    const std::uint64_t r = next() >> 32;
    return static_cast<int>((r * static_cast<std::uint64_t>(n)) >> 32);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4];
};

}  // namespace detail
}  // namespace heatpose

// Portable deterministic random numbers: std::mt19937_64 (its output sequence is fixed by the C++
// standard) with our own mapping to doubles, so results do not depend on the library's
// implementation-defined distributions.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>

namespace gran::dem {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  // uniform in [0, 1): top 53 bits of one draw
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  // standard normal by Box-Muller on our own uniforms (one value per call, second discarded)
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  // integer in [0, n): rejection-free multiply-shift is biased; use rejection for exactness
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t lim = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t x;
    do x = g_(); while (x >= lim);
    return x % n;
  }

 private:
  std::mt19937_64 g_;
};

}  // namespace gran::dem

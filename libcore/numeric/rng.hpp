// The toolkit's one random generator: xoshiro256** seeded by SplitMix64 (Blackman & Vigna 2018,
// "Scrambled linear pseudorandom number generators"; Steele, Lea & Flood 2014 for SplitMix64),
// with our own maps to doubles and integers, so the same seed gives the same bytes on every
// platform (std:: distributions are implementation-defined). Used by entropy (resamples,
// dequantisation), stats (bootstrap, synthetic series) and dem (the initial gas).
#pragma once
#include <cstddef>
#include <cstdint>

namespace gran::numeric {

class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  double uniform();                       // [0, 1) with 53 random bits
  // uniform integer in [0, n): floor(uniform() n) (bias <= n 2^-53, negligible for resampling)
  std::size_t below(std::size_t n);
  // standard normal by Box-Muller; the pair's second value is kept for the next call
  double normal();

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace gran::numeric

// Small portable generators for the stats room, so bootstrap resamples and synthetic series are
// the same bytes on every platform (std:: distributions are implementation-defined).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace gran::stats {

// SplitMix64 (Steele, Lea & Flood 2014).
struct SplitMix64 {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  double uniform() { return static_cast<double>((next() >> 11) + 1) * 0x1.0p-53; }  // in (0, 1]
  // Standard normal by Box-Muller (one value per call; the cosine half is dropped for simplicity).
  double normal() { return std::sqrt(-2 * std::log(uniform())) * std::cos(6.283185307179586 * uniform()); }
};

}  // namespace gran::stats

#include "numeric/rng.hpp"

#include <cmath>

namespace gran::numeric {
namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

Rng::Rng(std::uint64_t seed) {
  for (auto& s : s_) s = splitmix64(seed);
}
std::uint64_t Rng::next() {
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9, t = s_[1] << 17;
  s_[2] ^= s_[0]; s_[3] ^= s_[1]; s_[1] ^= s_[2]; s_[0] ^= s_[3]; s_[2] ^= t; s_[3] = rotl(s_[3], 45);
  return result;
}
double Rng::uniform() { return double(next() >> 11) * 0x1.0p-53; }
std::size_t Rng::below(std::size_t n) { return std::size_t(uniform() * double(n)) % n; }
double Rng::normal() {
  if (has_spare_) { has_spare_ = false; return spare_; }
  double u = 0;
  while (u == 0) u = uniform();
  const double v = uniform(), r = std::sqrt(-2 * std::log(u));
  spare_ = r * std::sin(2 * M_PI * v); has_spare_ = true;
  return r * std::cos(2 * M_PI * v);
}

}  // namespace gran::numeric

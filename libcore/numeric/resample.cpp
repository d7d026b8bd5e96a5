#include "numeric/resample.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace gran::numeric {

std::vector<std::size_t> draw(std::size_t n, Rng& rng, Resampling method) {
  std::vector<std::size_t> c;
  if (method == Resampling::bootstrap) {
    c.reserve(n);
    for (std::size_t i = 0; i < n; ++i) c.push_back(rng.below(n));
    return c;
  }
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  const std::size_t b = n / 2;
  for (std::size_t i = 0; i < b; ++i) std::swap(idx[i], idx[i + rng.below(n - i)]);  // partial Fisher-Yates
  // the chosen units in ascending order (a mark per unit: O(n), no sort)
  std::vector<char> chosen(n, 0);
  for (std::size_t i = 0; i < b; ++i) chosen[idx[i]] = 1;
  c.reserve(b);
  for (std::size_t i = 0; i < n; ++i)
    if (chosen[i]) c.push_back(i);
  return c;
}

std::vector<std::vector<std::size_t>> partition(std::size_t n, std::size_t k, Rng& rng) {
  if (k < 1 || k > n) throw std::invalid_argument("partition: need 1 <= k <= n parts");
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  for (std::size_t i = 0; i + 1 < n; ++i) std::swap(idx[i], idx[i + rng.below(n - i)]);  // Fisher-Yates
  std::vector<std::vector<std::size_t>> parts(k);
  std::size_t at = 0;
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t size = n / k + (j < n % k ? 1 : 0);
    parts[j].assign(idx.begin() + std::ptrdiff_t(at), idx.begin() + std::ptrdiff_t(at + size));
    std::sort(parts[j].begin(), parts[j].end());
    at += size;
  }
  return parts;
}

}  // namespace gran::numeric

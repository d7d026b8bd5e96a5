// Sample quantile, type 7 of Hyndman & Fan (1996) (R's default): with h = (n - 1) p,
// Q(p) = x_(floor h) + (h - floor h) (x_(floor h + 1) - x_(floor h)), x_(k) the 0-based order
// statistics. The toolkit's one quantile (bootstrap intervals, IQRs of bin widths and bandwidths).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace gran::numeric {

// s sorted ascending, non-empty; 0 <= p <= 1.
inline double quantile7_sorted(const std::vector<double>& s, double p) {
  const double h = (double(s.size()) - 1) * p;
  const std::size_t lo = std::size_t(std::floor(h)), hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (h - double(lo)) * (s[hi] - s[lo]);
}

// Unsorted v (taken by value): the two order statistics by selection, O(n); the same value as
// quantile7_sorted of the sorted v.
inline double quantile7(std::vector<double> v, double p) {
  const double h = (double(v.size()) - 1) * p;
  const std::size_t lo = std::size_t(std::floor(h));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(lo), v.end());
  const double vlo = v[lo];
  const double vhi = lo + 1 < v.size() ? *std::min_element(v.begin() + std::ptrdiff_t(lo) + 1, v.end()) : vlo;
  return vlo + (h - double(lo)) * (vhi - vlo);
}

}  // namespace gran::numeric

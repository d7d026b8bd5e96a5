#include "entropy/spacing.hpp"

#include "numeric/periodic.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gran::entropy {

SpacingResult m_spacing_entropy(const Samples& x, const Axis& axis, int m) {
  const char* who = "m-spacing entropy";
  if (x.cols() != 1) throw EntropyError("m-spacing entropy is 1-D: give one column (use Voronoi/kNN for joints)");
  check_finite(x, who, 4);
  refuse_integer(x, who);
  const std::size_t n = std::size_t(x.rows());
  if (m <= 0) m = std::max(2, int(std::floor(0.5 * std::cbrt(double(n)) + 0.5)));
  if (2 * std::size_t(m) >= n) {
    std::ostringstream s;
    s << who << ": window 2m = " << 2 * m << " must be < N = " << n;
    throw EntropyError(s.str());
  }
  std::vector<double> v(x.data(), x.data() + n);
  SpacingResult r;
  r.n = n; r.m = m;
  const std::size_t mm = std::size_t(m);
  if (axis.kind == Axis::Kind::periodic) {
    const double L = axis.length();
    if (!(L > 0) || !std::isfinite(L)) throw EntropyError(std::string(who) + ": periodic axis needs a finite period");
    for (auto& t : v) t = numeric::wrap_offset(t, axis.lo, L);
    radix_sort(v);  // (the values std::sort gives; a tie, in any order, is refused below)
    // ties: checked on the sorted values (one sort instead of find_ties' index sort); the
    // standard message of refuse_ties if the raw values tie, else a tie on the circle
    if (std::adjacent_find(v.begin(), v.end()) != v.end()) {
      refuse_ties(x, who);
      throw EntropyError(std::string(who) + ": values tied modulo the period (the same point on the circle)");
    }
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t u = i + mm, l = i + n - mm;  // indices mod n
      const double gap = (u < n ? v[u] : v[u - n] + L) - (l < n ? v[l] - L : v[l - n]);
      if (!(gap > 0)) throw EntropyError(std::string(who) + ": zero spacing after wrapping (values tied mod period)");
      s += std::log(gap);
    }
    r.value = s / double(n) - digamma(2.0 * m) + digamma(double(n));
    return r;
  }
  radix_sort(v);
  if (std::adjacent_find(v.begin(), v.end()) != v.end()) refuse_ties(x, who);  // throws, names the tie
  double s = 0, s_psi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t l = i >= mm ? i - mm : 0, u = std::min(i + mm, n - 1);
    s += std::log(v[u] - v[l]);
    if (u - l != 2 * mm) s_psi += digamma(double(u - l));  // clamped ends only
  }
  s_psi += double(n - 2 * mm) * digamma(2.0 * m);          // the n - 2m full windows
  r.value = (s - s_psi) / double(n) + digamma(double(n) + 1);
  return r;
}

}  // namespace gran::entropy

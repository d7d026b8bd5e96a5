// Internal: the CGAL kernel of the 3-D/4-D Voronoi cells, Epick_d with a floating-point filter in
// front of its two Delaunay predicates (orientation, side of the oriented circumsphere).
//
// Epick_d (CGAL 5.5) has static filters in 2-D only: above it every predicate runs in interval
// arithmetic (rounding-mode switches) before the exact Mpzf fallback. Here the determinant is first
// evaluated in plain doubles with a forward error bound; when |det| exceeds the bound its sign is
// the exact sign; where it does not, a determinant that mirror images make exactly zero is
// recognised as such (parallel_pairs, below), and otherwise the call goes to Epick_d's own
// predicate unchanged. A predicate's sign
// is a property of the input, not of how it is computed, so the triangulation (and every cell
// volume) is the one Epick_d alone builds, bit for bit: only the cost changes.
//
// Error bound: entries a = fl(x - q) (and fl(sum of squares) for the lifted column), the N x N
// determinant by the Laplace expansion over the minors of the trailing columns (row subsets as
// bit masks), the permanent P of |a| along the same expansion. Every term of the expansion passes
// through at most 6 + sum_{k=2..5} k = 20 roundings, so |fl(det) - det| <= gamma_20 P (1 + gamma_20)
// with gamma_n = n u / (1 - n u) ~ 2.2e-15 for u = 2^-53 (Higham, "Accuracy and Stability of
// Numerical Algorithms", 2nd ed., section 3.1, Lemma 3.1 and 3.3); the filter uses 1e-12 P (a
// factor ~450 spare, which also covers a directed rounding mode's one-ulp errors) plus 1e-290 for
// gradual underflow, and gives up on anything non-finite.
#pragma once
#include <CGAL/Epick_d.h>

#include <cmath>
#include <cstdint>

namespace gran::entropy::detail {

constexpr int bits_set(unsigned s) { return s ? int(s & 1u) + bits_set(s >> 1) : 0; }

// The minor of rows `s` (a bit mask) and the last popcount(s) columns, and its permanent of |a|,
// by the expansion along its first column into minors of fewer rows (masks below s, already
// computed: masks are filled in increasing order); unrolled at compile time.
template <int N, unsigned s>
inline void minors(const double (&a)[N][N], const double (&abs_a)[N][N], double* m, double* p) {
  if constexpr (s < (1u << N)) {
    constexpr int k = bits_set(s), col = N - k;
    if constexpr (k == 1) {
      constexpr int i = __builtin_ctz(s);
      m[s] = a[i][col];
      p[s] = abs_a[i][col];
    } else {
      double v = 0, w = 0;
      int sign = 1;
      for (int i = 0; i < N; ++i) {
        if (!(s >> i & 1)) continue;
        const unsigned rest = s ^ (1u << i);
        v += sign * (a[i][col] * m[rest]);
        w += abs_a[i][col] * p[rest];
        sign = -sign;
      }
      m[s] = v;
      p[s] = w;
    }
    minors<N, s + 1>(a, abs_a, m, p);
  }
}

// The minors alone (the same arithmetic as minors() above, without the permanent).
template <int N, unsigned s>
inline void det_minors(const double (&a)[N][N], double* m) {
  if constexpr (s < (1u << N)) {
    constexpr int k = bits_set(s), col = N - k;
    if constexpr (k == 1) {
      m[s] = a[__builtin_ctz(s)][col];
    } else {
      double v = 0;
      int sign = 1;
      for (int i = 0; i < N; ++i) {
        if (!(s >> i & 1)) continue;
        v += sign * (a[i][col] * m[s ^ (1u << i)]);
        sign = -sign;
      }
      m[s] = v;
    }
    det_minors<N, s + 1>(a, m);
  }
}

// sign of det(a) (N x N, row-major) if the floating-point value certifies it, else 0 (unknown).
// The permanent P of |a| is at most the product of the row sums of |a| (its terms are some of that
// product's), so a determinant beyond that looser bound is certified without computing P (about
// half the work); only the rest compute P and decide as before: the same decisions.
template <int N>
int certified_sign(const double (&a)[N][N], const double (&abs_a)[N][N]) {
  double m[1u << N], p[1u << N];
  det_minors<N, 1>(a, m);
  const double det = m[(1u << N) - 1];
  if (!std::isfinite(det)) return 0;
  double rows = 1;
  for (int i = 0; i < N; ++i) {
    double r = 0;
    for (int j = 0; j < N; ++j) r += abs_a[i][j];
    rows *= r;
  }
  const double loose = 1e-12 * rows + 1e-290;
  if (std::isfinite(loose) && (det > loose || det < -loose)) return det > 0 ? 1 : -1;
  minors<N, 1>(a, abs_a, m, p);
  const double bound = 1e-12 * p[(1u << N) - 1] + 1e-290;
  if (!std::isfinite(bound)) return 0;
  return det > bound ? 1 : det < -bound ? -1 : 0;
}

// Exactly zero by symmetry (the case the filter cannot certify and Epick_d then evaluates in Mpzf
// arithmetic): k points whose affine hull is smaller than k - 1 because two of its pairs {a, b},
// {c, d} each differ in one coordinate j alone, the same j, so b - a and d - c are both parallel
// to e_j. The mirror images of the clipping make such sets: a point and its image across a face
// x_j = c differ in x_j alone. lifted: the points taken as (x, |x|^2) (the in-sphere test), whose
// pair difference is (b_j - a_j) (e_j, a_j + b_j): parallel when the two pairs also have the same
// exact sum a_j + b_j (compared as TwoSum's s + e, which represents it exactly), as images across
// one face do (x -> -x across 0; x -> 2 - x across 1 wherever that difference is exact). Then the
// determinant is 0 as a real number, which is the exact predicate's answer, so returning it
// changes no sign (the degenerate cases are then CGAL's symbolic perturbation, as before).
template <int D, int K>
bool parallel_pairs(const double* const (&p)[K], bool lifted) {
  struct Key { int j; double s, e; };
  Key seen[K * (K - 1) / 2];
  int n = 0;
  for (int a = 0; a < K; ++a)
    for (int b = a + 1; b < K; ++b) {
      int differ = -1, count = 0;
      for (int j = 0; j < D; ++j)
        if (p[a][j] != p[b][j]) { differ = j; ++count; }
      if (count != 1) continue;
      const double x = p[a][differ], y = p[b][differ];
      const double s = x + y, yv = s - x, xv = s - yv, e = (x - xv) + (y - yv);  // TwoSum: s + e = x + y exactly
      if (!std::isfinite(s) || !std::isfinite(e)) continue;
      for (int t = 0; t < n; ++t)
        if (seen[t].j == differ && (!lifted || (seen[t].s == s && seen[t].e == e))) return true;
      seen[n++] = {differ, s, e};
    }
  return false;
}

template <int D>
struct FilteredEpick : CGAL::Epick_d<CGAL::Dimension_tag<D>> {
  using Base = CGAL::Epick_d<CGAL::Dimension_tag<D>>;
  using Point_d = typename Base::Point_d;
  FilteredEpick() : Base(D) {}
  explicit FilteredEpick(int d) : Base(d) {}

  static const double* coords(const Point_d& p) { return &*p.cartesian_begin(); }

  // Epick_d's sign of det [p_i - p_0]_{i=1..D}
  struct Orientation_d {
    typename Base::Orientation_d exact;
    template <class Iter>
    CGAL::Orientation operator()(Iter f, Iter e) const {
      const Iter first = f;
      const double* p0 = coords(*f);
      double a[D][D], b[D][D];
      ++f;
      for (int i = 0; i < D; ++i, ++f) {
        const double* p = coords(*f);
        for (int j = 0; j < D; ++j) { a[i][j] = p[j] - p0[j]; b[i][j] = std::fabs(a[i][j]); }
      }
      const int s = certified_sign<D>(a, b);
      if (s != 0) return s > 0 ? CGAL::POSITIVE : CGAL::NEGATIVE;
      const double* pts[D + 1];
      Iter it = first;
      for (int i = 0; i <= D; ++i, ++it) pts[i] = coords(*it);
      if (parallel_pairs<D, D + 1>(pts, false)) return CGAL::ZERO;
      return exact(first, e);
    }
  };

  // Epick_d's side of the oriented sphere: det [p_i - q, |p_i - q|^2]_{i=0..D}, negated in odd D
  struct Side_of_oriented_sphere_d {
    typename Base::Side_of_oriented_sphere_d exact;
    template <class Iter>
    CGAL::Oriented_side operator()(Iter f, Iter e, const Point_d& q) const {
      const double* c = coords(q);
      double a[D + 1][D + 1], b[D + 1][D + 1];
      Iter it = f;
      for (int i = 0; i <= D; ++i, ++it) {
        const double* p = coords(*it);
        double s2 = 0;
        for (int j = 0; j < D; ++j) {
          a[i][j] = p[j] - c[j];
          b[i][j] = std::fabs(a[i][j]);
          s2 += a[i][j] * a[i][j];
        }
        a[i][D] = b[i][D] = s2;
      }
      int s = certified_sign<D + 1>(a, b);
      if (s == 0) {
        const double* pts[D + 2];
        Iter jt = f;
        for (int i = 0; i <= D; ++i, ++jt) pts[i] = coords(*jt);
        pts[D + 1] = c;
        if (parallel_pairs<D, D + 2>(pts, true)) return CGAL::ON_ORIENTED_BOUNDARY;
        return exact(f, e, q);
      }
      if (D % 2) s = -s;
      return s > 0 ? CGAL::ON_POSITIVE_SIDE : CGAL::ON_NEGATIVE_SIDE;
    }
  };

  Orientation_d orientation_d_object() const { return Orientation_d{Base::orientation_d_object()}; }
  Side_of_oriented_sphere_d side_of_oriented_sphere_d_object() const {
    return Side_of_oriented_sphere_d{Base::side_of_oriented_sphere_d_object()};
  }
};

}  // namespace gran::entropy::detail

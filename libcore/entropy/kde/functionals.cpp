// Density-derivative functionals psi_r: binned (functionals.hpp) and exact pair sums; psi_functional.
#include "entropy/kde/functionals.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace gran::entropy {
namespace kde_impl {


std::vector<Term> laplacian_terms(int d, int k) {
  std::vector<Term> out;
  std::vector<int> a(std::size_t(d), 0);
  std::function<void(int, int)> rec = [&](int j, int left) {
    if (j == d - 1) {
      a[std::size_t(j)] = left;
      double c = std::tgamma(k + 1.0);
      Term t;
      for (int i = 0; i < d; ++i) { c /= std::tgamma(a[std::size_t(i)] + 1.0); t.r.push_back(2 * a[std::size_t(i)]); }
      t.coef = c;
      out.push_back(t);
      return;
    }
    for (int v = 0; v <= left; ++v) { a[std::size_t(j)] = v; rec(j + 1, left - v); }
  };
  rec(0, k);
  return out;
}

std::size_t smooth_size(std::size_t n) {  // smallest 2^a 3^b 5^c >= n (fast kissfft sizes)
  for (std::size_t m = std::max<std::size_t>(n, 1);; ++m) {
    std::size_t t = m;
    for (std::size_t p : {2u, 3u, 5u}) while (t % p == 0) t /= p;
    if (t == 1) return m;
  }
}


namespace {

// The same functionals by exact pair sums (i = j included), minimum image on periodic axes.
double psi_exact(const Samples& Z, const std::vector<ZAxis>& ax, const std::vector<Term>& terms, double g) {
  const int d = int(Z.cols());
  const Eigen::Index n = Z.rows();
  int rmax = 0;
  for (const auto& t : terms)
    for (int r : t.r) rmax = std::max(rmax, r);
  std::vector<double> K(std::size_t(d * (rmax + 1)));
  auto pair = [&](Eigen::Index i, Eigen::Index j) {
    for (int c = 0; c < d; ++c) {
      double dz = Z(i, c) - Z(j, c);
      if (ax[std::size_t(c)].kind == Axis::Kind::periodic) {
        const double L = ax[std::size_t(c)].period();
        dz = numeric::minimum_image(dz, L);
      }
      const double u = dz / g, e = phi(u);
      double h0 = 1, h1 = u;  // He_r(u) by the recurrence
      for (int r = 0; r <= rmax; ++r) {
        const double he = r == 0 ? 1 : r == 1 ? u : 0;
        double v = he;
        if (r >= 2) { v = u * h1 - (r - 1) * h0; h0 = h1; h1 = v; }
        K[std::size_t(c * (rmax + 1) + r)] = (r % 2 ? -1.0 : 1.0) * v * e / std::pow(g, r + 1);
      }
    }
    double s = 0;
    for (const auto& t : terms) {
      double p = t.coef;
      for (int c = 0; c < d; ++c) p *= K[std::size_t(c * (rmax + 1) + t.r[std::size_t(c)])];
      s += p;
    }
    return s;
  };
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) sum += pair(i, j);
  // every term has an even order |r|, so D^r phi is even and the pair (j, i) equals (i, j)
  sum = 2 * sum + double(n) * pair(0, 0);
  return sum / (double(n) * double(n));
}

}  // namespace
}  // namespace kde_impl

using namespace kde_impl;

double psi_functional(const Samples& Z, const std::vector<int>& r, double g, bool binned, double per_g) {
  if (std::size_t(Z.cols()) != r.size()) throw EntropyError("psi_functional: r needs one order per column");
  int order = 0;
  for (int v : r) order += v;
  if (order % 2) throw EntropyError("psi_functional: odd total order (the functional vanishes)");
  const std::vector<ZAxis> ax(std::size_t(Z.cols()));
  const std::vector<Term> t{Term{r, 1.0}};
  if (!binned) return psi_exact(Z, ax, t, g);
  BinnedFunctionals b;
  if (!b.build(Z, ax, g, per_g > 0 ? per_g : kBinPerG[std::min<Eigen::Index>(Z.cols(), 4)], 1u << 24))
    throw EntropyError("psi_functional: binned grid too large");
  return b.eval(t);
}

}  // namespace gran::entropy

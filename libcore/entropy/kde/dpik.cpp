// KernSmooth's 1-D direct plug-in bandwidth dpik (Sheather & Jones 1991; Wand & Jones 1995 s.3.6).
#include "entropy/kde/internal.hpp"

#include "numeric/quantile.hpp"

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

// ---------------------------------------------------------------- 1-D dpik (KernSmooth)
std::vector<double> linbin(const std::vector<double>& x, double a, double b, int M) {
  std::vector<double> c(std::size_t(M), 0.0);
  const double delta = (b - a) / (M - 1);
  for (double v : x) {
    const double t = (v - a) / delta;
    const int i = int(std::floor(t));
    const double r = t - i;
    if (i >= 0 && i < M - 1) { c[std::size_t(i)] += 1 - r; c[std::size_t(i) + 1] += r; }
    else if (i == M - 1 && r == 0) c[std::size_t(i)] += 1;
  }
  return c;
}

double hermite(int r, double x) {  // probabilists' He_r
  double h0 = 1, h1 = x;
  if (r == 0) return 1;
  for (int i = 2; i <= r; ++i) { const double h2 = x * h1 - (i - 1) * h0; h0 = h1; h1 = h2; }
  return h1;
}

// KernSmooth::bkfe(gcounts, drv, h, binned = TRUE): n^-2 sum_kl c_k c_l phi_h^{(drv)}((k-l) delta)
double bkfe(const std::vector<double>& c, int drv, double h, double a, double b) {
  const int M = int(c.size());
  const double delta = (b - a) / (M - 1);
  const int L = std::min(int(std::floor((4 + drv) * h / delta)), M);
  std::vector<double> kap(std::size_t(L) + 1);
  for (int l = 0; l <= L; ++l) {
    const double arg = l * delta / h;
    kap[std::size_t(l)] = hermite(drv, arg) * phi(arg) / std::pow(h, drv + 1);
  }
  double n = 0, s = 0;
  for (double v : c) n += v;
  for (int k = 0; k < M; ++k) {
    if (c[std::size_t(k)] == 0) continue;
    double conv = 0;
    for (int l = std::max(0, k - L); l <= std::min(M - 1, k + L); ++l) conv += kap[std::size_t(std::abs(k - l))] * c[std::size_t(l)];
    s += c[std::size_t(k)] * conv;
  }
  return s / (n * n);
}

}  // namespace kde_impl

using namespace kde_impl;

double dpik(const Eigen::VectorXd& x) {
  const std::size_t n = std::size_t(x.size());
  if (n < 3) throw EntropyError("dpik: need at least 3 points");
  std::vector<double> v(x.data(), x.data() + n);
  const double mean = x.mean();
  double ss = 0;
  for (double t : v) ss += (t - mean) * (t - mean);
  const double sd = std::sqrt(ss / double(n - 1));
  const double iqr = (numeric::quantile7(v, 0.75) - numeric::quantile7(v, 0.25)) / 1.349;
  const double scalest = std::min(iqr, sd);
  if (!(scalest > 0)) throw EntropyError("dpik: scale estimate is zero (IQR = 0: heavily tied data)");
  const double a = *std::min_element(v.begin(), v.end()), b = *std::max_element(v.begin(), v.end());
  for (double& t : v) t = (t - mean) / scalest;
  const double sa = (a - mean) / scalest, sb = (b - mean) / scalest;
  const int M = 401;
  const std::vector<double> c = linbin(v, sa, sb, M);
  const double nn = double(n);
  double alpha = std::pow(2 * std::pow(std::sqrt(2.0), 9) / (7 * nn), 1.0 / 9);
  const double psi6 = bkfe(c, 6, alpha, sa, sb);
  alpha = std::pow(-3 * std::sqrt(2 / M_PI) / (psi6 * nn), 1.0 / 7);
  const double psi4 = bkfe(c, 4, alpha, sa, sb);
  const double del0 = 1 / std::pow(4 * M_PI, 0.1);
  return scalest * del0 * std::pow(1 / (psi4 * nn), 0.2);
}

}  // namespace gran::entropy

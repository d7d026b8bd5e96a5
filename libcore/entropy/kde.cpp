#include "entropy/kde.hpp"

#include "numeric/periodic.hpp"
#include "numeric/quantile.hpp"

#include "entropy/kdtree.hpp"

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
#include <mutex>
#include <unsupported/Eigen/FFT>

namespace gran::entropy {
namespace {

constexpr double kCut = 7.0;            // kernel truncation radius in bandwidths
constexpr std::size_t kMaxCells = 1u << 22;
constexpr std::size_t kPilotRows = 2500;
// grid points per pilot bandwidth of the binned functionals, by dimension (index d; see test_kde.cpp)
constexpr double kBinPerG[5] = {0, 8, 5, 3, 2.5};
// binned sums use the smear-corrected grid kernel (see grid_kernel, BinnedFunctionals::eval)
constexpr bool kSmearCorrect = true;
// grid spacings tried by the binned evaluation, in bandwidths: h/5, else h/3, else h/2 (with the
// smear correction the binned LOO entropy is within 1e-4 nats of the exact sum at h/2, d <= 3)
constexpr double kEvalPerH[] = {5, 3, 2};
const double kInvSqrt2Pi = 1.0 / std::sqrt(2 * M_PI);

inline double phi(double u) { return kInvSqrt2Pi * std::exp(-0.5 * u * u); }

// Kernel weights w_r = exp(-d2_r c) for d2_r <= R2, else 0, for the exact sums.  exp(x), x <= 0:
// x = k ln 2 + r (k by the round-to-nearest magic constant 1.5 2^52, |r| <= ln2/2, Cody-Waite
// split of ln 2), exp(r) by its degree-12 Taylor polynomial (truncation < 2e-16 relative; checked
// against std::exp in test_kde.cpp), 2^k through the exponent bits; x >= -700 by the clamp at R2.
// Branch- and libm-free so that the loop vectorises; GCC if-converts the comparisons only without
// -ftrapping-math (FP exception flags, which nothing here reads; the arithmetic is unchanged).
// On x86-64 an AVX2 clone is chosen at load time (ifunc); without FMA contraction it performs the
// same IEEE operations as the SSE2 baseline, so results are bit-identical on every machine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC optimize("no-trapping-math")
#endif
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
__attribute__((target_clones("avx2", "default")))
#endif
void kernel_weights(const double* d2, double* w, std::size_t m, double R2, double c) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 2^52
  std::int64_t mb;
  std::memcpy(&mb, &kMagic, sizeof kMagic);
  for (std::size_t i = 0; i < m; ++i) {
    const double a = d2[i];
    const double t = a < R2 ? a : R2;
    const double x = -t * c;  // in [-R2 c, 0] = [-kCut^2 / 2, 0]
    const double y = x * 1.4426950408889634 + kMagic;
    const double k = y - kMagic;
    const double r = (x - k * 0.6931471803691238) - k * 1.9082149292705877e-10;
    double p = 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    std::int64_t yb;
    std::memcpy(&yb, &y, sizeof y);
    const std::int64_t bits = (yb - mb + 1023) << 52;  // yb - mb = k exactly
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    w[i] = a <= R2 ? p * scale : 0.0;
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

// Axis in whitened coordinates.
struct ZAxis {
  Axis::Kind kind = Axis::Kind::open;
  double lo = -INFINITY, hi = INFINITY;
  double period() const { return hi - lo; }
};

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

// ------------------------------------------------------- d-dim sphered two-stage plug-in
// Radial polynomial P_k with Delta^k phi_1(x) = phi_1(x) P_k(|x|^2):
// Delta[q(s) e^{-s/2}] = e^{-s/2} [4 s q'' + (2d - 4s) q' + (s - d) q].
std::vector<double> laplacian_poly(int d, int k) {
  std::vector<double> q{1.0};
  for (int it = 0; it < k; ++it) {
    std::vector<double> r(q.size() + 1, 0.0);
    for (std::size_t p = 0; p < q.size(); ++p) {
      const double c = q[p];
      // s^p terms: q' = p s^{p-1}, q'' = p(p-1) s^{p-2}
      if (p >= 1) r[p - 1] += c * (4.0 * p * (p - 1) + 2.0 * d * p);  // 4s q'' + 2d q'
      r[p] += c * (-4.0 * p - d);                                        // -4s q' - d q
      r[p + 1] += c;                                                     // s q
    }
    q = r;
  }
  return q;
}

double prod_d2j(int d, int k) { double p = 1; for (int j = 0; j < k; ++j) p *= d + 2 * j; return p; }

// psi_{2k} = n^-2 sum_ij Delta^k phi_g(z_i - z_j) (including i = j), min-image on periodic axes.
// the sample's columns divided by g, each contiguous (the pair sums stream along a column)
std::vector<std::vector<double>> scaled_columns(const Samples& Z, int d, std::size_t n, double g) {
  std::vector<std::vector<double>> col(static_cast<std::size_t>(d), std::vector<double>(n));
  for (int c = 0; c < d; ++c)
    for (std::size_t i = 0; i < n; ++i) col[std::size_t(c)][i] = Z(Eigen::Index(i), c) / g;
  return col;
}

double psi_hat(const Samples& Z, const std::vector<ZAxis>& ax, int k, double g) {
  const int d = int(Z.cols());
  const std::size_t n = std::size_t(Z.rows());
  const std::vector<double> P = laplacian_poly(d, k);
  const std::size_t np = P.size();
  // columns in units of g (row i against rows j > i: vectorised passes, as in ExactDensity)
  const std::vector<std::vector<double>> col = scaled_columns(Z, d, n, g);
  constexpr double kMagic = 6755399441055744.0;  // (x + kMagic) - kMagic = round(x), |x| < 2^51
  std::vector<double> sq(n), w(n);
  double sum = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t m = n - i - 1;
    std::fill(sq.begin(), sq.begin() + std::ptrdiff_t(m), 0.0);
    for (int c = 0; c < d; ++c) {
      const double* zc = col[std::size_t(c)].data() + i + 1;
      const double zi = col[std::size_t(c)][i];
      if (ax[std::size_t(c)].kind == Axis::Kind::periodic) {  // minimum image
        const double L = ax[std::size_t(c)].period() / g, iL = 1 / L;
        for (std::size_t j = 0; j < m; ++j) {
          double dz = zc[j] - zi;
          dz -= L * ((dz * iL + kMagic) - kMagic);
          sq[j] += dz * dz;
        }
      } else {
        for (std::size_t j = 0; j < m; ++j) { const double dz = zc[j] - zi; sq[j] += dz * dz; }
      }
    }
    kernel_weights(sq.data(), w.data(), m, 200.0, 0.5);  // exp(-s/2), 0 beyond s = 200 (as before)
    double lanes[4] = {0, 0, 0, 0};
    for (std::size_t j = 0; j < m; ++j) {
      double v = P[np - 1];
      for (std::size_t p = np - 1; p-- > 0;) v = v * sq[j] + P[p];
      lanes[j % 4] += w[j] * v;
    }
    sum += (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
  }
  sum = 2 * sum + double(n) * P[0];
  return sum * std::pow(2 * M_PI, -0.5 * d) * std::pow(g, -d - 2 * k) / (double(n) * double(n));
}

// ------------------------------------------- binned density-derivative functionals
// psi_r(g) = n^-2 sum_{i,j} D^r phi_g(z_i - z_j), r a multi-index, phi_g = N(0, g^2 I) (the
// pilot of the sphered data), estimated on a grid as in Wand & Jones (1995, "Kernel Smoothing",
// appendix D) / KernSmooth::bkfe / ks::kfe(binned = TRUE): linear binning c_k on a grid of
// spacing delta, then n^-2 sum_{k,l} c_k c_l D^r phi_g(x_k - x_l) = n^-2 sum_o A(o) prod_j
// phi_g^{(r_j)}(o_j delta_j), A(o) = sum_k c_k c_{k+o} the grid autocorrelation (one FFT pair,
// zero-padded beyond the kernel reach 7g; circular with a wrapped kernel on periodic axes).  One
// A serves every r at this g (the kernel D^r phi_g = prod_j phi_g^{(r_j)} is separable), the sum
// over offsets is contracted axis by axis.  Grid spacing delta = g / kBinPerG (binning error
// O((delta/g)^2), measured in test_kde.cpp against the exact pair sums).
struct Term { std::vector<int> r; double coef; };

// Delta^k = sum_{|a| = k} k!/(a_1! ... a_d!) prod_j d^{2 a_j}/dx_j^{2 a_j}  (multinomial)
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

class BinnedFunctionals {
 public:
  // Grid for bandwidth g; false (nothing built) if the padded grid would exceed max_cells.
  bool build(const Samples& Z, const std::vector<ZAxis>& ax, double g, double per_g, double max_cells) {
    d_ = int(Z.cols());
    if (d_ < 1 || d_ > 8) return false;
    n_ = double(Z.rows());
    g_ = g;
    frac_.clear();
    frac_.reserve(std::size_t(Z.size()));
    const double target = g / per_g, reach = kCut * g;
    std::vector<std::size_t> P(static_cast<std::size_t>(d_), 0);
    M_.assign(std::size_t(d_), 0); L_.assign(std::size_t(d_), 0); W_.assign(std::size_t(d_), 0);
    delta_.assign(std::size_t(d_), 0); origin_.assign(std::size_t(d_), 0); periodic_.assign(std::size_t(d_), false);
    double cells = 1, window = 1;
    for (int j = 0; j < d_; ++j) {
      const std::size_t J = std::size_t(j);
      const ZAxis& a = ax[J];
      if (a.kind == Axis::Kind::periodic) {
        periodic_[J] = true;
        M_[J] = int(smooth_size(std::size_t(std::max(8.0, std::ceil(a.period() / target)))));
        delta_[J] = a.period() / M_[J];
        origin_[J] = a.lo;
        P[J] = std::size_t(M_[J]);
        W_[J] = M_[J];
      } else {
        const double lo = Z.col(j).minCoeff(), hi = Z.col(j).maxCoeff();
        const double span = std::max(hi - lo, 1e-12);
        M_[J] = std::max(2, int(std::ceil(span / target)) + 1);
        delta_[J] = span / (M_[J] - 1);
        origin_[J] = lo;
        L_[J] = std::min(M_[J] - 1, int(std::ceil(reach / delta_[J])));
        P[J] = smooth_size(std::size_t(M_[J] + L_[J]));
        W_[J] = 2 * L_[J] + 1;
      }
      cells *= double(P[J]);
      window *= W_[J];
      if (cells > max_cells) return false;
    }
    // linear binning (Wand & Jones 1995 D.2): each point spreads its unit mass over the 2^d corners
    std::vector<std::size_t> stride(std::size_t(d_), 1);
    for (int j = d_ - 2; j >= 0; --j) stride[std::size_t(j)] = stride[std::size_t(j) + 1] * P[std::size_t(j) + 1];
    const std::size_t total = std::size_t(cells);
    std::vector<std::complex<double>> c(total, 0.0);
    for (Eigen::Index i = 0; i < Z.rows(); ++i) {
      int i0[8] = {};
      double fr[8] = {};
      for (int j = 0; j < d_; ++j) {
        const std::size_t J = std::size_t(j);
        double t = (Z(i, j) - origin_[J]) / delta_[J];
        if (periodic_[J]) t = numeric::wrap_offset(t, 0.0, double(M_[J]));
        int k = int(std::floor(t));
        if (!periodic_[J]) k = std::clamp(k, 0, M_[J] - 2);
        i0[j] = k; fr[j] = std::clamp(t - k, 0.0, 1.0);
        frac_.push_back(fr[j]);
      }
      for (int corner = 0; corner < (1 << d_); ++corner) {
        double w = 1;
        std::size_t idx = 0;
        for (int j = 0; j < d_; ++j) {
          const int bit = (corner >> j) & 1;
          w *= bit ? fr[j] : 1 - fr[j];
          int k = i0[j] + bit;
          if (periodic_[std::size_t(j)]) k %= M_[std::size_t(j)];
          idx += std::size_t(k) * stride[std::size_t(j)];
        }
        c[idx] += w;
      }
    }
    // autocorrelation A = IFFT |FFT c|^2 (circular over the padded grid; no wrap for |o| <= L)
    fft_all(c, P, stride, false);
    for (auto& v : c) v = std::norm(v);
    fft_all(c, P, stride, true);
    // window of offsets, row-major over (W_0, ..., W_{d-1})
    A_.assign(std::size_t(window), 0.0);
    std::vector<int> o(std::size_t(d_), 0);
    for (std::size_t w = 0; w < A_.size(); ++w) {
      std::size_t rem = w, idx = 0;
      for (int j = d_ - 1; j >= 0; --j) {
        const std::size_t J = std::size_t(j);
        const int wj = int(rem % std::size_t(W_[J]));
        rem /= std::size_t(W_[J]);
        const long off = periodic_[J] ? wj : wj - L_[J];
        idx += std::size_t((off % long(P[J]) + long(P[J])) % long(P[J])) * stride[J];
      }
      A_[w] = c[idx].real();
    }
    return true;
  }

  // sum_t coef_t psi_{r_t}(g).  The i = j terms are exact: binning smears each point's unit mass
  // over its cell corners, so the grid sum carries sum_i prod_j [(w0^2 + w1^2) K_j(0) + 2 w0 w1
  // K_j(delta_j)] instead of n K(0); that part is subtracted and n K(0) added (the self term
  // dominates psi at small g, where its smearing would bias psi by O((delta/g)^2) ~ 1 %).
  double eval(const std::vector<Term>& terms) const {
    std::vector<const Term*> all;
    for (const auto& t : terms) all.push_back(&t);
    double s = contract(A_, 0, all);
    for (const auto& t : terms) {
      std::vector<double> k0(static_cast<std::size_t>(d_)), k1(static_cast<std::size_t>(d_));
      double exact_self = t.coef;
      for (int j = 0; j < d_; ++j) {
        const std::vector<double> tab = table(j, t.r[std::size_t(j)]);
        const std::size_t c0 = periodic_[std::size_t(j)] ? 0 : std::size_t(L_[std::size_t(j)]);
        k0[std::size_t(j)] = tab[c0];
        k1[std::size_t(j)] = tab.size() > 1 ? tab[periodic_[std::size_t(j)] ? 1 : c0 + 1] : 0.0;
        exact_self *= table(j, t.r[std::size_t(j)], false)[c0];
      }
      double binned_self = 0;
      for (std::size_t i = 0; i < frac_.size(); i += std::size_t(d_)) {
        double p = t.coef;
        for (int j = 0; j < d_; ++j) {
          const double f = frac_[i + std::size_t(j)];
          p *= ((1 - f) * (1 - f) + f * f) * k0[std::size_t(j)] + 2 * f * (1 - f) * k1[std::size_t(j)];
        }
        binned_self += p;
      }
      s += n_ * exact_self - binned_self;
    }
    return s / (n_ * n_);
  }

  // rough cost in flops (FFT pair + contraction) for choosing between binned and exact sums
  static double cost(double cells, double window, int orders) { return 12 * cells * std::log2(std::max(cells, 2.0)) + window * orders; }

 private:
  // phi_g^{(r)}(x) = (-1)^r He_r(x/g) phi(x/g) / g^{r+1}, tabulated on the offsets of axis j
  // smeared = true: the kernel of the grid sum, variance g^2 - delta_j^2/3 (see eval)
  std::vector<double> table(int j, int r, bool smeared = true) const {
    const std::size_t J = std::size_t(j);
    std::vector<double> t(std::size_t(W_[J]), 0.0);
    const double gj = smeared && kSmearCorrect ? std::sqrt(g_ * g_ - delta_[J] * delta_[J] / 3) : g_;
    const double sgn = r % 2 ? -1.0 : 1.0, scale = sgn / std::pow(gj, r + 1);
    auto k = [&](double x) { const double u = x / gj; return std::fabs(x / g_) > kCut ? 0.0 : scale * hermite(r, u) * phi(u); };
    for (int w = 0; w < W_[J]; ++w) {
      if (periodic_[J]) {
        const double Lp = M_[J] * delta_[J];
        const int mmax = int(std::ceil(kCut * g_ / Lp)) + 1;
        for (int m = -mmax; m <= mmax; ++m) t[std::size_t(w)] += k(w * delta_[J] + m * Lp);
      } else {
        t[std::size_t(w)] = k((w - L_[J]) * delta_[J]);
      }
    }
    return t;
  }
  double contract(const std::vector<double>& X, int j, const std::vector<const Term*>& terms) const {
    if (j == d_) {
      double c = 0;
      for (const Term* t : terms) c += t->coef;
      return c * X[0];
    }
    const std::size_t Wj = std::size_t(W_[std::size_t(j)]), rest = X.size() / Wj;
    std::map<int, std::vector<const Term*>> groups;
    for (const Term* t : terms) groups[t->r[std::size_t(j)]].push_back(t);
    double s = 0;
    for (const auto& [r, sub] : groups) {
      const std::vector<double> t = table(j, r);
      std::vector<double> Y(rest, 0.0);
      for (std::size_t w = 0; w < Wj; ++w) {
        const double tw = t[w];
        if (tw == 0) continue;
        const double* x = &X[w * rest];
        for (std::size_t q = 0; q < rest; ++q) Y[q] += tw * x[q];
      }
      s += contract(Y, j + 1, sub);
    }
    return s;
  }
  static void fft_all(std::vector<std::complex<double>>& c, const std::vector<std::size_t>& P,
                      const std::vector<std::size_t>& stride, bool inverse) {
    Eigen::FFT<double> fft;
    const std::size_t total = c.size();
    for (std::size_t j = 0; j < P.size(); ++j) {
      const std::size_t n = P[j], s = stride[j], block = n * s;
      std::vector<std::complex<double>> in(n), out(n);
      for (std::size_t outer = 0; outer < total; outer += block)
        for (std::size_t inner = 0; inner < s; ++inner) {
          const std::size_t base = outer + inner;  // one line along axis j
          bool zero = true;
          for (std::size_t k = 0; k < n; ++k) { in[k] = c[base + k * s]; zero &= in[k] == 0.0; }
          if (zero) continue;  // zero padding stays zero
          if (inverse) fft.inv(out.data(), in.data(), Eigen::Index(n));
          else fft.fwd(out.data(), in.data(), Eigen::Index(n));
          for (std::size_t k = 0; k < n; ++k) c[base + k * s] = out[k];
        }
    }
  }

  int d_ = 0;
  double n_ = 0, g_ = 0;
  std::vector<int> M_, L_, W_;
  std::vector<double> delta_, origin_;
  std::vector<bool> periodic_;
  std::vector<double> A_;
  std::vector<double> frac_;  // per point and axis: fractional position in its cell
};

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

// Mirror images across finite ends of bounded axes (for bandwidth selection).
Samples with_mirrors(const Samples& Z, const std::vector<ZAxis>& ax) {
  Samples A = Z;
  for (std::size_t j = 0; j < ax.size(); ++j) {
    if (ax[j].kind != Axis::Kind::bounded) continue;
    const double mn = Z.col(Eigen::Index(j)).minCoeff(), mx = Z.col(Eigen::Index(j)).maxCoeff();
    for (double e : {ax[j].lo, ax[j].hi}) {
      // only ends the data reach (within its range): a far end of Omega reflects nothing and
      // would triple the mirrored sample's spread (oversmoothing)
      if (!std::isfinite(e) || e < mn - (mx - mn) || e > mx + (mx - mn)) continue;
      Samples B = A;
      B.col(Eigen::Index(j)) = 2 * e - B.col(Eigen::Index(j)).array();
      Samples C(A.rows() + B.rows(), A.cols());
      C << A, B;
      A = C;
    }
  }
  return A;
}

// Cost model (measured on the study machine, see ESTIMATORS.md): a pair of the vectorised exact
// sums ~5 ns per functional, the binned path ~8 ns per padded cell and log2(cells) (FFT pair).
constexpr double kNsPair = 5, kNsFftCell = 8;

// The normal-reference start of the two-stage rule: sbar (geometric-mean sd) and g1 for psi6.
void normal_reference(const Samples& Z, double n, double& sbar, double& g1) {
  const int d = int(Z.cols());
  double logs = 0;
  for (int j = 0; j < d; ++j) {
    const Eigen::ArrayXd c = Z.col(j).array() - Z.col(j).mean();
    logs += 0.5 * std::log((c * c).sum() / (double(Z.rows()) - 1));
  }
  sbar = std::exp(logs / d);
  const double c2pi = std::pow(2 * M_PI, -0.5 * d);
  const double psi8 = c2pi * std::pow(std::sqrt(2.0) * sbar, -d - 8) * prod_d2j(d, 4);
  g1 = std::pow(2 * c2pi * prod_d2j(d, 3) / (n * psi8), 1.0 / (d + 8));
}

// binned: set to whether the binned functionals were used.
double sphered_plugin(const Samples& Z0, const std::vector<ZAxis>& ax, KdeOptions::Functionals mode, bool& fallback,
                      bool& binned) {
  const int d = int(Z0.cols());
  const double nfull = double(Z0.rows());
  const double c2pi = std::pow(2 * M_PI, -0.5 * d);
  double sbar = 0, g1 = 0;
  normal_reference(Z0, nfull, sbar, g1);
  // normal-scale rule h = sbar (4 / ((d+2) n))^{1/(d+4)} (Silverman 1986 eq. 4.14): the fallback
  // when an estimated functional has the wrong sign (nearly flat density, e.g. orientations on a
  // circle close to uniform, where psi4 ~ 0 and the plug-in h would diverge)
  const double h_ns = sbar * std::pow(4.0 / ((d + 2) * nfull), 1.0 / (d + 4));
  fallback = false;
  binned = false;
  const double per_g = kBinPerG[std::min(d, 4)];
  // binned on the whole sample when its grid is cheaper than the pair sums (on <= kPilotRows rows)
  BinnedFunctionals bf;
  if (mode != KdeOptions::Functionals::exact) {
    const double m = std::min(nfull, double(kPilotRows));
    const double budget = m * m * kNsPair;  // two functionals of m^2/2 pairs
    double cap = budget / kNsFftCell;
    for (int it = 0; it < 3; ++it) cap = budget / (2 * kNsFftCell * std::log2(std::max(cap, 2.0)));  // 2 grids
    if (mode == KdeOptions::Functionals::binned) cap = double(1u << 24);
    binned = bf.build(Z0, ax, g1, per_g, std::min(cap, double(1u << 24)));
    if (!binned && mode == KdeOptions::Functionals::binned) throw EntropyError("KDE: binned functionals' grid too large");
  }
  if (binned) {
    const double psi6 = bf.eval(laplacian_terms(d, 3));
    if (!(psi6 < 0)) { fallback = true; return h_ns; }
    const double g2 = std::pow(-2 * c2pi * prod_d2j(d, 2) / (nfull * psi6), 1.0 / (d + 6));
    if (!bf.build(Z0, ax, g2, per_g, double(1u << 24))) {
      binned = false;  // g2 << g1 (very peaked density): exact pairs below
    } else {
      const double psi4 = bf.eval(laplacian_terms(d, 2));
      if (!(psi4 > 0)) { fallback = true; return h_ns; }
      return std::pow(d * std::pow(4 * M_PI, -0.5 * d) / (nfull * psi4), 1.0 / (d + 4));
    }
  }
  Samples Z = Z0;
  if (std::size_t(Z.rows()) > kPilotRows) {  // seeded subsample for the O(n^2) functionals
    Rng rng(0x5eed);
    std::vector<Eigen::Index> idx(std::size_t(Z.rows()));
    std::iota(idx.begin(), idx.end(), 0);
    for (std::size_t i = 0; i < kPilotRows; ++i) std::swap(idx[i], idx[i + rng.below(idx.size() - i)]);
    Samples S(Eigen::Index(kPilotRows), Z.cols());
    for (std::size_t i = 0; i < kPilotRows; ++i) S.row(Eigen::Index(i)) = Z.row(idx[i]);
    Z = S;
  }
  const double n = double(Z.rows());
  normal_reference(Z, n, sbar, g1);
  double psi6 = psi_hat(Z, ax, 3, g1);
  if (!(psi6 < 0)) { fallback = true; return h_ns; }
  const double g2 = std::pow(-2 * c2pi * prod_d2j(d, 2) / (n * psi6), 1.0 / (d + 6));
  const double psi4 = psi_hat(Z, ax, 2, g2);
  if (!(psi4 > 0)) { fallback = true; return h_ns; }
  // h from the full-sample n (the functionals estimate properties of f, not of the subsample)
  return std::pow(d * std::pow(4 * M_PI, -0.5 * d) / (nfull * psi4), 1.0 / (d + 4));
}

// ---------------------------------------------- unconstrained plug-in bandwidth matrix (ks::Hpi)
// Duong & Hazelton (2003), Chacon & Duong (2010), as ks::Hpi(x, nstage = 2, pre = "sphere"):
// on the sphered sample x* = (x - m) S^{-1/2} (symmetric root) minimise the AMISE
//   PI(H) = (4 pi)^{-d/2} n^{-1} |H|^{-1/2} + 1/4 sum_{ijkl} psi_{ijkl} H_ij H_kl
// over all positive definite H, psi_{ijkl} = psi_r (r = e_i + e_j + e_k + e_l) estimated with the
// pilot G = g4^2 I; back-transform H = S^{1/2} H* S^{1/2}.  Pilot g4 (two stages):
//   d = 2, SAMSE (ks' default): g6 from the normal reference, all sixth-order psi_r at g6, then
//     g4 from those; g = (gamma n)^{-1/(m+d+2)}, gamma = (-B2 + sqrt(B2^2 + 4 B1 B3)) / (2 B1),
//     B1 = (2m + 2d) sum K^2, B2 = (m + d - 2) sum K psi, B3 = sum psi^2, over the even multi-
//     indices r of order m, K = D^r phi_I(0), psi = sum_j psi_{r + 2 e_j} (Chacon & Duong 2010 s.3).
//     (ks 1.14's gsamse reads the second-stage psi_{r+2e_j} from the d^6-vector by the row of r
//     in the unique-index table, i.e. for d = 2 psi_{5,1} for psi_{4,2}, psi_{4,2} for psi_{0,6};
//     here the indices are the ones of the formula.  Effect measured in ESTIMATORS.md.)
//   d >= 3, "dscalar" (ks' default): scalar g6 from the normal reference (gdscalar's B1, B2, B3),
//     eta6 = psi_{Delta^3}(g6), g4 = (2 A1 / ((-A2 + sqrt(A2^2 + 4 A1 A3)) n))^{1/(d+6)},
//     A1 = (2d + 8) phi(0)^2 3 nu_2, A2 = (d + 2) phi(0) 3 eta6, A3 = eta6^2.
// Functionals binned or exact (cost model as for the sphered selector).  Minimisation: Nelder-Mead
// on the log-Cholesky parameters of H from the normal-scale Hns (deterministic).

// all multi-indices r in N^d with |r| = k, lexicographic (r_0 largest first)
std::vector<std::vector<int>> multi_indices(int d, int k) {
  std::vector<std::vector<int>> out;
  std::vector<int> r(std::size_t(d), 0);
  std::function<void(int, int)> rec = [&](int j, int left) {
    if (j == d - 1) { r[std::size_t(j)] = left; out.push_back(r); return; }
    for (int v = left; v >= 0; --v) { r[std::size_t(j)] = v; rec(j + 1, left - v); }
  };
  rec(0, k);
  return out;
}

// D^r phi_{s^2 I}(0) (product over axes of the 1-D values; 0 for any odd r_j)
double dphi_iso0(const std::vector<int>& r, double s) {
  double v = 1;
  for (int rj : r) {
    if (rj % 2) return 0;
    double of = 1;
    for (int k = rj - 1; k > 1; k -= 2) of *= k;
    v *= ((rj / 2) % 2 ? -1.0 : 1.0) * of / (std::pow(s, rj + 1) * std::sqrt(2 * M_PI));
  }
  return v;
}

// psi_r(g) for several r at once by exact pair sums (i = j included), open axes.
std::vector<double> psi_exact_multi(const Samples& Z, const std::vector<std::vector<int>>& rs, double g) {
  const int d = int(Z.cols());
  const std::size_t n = std::size_t(Z.rows()), R = rs.size();
  int rmax = 0;
  for (const auto& r : rs)
    for (int v : r) rmax = std::max(rmax, v);
  const std::size_t no = std::size_t(rmax) + 1;
  const std::vector<std::vector<double>> col = scaled_columns(Z, d, n, g);
  std::vector<double> sq(n), e(n), he(std::size_t(d) * no * n), acc(R, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t m = n - i - 1;
    std::fill(sq.begin(), sq.begin() + std::ptrdiff_t(m), 0.0);
    for (int c = 0; c < d; ++c) {
      const double* zc = col[std::size_t(c)].data() + i + 1;
      const double zi = col[std::size_t(c)][i];
      double* h0 = &he[(std::size_t(c) * no) * n];
      for (std::size_t j = 0; j < m; ++j) { const double u = zc[j] - zi; sq[j] += u * u; h0[j] = 1; if (no > 1) h0[n + j] = u; }
      for (std::size_t o = 2; o < no; ++o) {  // He_o = u He_{o-1} - (o-1) He_{o-2}
        double* ho = h0 + o * n;
        const double* h1 = ho - n;
        const double* h2 = ho - 2 * n;
        const double* uu = h0 + n;
        for (std::size_t j = 0; j < m; ++j) ho[j] = uu[j] * h1[j] - double(o - 1) * h2[j];
      }
    }
    kernel_weights(sq.data(), e.data(), m, 200.0, 0.5);
    for (std::size_t t = 0; t < R; ++t) {
      std::vector<const double*> f(static_cast<std::size_t>(d));
      for (int c = 0; c < d; ++c) f[std::size_t(c)] = &he[(std::size_t(c) * no + std::size_t(rs[t][std::size_t(c)])) * n];
      double lanes[4] = {0, 0, 0, 0};
      for (std::size_t j = 0; j < m; ++j) {
        double p = e[j];
        for (int c = 0; c < d; ++c) p *= f[std::size_t(c)][j];
        lanes[j % 4] += p;
      }
      acc[t] += (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    }
  }
  std::vector<double> out(R);
  for (std::size_t t = 0; t < R; ++t) {
    int order = 0;
    for (int v : rs[t]) order += v;
    // D^r phi_g(x) = (-1)^|r| g^{-d-|r|} (2pi)^{-d/2} prod_j He_{r_j}(u_j) e^{-|u|^2/2}; |r| even
    const double self = dphi_iso0(rs[t], 1.0);  // the i = j term, in units of g^{-d-|r|}
    out[t] = (2 * acc[t] * std::pow(2 * M_PI, -0.5 * d) + double(n) * self) * std::pow(g, -d - order) /
             (double(n) * double(n));
  }
  return out;
}

// nu_r(I_d) of ks: r! 2^r nu_r with nu_0 = 1, nu_p = sum_{q=1..p} tr(A^q) nu_{p-q} / (2p), tr = d
double nu_identity(int r, int d) {
  std::vector<double> nu{1.0};
  for (int p = 1; p <= r; ++p) {
    double a = 0;
    for (int q = 1; q <= p; ++q) a += d * nu[std::size_t(p - q)];
    nu.push_back(a / (2 * p));
  }
  return std::tgamma(r + 1.0) * std::pow(2.0, r) * nu[std::size_t(r)];
}

struct HpiResult {
  Eigen::MatrixXd H;  // data units
  bool ok = false, binned = false;
  std::string why;
};

HpiResult hpi_unconstrained(const Samples& X, KdeOptions::Functionals mode) {
  HpiResult res;
  const int d = int(X.cols());
  const Eigen::VectorXd mean = X.colwise().mean().transpose();
  const Samples C = X.rowwise() - mean.transpose();
  const Eigen::MatrixXd S = (C.transpose() * C) / double(X.rows() - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::MatrixXd S12 = es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  const Eigen::MatrixXd Sm12 = es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  Samples Zf = C * Sm12;  // sphered (S12 symmetric)
  const double n = double(Zf.rows());
  // functionals: binned on the whole sample when the grid is cheaper, else exact pairs on a
  // seeded subsample of at most kPilotRows rows (as the sphered selector)
  Samples Zs = Zf;
  if (std::size_t(Zs.rows()) > kPilotRows) {
    Rng rng(0x5eed);
    std::vector<Eigen::Index> idx(std::size_t(Zf.rows()));
    std::iota(idx.begin(), idx.end(), 0);
    for (std::size_t i = 0; i < kPilotRows; ++i) std::swap(idx[i], idx[i + rng.below(idx.size() - i)]);
    Zs.resize(Eigen::Index(kPilotRows), d);
    for (std::size_t i = 0; i < kPilotRows; ++i) Zs.row(Eigen::Index(i)) = Zf.row(idx[i]);
  }
  const std::vector<ZAxis> ax(static_cast<std::size_t>(d));
  const double per_g = kBinPerG[std::min(d, 4)];
  // binned or exact for the whole selection, decided at the normal-reference pilot of psi_4
  // g = (4 / ((d + 4) n))^{1/(d+6)} (the smallest pilot, the largest grid)
  if (mode == KdeOptions::Functionals::binned) res.binned = true;
  else if (mode == KdeOptions::Functionals::automatic) {
    const double m2 = double(Zs.rows()) * double(Zs.rows());
    const double budget = 0.5 * m2 * kNsPair * (1 + 0.5 * double(multi_indices(d, 4).size()));  // pairs x terms
    double cap = budget / kNsFftCell;
    for (int it = 0; it < 3; ++it) cap = budget / (2 * kNsFftCell * std::log2(std::max(cap, 2.0)));  // 2 grids
    BinnedFunctionals probe;
    res.binned = probe.build(Zf, ax, std::pow(4 / ((d + 4) * n), 1.0 / (d + 6)), per_g, std::min(cap, double(1u << 24)));
  }
  auto functionals = [&](const std::vector<std::vector<int>>& rs, double g) {
    if (!res.binned) return psi_exact_multi(Zs, rs, g);
    BinnedFunctionals bf;
    if (!bf.build(Zf, ax, g, per_g, double(1u << 24))) throw EntropyError("KDE: binned functionals' grid too large");
    std::vector<double> v;
    for (const auto& r : rs) v.push_back(bf.eval({Term{r, 1.0}}));
    return v;
  };
  const double nf = res.binned ? n : double(Zs.rows());  // n of the functionals' sample
  auto is_even = [](const std::vector<int>& r) { return std::all_of(r.begin(), r.end(), [](int v) { return v % 2 == 0; }); };
  auto plus2 = [](std::vector<int> r, int j) { r[std::size_t(j)] += 2; return r; };
  auto samse = [&](const std::vector<std::vector<int>>& even, const std::vector<double>& psi, int m) {
    double A1 = 0, A2 = 0, A3 = 0;
    for (std::size_t t = 0; t < even.size(); ++t) {
      const double K = dphi_iso0(even[t], 1.0);
      A1 += K * K; A2 += K * psi[t]; A3 += psi[t] * psi[t];
    }
    const double B1 = (2.0 * m + 2.0 * d) * A1, B2 = (m + d - 2.0) * A2, B3 = A3;
    const double gamma = (-B2 + std::sqrt(B2 * B2 + 4 * B1 * B3)) / (2 * B1);
    return std::pow(gamma * nf, -1.0 / (m + d + 2));
  };
  double g4 = 0;
  if (d == 2) {
    std::vector<std::vector<int>> even6, even4;
    for (const auto& r : multi_indices(d, 6)) if (is_even(r)) even6.push_back(r);
    for (const auto& r : multi_indices(d, 4)) if (is_even(r)) even4.push_back(r);
    std::vector<double> psi_nr;
    for (const auto& r : even6) {
      double s = 0;
      for (int j = 0; j < d; ++j) s += dphi_iso0(plus2(r, j), std::sqrt(2.0));  // psi_8 of N(0, I)
      psi_nr.push_back(s);
    }
    const double g6 = samse(even6, psi_nr, 6);
    const std::vector<std::vector<int>> all6 = multi_indices(d, 6);
    const std::vector<double> psi6 = functionals(all6, g6);
    std::vector<double> psi;
    for (const auto& r : even4) {
      double s = 0;
      for (int j = 0; j < d; ++j) {
        const auto it = std::find(all6.begin(), all6.end(), plus2(r, j));
        s += psi6[std::size_t(it - all6.begin())];
      }
      psi.push_back(s);
    }
    g4 = samse(even4, psi, 4);
  } else {
    // gdscalar(nstage = 2, r = 0) with S = I: B3 = sum over ordered 6-tuples of (sum_k psi8_{..kk})^2
    double B3 = 0;
    for (const auto& a : multi_indices(d, 6)) {
      double tr = 0;
      for (int k = 0; k < d; ++k) tr += dphi_iso0(plus2(a, k), std::sqrt(2.0));
      double mult = std::tgamma(7.0);
      for (int v : a) mult /= std::tgamma(v + 1.0);
      B3 += mult * tr * tr;
    }
    const double of6 = 15, of4 = 3, c2pi = std::pow(2 * M_PI, -double(d));
    const double B1 = 2 * c2pi * of6 * prod_d2j(d, 4);
    const double B2 = -(d + 4.0) * std::pow(2.0, -0.5 * d + 2) * c2pi * of6 * nu_identity(4, d);
    const double g6 = std::pow(2 * B1 / (-B2 + std::sqrt(B2 * B2 + 4 * B1 * B3)), 1.0 / (d + 8)) * std::pow(nf, -1.0 / (d + 8));
    double eta6 = 0;
    {
      const std::vector<Term> lap = laplacian_terms(d, 3);
      std::vector<std::vector<int>> rs;
      for (const auto& t : lap) rs.push_back(t.r);
      const std::vector<double> v = functionals(rs, g6);
      for (std::size_t t = 0; t < lap.size(); ++t) eta6 += lap[t].coef * v[t];
    }
    const double L0 = std::pow(2 * M_PI, -0.5 * d);
    const double A1 = (2.0 * d + 8) * L0 * L0 * of4 * nu_identity(2, d);
    const double A2 = (d + 2.0) * L0 * of4 * eta6, A3 = eta6 * eta6;
    g4 = std::pow(2 * A1 / ((-A2 + std::sqrt(A2 * A2 + 4 * A1 * A3)) * nf), 1.0 / (d + 6));
  }
  if (!(g4 > 0) || !std::isfinite(g4)) { res.why = "pilot bandwidth undefined"; return res; }
  const std::vector<std::vector<int>> all4 = multi_indices(d, 4);
  const std::vector<double> psi4 = functionals(all4, g4);
  // Psi(H) = sum_{ijkl} psi_{e_i+e_j+e_k+e_l} H_ij H_kl  =  sum_r psi_r sum over (ij, kl) with that r
  std::vector<double> psi_ijkl;  // psi_{e_i + e_j + e_k + e_l}, row-major over (i, j, k, l)
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j)
      for (int k = 0; k < d; ++k)
        for (int l = 0; l < d; ++l) {
          std::vector<int> r(static_cast<std::size_t>(d), 0);
          ++r[std::size_t(i)]; ++r[std::size_t(j)]; ++r[std::size_t(k)]; ++r[std::size_t(l)];
          psi_ijkl.push_back(psi4[std::size_t(std::find(all4.begin(), all4.end(), r) - all4.begin())]);
        }
  auto quad = [&](const Eigen::MatrixXd& H) {
    double s = 0;
    std::size_t q = 0;
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j)
        for (int k = 0; k < d; ++k)
          for (int l = 0; l < d; ++l) s += psi_ijkl[q++] * H(i, j) * H(k, l);
    return s;
  };
  const double cvar = std::pow(4 * M_PI, -0.5 * d) / n;
  const int np = d * (d + 1) / 2;
  auto unpack = [&](const Eigen::VectorXd& t) {
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(d, d);
    int q = 0;
    for (int i = 0; i < d; ++i)
      for (int j = 0; j <= i; ++j) L(i, j) = i == j ? std::exp(t(q++)) : t(q++);
    return Eigen::MatrixXd(L * L.transpose());
  };
  auto PI = [&](const Eigen::VectorXd& t) {
    const Eigen::MatrixXd H = unpack(t);
    return cvar / std::sqrt(H.determinant()) + 0.25 * quad(H);
  };
  // start: normal scale Hns = (4 / (n (d + 2)))^{2/(d+4)} I (ks), log-Cholesky parameters
  Eigen::VectorXd t0 = Eigen::VectorXd::Zero(np);
  {
    const double hns = std::pow(4 / (n * (d + 2)), 1.0 / (d + 4));
    int q = 0;
    for (int i = 0; i < d; ++i)
      for (int j = 0; j <= i; ++j) t0(q++) = i == j ? std::log(hns) : 0.0;
  }
  // Nelder-Mead (standard coefficients 1, 2, 0.5, 0.5), restarted twice from the best vertex
  Eigen::VectorXd best = t0;
  double fbest = PI(t0);
  for (int restart = 0; restart < 3; ++restart) {
    std::vector<Eigen::VectorXd> v(static_cast<std::size_t>(np + 1), best);
    std::vector<double> fv(static_cast<std::size_t>(np + 1));
    for (int k = 0; k < np; ++k) v[std::size_t(k) + 1](k) += 0.2;
    for (std::size_t k = 0; k < v.size(); ++k) fv[k] = PI(v[k]);
    for (int it = 0; it < 4000; ++it) {
      std::vector<std::size_t> o(v.size());
      std::iota(o.begin(), o.end(), 0);
      std::sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return fv[a] < fv[b]; });
      std::vector<Eigen::VectorXd> v2;
      std::vector<double> f2;
      for (std::size_t k : o) { v2.push_back(v[k]); f2.push_back(fv[k]); }
      v = v2; fv = f2;
      if (std::fabs(fv.back() - fv.front()) <= 1e-13 * std::fabs(fv.front()) &&
          (v.back() - v.front()).cwiseAbs().maxCoeff() < 1e-9) break;
      Eigen::VectorXd c = Eigen::VectorXd::Zero(np);
      for (int k = 0; k < np; ++k) c += v[std::size_t(k)];
      c /= np;
      const Eigen::VectorXd xr = c + (c - v.back());
      const double fr = PI(xr);
      if (fr < fv.front()) {
        const Eigen::VectorXd xe = c + 2 * (c - v.back());
        const double fe = PI(xe);
        if (fe < fr) { v.back() = xe; fv.back() = fe; } else { v.back() = xr; fv.back() = fr; }
      } else if (fr < fv[std::size_t(np) - 1]) {
        v.back() = xr; fv.back() = fr;
      } else {
        const bool outside = fr < fv.back();
        const Eigen::VectorXd xc = outside ? Eigen::VectorXd(c + 0.5 * (xr - c)) : Eigen::VectorXd(c + 0.5 * (v.back() - c));
        const double fc = PI(xc);
        if (fc < (outside ? fr : fv.back())) { v.back() = xc; fv.back() = fc; }
        else
          for (std::size_t k = 1; k < v.size(); ++k) { v[k] = v[0] + 0.5 * (v[k] - v[0]); fv[k] = PI(v[k]); }
      }
      if (!std::isfinite(fv.front())) break;
    }
    const std::size_t ib = std::size_t(std::min_element(fv.begin(), fv.end()) - fv.begin());
    if (fv[ib] < fbest) { fbest = fv[ib]; best = v[ib]; }
  }
  const Eigen::MatrixXd Hs = unpack(best);
  // the AMISE has a minimum only if Psi(H) > 0; a run-away H (estimated psi_4 indefinite) fails
  const double hns2 = std::pow(4 / (n * (d + 2)), 2.0 / (d + 4));
  if (!std::isfinite(fbest) || !(quad(Hs) > 0) || !(Hs.determinant() > 0) || Hs.maxCoeff() > 1e3 * hns2) {
    res.why = "AMISE without a minimum (estimated psi_4 not positive)";
    return res;
  }
  res.H = S12 * Hs * S12;
  res.ok = true;
  return res;
}

// ---------------------------------------------------------------- evaluation
struct Grid {
  int d = 0;
  std::vector<int> M;
  std::vector<double> origin, delta;
  std::vector<bool> refl_lo, refl_hi, periodic;
  std::vector<std::size_t> stride;
  std::size_t cells = 0;
};

// Build the grid over src and query points; false if it would be too large.
bool make_grid(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h, double per_h, Grid& g) {
  g = Grid{};
  g.d = int(S.cols());
  double cells = 1;
  for (int j = 0; j < g.d; ++j) {
    const ZAxis& a = ax[std::size_t(j)];
    const double target = h / per_h;
    if (a.kind == Axis::Kind::periodic) {
      const int M = std::max(4, int(std::ceil(a.period() / target)));
      g.M.push_back(M); g.origin.push_back(a.lo); g.delta.push_back(a.period() / M);
      g.refl_lo.push_back(false); g.refl_hi.push_back(false); g.periodic.push_back(true);
    } else {
      double lo = std::min(S.col(j).minCoeff(), Q.col(j).minCoeff());
      double hi = std::max(S.col(j).maxCoeff(), Q.col(j).maxCoeff());
      bool rl = false, rh = false;
      if (a.kind == Axis::Kind::bounded && std::isfinite(a.lo) && lo - a.lo < kCut * h) { lo = a.lo; rl = true; }
      if (a.kind == Axis::Kind::bounded && std::isfinite(a.hi) && a.hi - hi < kCut * h) { hi = a.hi; rh = true; }
      const int M = std::max(2, int(std::ceil((hi - lo) / target)) + 1);
      g.M.push_back(M); g.origin.push_back(lo); g.delta.push_back((hi - lo) / (M - 1));
      g.refl_lo.push_back(rl); g.refl_hi.push_back(rh); g.periodic.push_back(false);
    }
    cells *= g.M.back();
  }
  // binned evaluation costs ~cells * d * (2K+1): worth it only when the grid is not much larger
  // than the sample (small heavy-tailed joints would otherwise convolve millions of empty cells)
  const double cap = std::min(double(kMaxCells), std::max(32768.0, 64.0 * double(S.rows() + Q.rows())));
  if (cells > cap) return false;
  g.cells = std::size_t(cells);
  g.stride.assign(std::size_t(g.d), 1);
  for (int j = g.d - 2; j >= 0; --j) g.stride[std::size_t(j)] = g.stride[std::size_t(j) + 1] * std::size_t(g.M[std::size_t(j) + 1]);
  return true;
}

// Corner indices/weights of the multilinear stencil of a point.
template <class F>
void stencil(const Grid& g, const double* row, Eigen::Index rstride, F&& f) {
  int i0[8]; double fr[8];
  for (int j = 0; j < g.d; ++j) {
    double v = row[j * rstride];
    if (g.periodic[std::size_t(j)]) {
      const double L = g.delta[std::size_t(j)] * g.M[std::size_t(j)];
      v = numeric::wrap(v, g.origin[std::size_t(j)], L);
    }
    double t = (v - g.origin[std::size_t(j)]) / g.delta[std::size_t(j)];
    int i = int(std::floor(t));
    if (!g.periodic[std::size_t(j)]) {
      i = std::clamp(i, 0, g.M[std::size_t(j)] - 2);
      t = std::clamp(t, 0.0, double(g.M[std::size_t(j)] - 1));
    }
    i0[j] = i; fr[j] = t - i;
  }
  const int corners = 1 << g.d;
  for (int c = 0; c < corners; ++c) {
    double w = 1;
    std::size_t idx = 0;
    for (int j = 0; j < g.d; ++j) {
      const int bit = (c >> j) & 1;
      w *= bit ? fr[j] : 1 - fr[j];
      int k = i0[j] + bit;
      if (g.periodic[std::size_t(j)]) k = ((k % g.M[std::size_t(j)]) + g.M[std::size_t(j)]) % g.M[std::size_t(j)];
      idx += std::size_t(k) * g.stride[std::size_t(j)];
    }
    f(idx, w);
  }
}

// The 1-D grid kernel w(o) = phi(o delta / h_k) / h_k, |o| <= K = ceil(7 h / delta).  Linear binning
// of the sources and linear interpolation at the queries each smear a point by a variance
// t(1-t) delta^2 (t its position in the cell, mean delta^2/6), so the binned estimate is on
// average a KDE of bandwidth sqrt(h_k^2 + delta^2/3): h_k^2 = h^2 - delta^2/3 removes that
// O(delta^2/h^2) bias (the same correction as the binned functionals; tested against the exact sums).
std::vector<double> grid_kernel(double dl, double h) {
  const int K = int(std::ceil(kCut * h / dl));
  const double hk = kSmearCorrect ? std::sqrt(h * h - dl * dl / 3) : h;
  std::vector<double> w(std::size_t(K) + 1);
  for (int o = 0; o <= K; ++o) w[std::size_t(o)] = phi(o * dl / hk) / hk;
  return w;
}

void convolve_axis(const Grid& g, int j, double h, std::vector<double>& data) {
  const int M = g.M[std::size_t(j)];
  const double dl = g.delta[std::size_t(j)];
  const std::vector<double> w = grid_kernel(dl, h);
  const int K = int(w.size()) - 1;
  const std::size_t st = g.stride[std::size_t(j)];
  std::vector<double> in(static_cast<std::size_t>(M)), out(static_cast<std::size_t>(M));
  const bool per = g.periodic[std::size_t(j)], rl = g.refl_lo[std::size_t(j)], rh = g.refl_hi[std::size_t(j)];
  // iterate over all lines along axis j; scatter each non-zero input cell (the grids are sparse)
  const std::size_t outer = g.cells / (st * std::size_t(M));
  for (std::size_t a = 0; a < outer; ++a)
    for (std::size_t b = 0; b < st; ++b) {
      const std::size_t base = a * st * std::size_t(M) + b;
      bool any = false;
      for (int k = 0; k < M; ++k) { in[std::size_t(k)] = data[base + std::size_t(k) * st]; any |= in[std::size_t(k)] != 0; }
      if (!any) continue;
      std::fill(out.begin(), out.end(), 0.0);
      for (int l = 0; l < M; ++l) {
        const double v = in[std::size_t(l)];
        if (v == 0) continue;
        if (per) {
          for (int o = -K; o <= K; ++o) out[std::size_t((((l + o) % M) + M) % M)] += w[std::size_t(std::abs(o))] * v;
          continue;
        }
        for (int k = std::max(0, l - K); k <= std::min(M - 1, l + K); ++k) out[std::size_t(k)] += w[std::size_t(std::abs(k - l))] * v;
        if (rl) for (int k = 0; k <= K - l && k < M; ++k) out[std::size_t(k)] += w[std::size_t(k + l)] * v;  // image at -x_l
        if (rh)
          for (int k = std::max(0, 2 * (M - 1) - l - K); k < M; ++k) out[std::size_t(k)] += w[std::size_t(2 * (M - 1) - l - k)] * v;
      }
      for (int k = 0; k < M; ++k) data[base + std::size_t(k) * st] = out[std::size_t(k)];
    }
}

// Grid spacing h/8, else h/5, else h/3 (per whitened axis) within the cell cap of make_grid.
bool choose_grid(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h, Grid& g) {
  for (double per_h : kEvalPerH)
    if (make_grid(S, Q, ax, h, per_h, g)) return true;
  return false;
}

// f at the query rows from the src rows (normalised by n_src), binned on the grid g (returned
// for the self terms).  Empty if the grid would be too big.
std::vector<double> binned_density(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h, Grid& g) {
  if (!choose_grid(S, Q, ax, h, g)) return {};
  std::vector<double> data(g.cells, 0.0);
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    stencil(g, &S(i, 0), S.outerStride(), [&](std::size_t idx, double w) { data[idx] += w; });
  for (int j = 0; j < g.d; ++j) convolve_axis(g, j, h, data);
  std::vector<double> f(std::size_t(Q.rows()), 0.0);
  const double inv_n = 1.0 / double(S.rows());
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    double v = 0;
    stencil(g, &Q(i, 0), Q.outerStride(), [&](std::size_t idx, double w) { v += w * data[idx]; });
    f[std::size_t(i)] = v * inv_n;
  }
  return f;
}

// Heavy-tail guard: at an isolated point (no neighbour within 4h, Gaussian LOO density below the
// 1-NN density by more than e^10) the 1-NN (Kozachenko-Leonenko) term replaces ln fhat:
// ln f1 = psi(1) - psi(n) - ln c_d - d ln eps, eps^2 = nn2 the squared distance to the nearest other point.
double guard_isolated(double log_fk, double nn2, double h, int d, Eigen::Index n, std::size_t& isolated) {
  if (!(nn2 > 0)) return log_fk;
  const double log_f1 = digamma(1) - digamma(double(n)) - log_unit_ball_volume(d) - 0.5 * d * std::log(nn2);
  if (nn2 < 16 * h * h || log_fk >= log_f1 - 10) return log_fk;
  ++isolated;
  return log_f1;
}

// Kernel sum over m squared distances (weights within the 7h cutoff R2 into w, summed in four
// fixed lanes: vectorises, same order every call) and the smallest of them.
void kernel_sum_nearest(const double* d2, double* w, std::size_t m, double R2, double inv2h2, double& sum, double& near2) {
  kernel_weights(d2, w, m, R2, inv2h2);
  double sl[4] = {0, 0, 0, 0}, nl[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  std::size_t r = 0;
  for (; r + 4 <= m; r += 4)
    for (int l = 0; l < 4; ++l) { sl[l] += w[r + std::size_t(l)]; nl[l] = std::min(nl[l], d2[r + std::size_t(l)]); }
  for (; r < m; ++r) { sl[0] += w[r]; nl[0] = std::min(nl[0], d2[r]); }
  sum = (sl[0] + sl[1]) + (sl[2] + sl[3]);
  near2 = std::min(std::min(nl[0], nl[1]), std::min(nl[2], nl[3]));
}

// ln of the Gaussian kernel normalisation (2 pi)^{-d/2} h^{-d}
double kernel_lognorm(int d, double h) { return -0.5 * d * std::log(2 * M_PI) - d * std::log(h); }

// Exact kernel sums with images (reflections, periodic shifts): sorted slab scans, a kd-tree for
// the 1-NN guard.
class ExactDensity {
 public:
  ExactDensity(const Samples& S, const std::vector<ZAxis>& ax, double h) : h_(h), d_(int(S.cols())), n_(S.rows()) {
    // images of each row (periodic copies, reflections at bounded ends within reach), row-major in
    // one flat array, in the order of the axis-by-axis product (flat: no allocation per row)
    const std::size_t D = std::size_t(d_);
    std::vector<double> pts, imgs, next;
    std::vector<Eigen::Index> src;
    const double reach = kCut * h;
    double vals[64];
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
      imgs.assign(D, 0.0);
      for (int j = 0; j < d_; ++j) imgs[std::size_t(j)] = S(i, j);
      for (int j = 0; j < d_; ++j) {
        const ZAxis& a = ax[std::size_t(j)];
        int nv = 0;
        const double v = S(i, j);
        if (a.kind == Axis::Kind::periodic) {
          const double L = a.period();
          const double w = numeric::wrap(v, a.lo, L);
          const int mmax = int(std::ceil(reach / L)) + 1;
          for (int m = -mmax; m <= mmax; ++m) {
            const double x = w + m * L;
            if (x > a.lo - reach && x < a.hi + reach) {
              if (nv == 64) throw EntropyError("KDE: bandwidth spans more than 64 periods");
              vals[nv++] = x;
            }
          }
        } else {
          vals[nv++] = v;
          if (a.kind == Axis::Kind::bounded && std::isfinite(a.lo) && v - a.lo < reach) vals[nv++] = 2 * a.lo - v;
          if (a.kind == Axis::Kind::bounded && std::isfinite(a.hi) && a.hi - v < reach) vals[nv++] = 2 * a.hi - v;
        }
        next.clear();
        for (std::size_t p0 = 0; p0 < imgs.size(); p0 += D)
          for (int t = 0; t < nv; ++t) {
            next.insert(next.end(), imgs.begin() + std::ptrdiff_t(p0), imgs.begin() + std::ptrdiff_t(p0 + D));
            next[next.size() - D + std::size_t(j)] = vals[t];
          }
        imgs.swap(next);
      }
      pts.insert(pts.end(), imgs.begin(), imgs.end());
      for (std::size_t p0 = 0; p0 < imgs.size(); p0 += D) src.push_back(i);
    }
    // images sorted by their first coordinate: a query scans the slab |x_0 - q_0| <= 7h (at the
    // study's bandwidths the 7h ball holds a large share of the sample, where a sorted scan is
    // several times cheaper than a kd-tree radius search); the kd-tree is built only for the
    // 1-NN guard of isolated points
    const std::size_t np = src.size();
    // (key, index) pairs: the index breaks ties, so this is the stable order, without indirection
    std::vector<std::pair<double, std::size_t>> key(np);
    for (std::size_t r = 0; r < np; ++r) key[r] = {pts[r * D], r};
    std::sort(key.begin(), key.end());
    std::vector<std::size_t> order(np);
    for (std::size_t r = 0; r < np; ++r) order[r] = key[r].second;
    xs_.assign(D, std::vector<double>(np));
    owner_.resize(np);
    img_start_.assign(std::size_t(n_) + 1, 0);
    for (std::size_t r = 0; r < np; ++r) {
      for (std::size_t j = 0; j < D; ++j) xs_[j][r] = pts[order[r] * D + j];
      owner_[r] = src[order[r]];
      ++img_start_[std::size_t(owner_[r]) + 1];
    }
    // CSR of each source row's image positions (increasing r, as before)
    for (std::size_t i = 0; i < std::size_t(n_); ++i) img_start_[i + 1] += img_start_[i];
    img_pos_.resize(np);
    std::vector<std::size_t> fill(img_start_.begin(), img_start_.end() - 1);
    for (std::size_t r = 0; r < np; ++r) img_pos_[fill[std::size_t(owner_[r])]++] = r;
    lognorm_ = kernel_lognorm(d_, h);
  }
  // ln fhat(q), leaving out all images of source row `self` (-1: none).
  double log_density(const double* q, Eigen::Index self) const {
    const double R = kCut * h_, R2 = R * R, inv2h2 = 0.5 / (h_ * h_);
    const std::vector<double>& x0 = xs_[0];
    const std::size_t lo = std::size_t(std::lower_bound(x0.begin(), x0.end(), q[0] - R) - x0.begin());
    const std::size_t hi = std::size_t(std::upper_bound(x0.begin(), x0.end(), q[0] + R) - x0.begin());
    // pass 1: squared distances of the slab (structure of arrays: vectorises)
    std::vector<double>& d2 = buf_;
    d2.assign(hi - lo, 0.0);
    for (int j = 0; j < d_; ++j) {
      const double* xj = xs_[std::size_t(j)].data() + lo;
      const double qj = q[j];
      for (std::size_t r = 0; r < hi - lo; ++r) { const double t = xj[r] - qj; d2[r] += t * t; }
    }
    if (self >= 0)
      for (std::size_t t = img_start_[std::size_t(self)]; t < img_start_[std::size_t(self) + 1]; ++t) {
        const std::size_t r = img_pos_[t];
        if (r >= lo && r < hi) d2[r - lo] = INFINITY;  // leave-one-out: all images of the point itself
      }
    // pass 2: masked kernel weights and their sum
    const std::size_t m = hi - lo;
    std::vector<double>& w = wbuf_;
    w.resize(m);
    double s, near2;
    kernel_sum_nearest(d2.data(), w.data(), m, R2, inv2h2, s, near2);
    const double nn = double(self >= 0 ? n_ - 1 : n_);
    const double log_fk = s > 0 ? lognorm_ + std::log(s) - std::log(nn) : -INFINITY;
    if (near2 < 16 * h_ * h_) return log_fk;  // a neighbour within 4h: not isolated (the test below)
    // nearest non-self image: its 1-NN density (Kozachenko-Leonenko term) guards isolated points,
    // whose Gaussian LOO density underflows (heavy tails): ln f1 = psi(1) - psi(n) - ln c_d - d ln eps
    if (!tree_) {
      Samples A(Eigen::Index(owner_.size()), d_);
      for (std::size_t t = 0; t < owner_.size(); ++t)
        for (int j = 0; j < d_; ++j) A(Eigen::Index(t), j) = xs_[std::size_t(j)][t];
      tree_ = std::make_unique<detail::KdTree>(A);
    }
    std::size_t k = 4;
    while (true) {
      std::vector<std::uint32_t> idx(k);
      std::vector<double> dk(k);
      const std::size_t got = tree_->knn(q, k, idx.data(), dk.data());
      for (std::size_t t = 0; t < got; ++t)
        if (owner_[idx[t]] != self) {
          return guard_isolated(log_fk, dk[t], h_, d_, n_, isolated_);
        }
      if (got < k) throw EntropyError("KDE: no other point to evaluate the density from");
      k *= 4;
    }
  }
  std::size_t isolated() const { return isolated_; }
  std::size_t images() const { return owner_.size(); }

 private:
  double h_;
  int d_;
  Eigen::Index n_;
  std::vector<Eigen::Index> owner_;
  std::vector<std::vector<double>> xs_;           // images by axis, sorted by coordinate 0
  std::vector<std::size_t> img_start_, img_pos_;  // CSR: positions of each source row's images
  mutable std::vector<double> buf_, wbuf_;        // squared distances and weights of a query's slab
  mutable std::unique_ptr<detail::KdTree> tree_;  // lazily, for the 1-NN guard
  double lognorm_;
  mutable std::size_t isolated_ = 0;
};

// ln fhat(q) by one scan of all rows of S (open axes: no images), leaving out row `self`; the scan
// also gives the exact nearest neighbour for the guard.  For the few sparse points of a binned
// estimate this is cheaper than ExactDensity's sorted images and kd-tree (O(N) per query, no set-up).
class DirectDensity {
 public:
  DirectDensity(const Samples& S, double h)
      : S_(S), h_(h), lognorm_(kernel_lognorm(int(S.cols()), h)), d2_(std::size_t(S.rows())), w_(std::size_t(S.rows())) {}
  double log_density(const double* q, Eigen::Index self) {
    const std::size_t n = std::size_t(S_.rows());
    std::fill(d2_.begin(), d2_.end(), 0.0);
    for (Eigen::Index j = 0; j < S_.cols(); ++j) {
      const double* c = &S_(0, j);
      const double qj = q[j];
      for (std::size_t r = 0; r < n; ++r) { const double t = c[r] - qj; d2_[r] += t * t; }
    }
    if (self >= 0) d2_[std::size_t(self)] = INFINITY;
    const double R = kCut * h_;
    double sum, near2;
    kernel_sum_nearest(d2_.data(), w_.data(), n, R * R, 0.5 / (h_ * h_), sum, near2);
    const double nn = double(self >= 0 ? S_.rows() - 1 : S_.rows());
    const double log_fk = sum > 0 ? lognorm_ + std::log(sum) - std::log(nn) : -INFINITY;
    return guard_isolated(log_fk, near2, h_, int(S_.cols()), S_.rows(), isolated_);
  }
  std::size_t isolated() const { return isolated_; }

 private:
  const Samples& S_;
  double h_, lognorm_;
  std::vector<double> d2_, w_;
  std::size_t isolated_ = 0;
};

// The exact densities at the listed query rows of Q, from the rows of S: summed ln fhat, leaving
// out self(i) of S at query i.  Few queries on open axes scan S directly; otherwise the sorted
// images of ExactDensity (few: fewer than 2 log2 N, where the sort and the kd-tree cost more than
// the scans).
template <class Self>
double exact_sum(const Samples& S, const Samples& Q, const std::vector<Eigen::Index>& queries, const std::vector<ZAxis>& ax,
                 double h, Self&& self, std::size_t& isolated) {
  if (queries.empty()) return 0;
  auto sum = [&](auto& ex) {
    double s = 0;
    for (Eigen::Index i : queries) {
      const Eigen::VectorXd qi = Q.row(i).transpose();
      s += ex.log_density(qi.data(), self(i));
    }
    isolated += ex.isolated();
    return s;
  };
  const bool open = std::all_of(ax.begin(), ax.end(), [](const ZAxis& a) { return a.kind == Axis::Kind::open; });
  if (open && double(queries.size()) < 2 * std::log2(double(std::max<Eigen::Index>(S.rows(), 2)))) {
    DirectDensity ex(S, h);
    return sum(ex);
  }
  const ExactDensity ex(S, ax, h);
  return sum(ex);
}

// Self-contribution of a point to the binned density at its own location, computed exactly as
// the binning + convolution + interpolation chain does (separable: a product over axes of
// sum_{b,b'} w_b w_b' g(i0+b, i0+b'), g the 1-D grid kernel with its reflected/periodic images),
// so that n f - self is exactly the binned density of the other points.
// The binned density's own contribution at a point (left out for the leave-one-out sum), with
// the per-axis grid kernels computed once per (grid, h) rather than once per point, and on
// periodic axes the kernel weights summed by residue mod M in a table (the same sums, in the
// same order, as summing over the offsets each time).
class BinnedSelf {
 public:
  BinnedSelf(const Grid& g, double h) : g_(g), wk_(std::size_t(g.d)), wrap_(std::size_t(g.d)) {
    for (int j = 0; j < g.d; ++j) {
      const std::size_t J = std::size_t(j);
      wk_[J] = grid_kernel(g.delta[J], h);
      if (!g.periodic[J]) continue;
      const int M = g.M[J], K = int(wk_[J].size()) - 1;
      wrap_[J].assign(std::size_t(M), 0.0);
      for (int o = -K; o <= K; ++o) wrap_[J][std::size_t(((o % M) + M) % M)] += wk_[J][std::size_t(std::abs(o))];
    }
  }
  double operator()(const double* z, Eigen::Index stride) const {
    const Grid& g = g_;
    double p = 1;
    for (int j = 0; j < g.d; ++j) {
      const std::size_t J = std::size_t(j);
      const int M = g.M[J];
      const double dl = g.delta[J];
      const std::vector<double>& wk = wk_[J];
      const int K = int(wk.size()) - 1;
      auto w = [&](int o) { return std::abs(o) <= K ? wk[std::size_t(std::abs(o))] : 0.0; };
      double v = z[j * stride];
      if (g.periodic[J]) {
        const double L = dl * M;
        v = numeric::wrap(v, g.origin[J], L);
      }
      double t = (v - g.origin[J]) / dl;
      int i0 = int(std::floor(t));
      if (!g.periodic[J]) { i0 = std::clamp(i0, 0, M - 2); t = std::clamp(t, 0.0, double(M - 1)); }
      const double fr = t - i0;
      auto gk = [&](int k, int l) {
        if (g.periodic[J]) return wrap_[J][std::size_t((((k - l) % M) + M) % M)];
        double s = w(k - l);
        if (g.refl_lo[J] && k + l <= K) s += w(k + l);
        if (g.refl_hi[J] && 2 * (M - 1) - l - k <= K) s += w(2 * (M - 1) - l - k);
        return s;
      };
      const double wt[2] = {1 - fr, fr};
      double sj = 0;
      for (int b = 0; b < 2; ++b)
        for (int bb = 0; bb < 2; ++bb) sj += wt[b] * wt[bb] * gk(i0 + b, i0 + bb);
      p *= sj;
    }
    return p;
  }

 private:
  const Grid& g_;
  std::vector<std::vector<double>> wk_, wrap_;
};

struct Prepared {
  Whitening w;
  Samples Z;
  std::vector<ZAxis> ax;
};

Prepared prepare(const Samples& X, const Box& box, const char* who) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError(std::string(who) + ": box and sample dimensions differ");
  check_finite(X, who, 3);
  refuse_integer(X, who);
  refuse_degenerate(X, who);
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (std::size_t j = 0; j < box.dim(); ++j) {
      const Axis& a = box.axes[j];
      if (a.kind == Axis::Kind::bounded && (X(i, Eigen::Index(j)) < a.lo || X(i, Eigen::Index(j)) > a.hi)) {
        std::ostringstream m;
        m << who << ": value " << X(i, Eigen::Index(j)) << " (row " << i << ", column " << j
          << ") lies outside the bounded support [" << a.lo << ", " << a.hi << "]";
        throw EntropyError(m.str());
      }
      if (a.kind == Axis::Kind::periodic && !(std::isfinite(a.length()) && a.length() > 0))
        throw EntropyError(std::string(who) + ": periodic axis needs a finite period");
    }
  Prepared p;
  p.w = whitening(X, !box.any_constrained(), who);
  p.Z = p.w.apply(X);
  for (std::size_t j = 0; j < box.dim(); ++j) {
    const double s = p.w.L(Eigen::Index(j), Eigen::Index(j)), m = p.w.mean(Eigen::Index(j));
    ZAxis z;
    z.kind = box.axes[j].kind;
    z.lo = (box.axes[j].lo - m) / s;
    z.hi = (box.axes[j].hi - m) / s;
    p.ax.push_back(z);
  }
  return p;
}

double select_h(const Samples& X, const Prepared& p, const KdeOptions& opt, std::string& selector) {
  if (opt.h_whitened > 0) { selector = "given"; return opt.h_whitened; }
  double h;
  const bool plain1d = X.cols() == 1 && p.ax[0].kind == Axis::Kind::open;
  if (plain1d) {
    h = dpik(X.col(0)) / p.w.L(0, 0);
    selector = "dpik (KernSmooth/ks::hpi two-stage plug-in)";
  } else {
    const bool mirrored = std::any_of(p.ax.begin(), p.ax.end(), [](const ZAxis& a) { return a.kind == Axis::Kind::bounded; });
    if (X.cols() == 1 && mirrored) {
      // 1-D bounded: dpik on the mirrored sample, the reflected density's bandwidth at 2n... n
      const Samples A = with_mirrors(p.Z, p.ax);
      h = dpik(A.col(0));
      h *= std::pow(double(A.rows()) / double(p.Z.rows()), 0.2);  // dpik used n_aug: rescale to n
      selector = "dpik on the sample mirrored at the bounds";
    } else {
      const Samples A = mirrored ? with_mirrors(p.Z, p.ax) : p.Z;
      bool fb = false, bin = false;
      h = sphered_plugin(A, p.ax, opt.functionals, fb, bin);
      const int d = int(X.cols());
      h *= std::pow(double(A.rows()) / double(p.Z.rows()), 1.0 / (d + 4));
      selector = std::string(fb ? "normal-scale rule (plug-in functional had the wrong sign)" : "sphered two-stage plug-in") +
                 ", H = h^2 " + (p.w.full ? "S" : "diag(S)") + (mirrored ? " (mirrored sample)" : "") +
                 (fb ? "" : bin ? ", binned functionals" : ", exact functionals");
    }
  }
  return h * opt.bandwidth_scale;
}

// Bandwidth matrix in data units: given (H, or h in the sample's whitened units: H = h^2 L L^T),
// the unconstrained plug-in Hpi (on request: d >= 2, all axes open), else the scalar selectors above
// (H = h^2 S, or h^2 diag(S) with bounded/periodic axes, where the kernel must stay axis-aligned).
Eigen::MatrixXd bandwidth(const Samples& X, const Prepared& p, const KdeOptions& opt, const Eigen::MatrixXd& given,
                          double h_given, std::string& selector) {
  const Eigen::MatrixXd LLt = p.w.L * p.w.L.transpose();
  if (given.size()) {
    if (given.rows() != X.cols() || given.cols() != X.cols()) throw EntropyError("KDE: given H has the wrong size");
    selector = "given H";
    return given;
  }
  if (h_given > 0) { selector = "given"; return h_given * h_given * LLt; }
  std::string pre;
  if (X.cols() >= 2 && p.w.full && opt.selector == KdeOptions::Selector::hpi) {
    const HpiResult hr = hpi_unconstrained(X, opt.functionals);
    if (hr.ok) {
      selector = std::string("unconstrained plug-in Hpi (") + (X.cols() == 2 ? "SAMSE" : "dscalar") + " pilot, " +
                 (hr.binned ? "binned" : "exact") + " functionals)";
      return hr.H * opt.bandwidth_scale * opt.bandwidth_scale;
    }
    pre = "Hpi: " + hr.why + " -> ";
  }
  KdeOptions o = opt;
  o.h_whitened = 0;
  const double h = select_h(X, p, o, selector);
  selector = pre + selector;
  return h * h * LLt;
}

// Coordinates in which the kernel N(0, H) is N(0, I): z = L^{-1} (x - mean), H = L L^T.
struct Frame {
  Samples Z;
  std::vector<ZAxis> ax;
  double log_det = 0;  // ln |det L| = 0.5 ln det H
};

Frame frame(const Samples& X, const Eigen::VectorXd& mean, const Eigen::MatrixXd& H, const Box& box) {
  Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success) throw EntropyError("KDE: bandwidth matrix not positive definite");
  const Eigen::MatrixXd L = llt.matrixL();
  Frame f;
  const Samples C = X.rowwise() - mean.transpose();
  f.Z = L.triangularView<Eigen::Lower>().solve(C.transpose()).transpose();
  for (Eigen::Index j = 0; j < L.rows(); ++j) f.log_det += std::log(L(j, j));
  for (std::size_t j = 0; j < box.dim(); ++j) {
    const Eigen::Index J = Eigen::Index(j);
    if (box.axes[j].kind != Axis::Kind::open)
      for (Eigen::Index k = 0; k < L.cols(); ++k)
        if (k != J && (L(J, k) != 0 || L(k, J) != 0))
          throw EntropyError("KDE: a bounded/periodic axis needs an axis-aligned (diagonal) bandwidth");
    ZAxis z;
    z.kind = box.axes[j].kind;
    z.lo = (box.axes[j].lo - mean(J)) / L(J, J);
    z.hi = (box.axes[j].hi - mean(J)) / L(J, J);
    f.ax.push_back(z);
  }
  return f;
}

// q^cs's bandwidth depends on q alone: the study asks for the same q^cs in every frame of a phase,
// so the selection is remembered (exact match of the sample, box and options; at most 32 kept).
struct QEntry {
  Samples Y;
  std::vector<double> box;
  int functionals = 0, selector = 0;
  double scale = 1;
  Eigen::MatrixXd H;
  std::string sel;
};
std::mutex g_qmu;
std::map<std::uint64_t, QEntry> g_qcache;

std::vector<double> box_key(const Box& box) {
  std::vector<double> v;
  for (const auto& a : box.axes) { v.push_back(double(int(a.kind))); v.push_back(a.lo); v.push_back(a.hi); }
  return v;
}
std::uint64_t q_key(const Samples& Y, const Box& box, const KdeOptions& o) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  auto mix = [&](const void* p, std::size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) { h ^= c[i]; h *= 1099511628211ULL; }
  };
  const Eigen::Index rc[2] = {Y.rows(), Y.cols()};
  mix(rc, sizeof rc);
  mix(Y.data(), sizeof(double) * std::size_t(Y.size()));
  const std::vector<double> b = box_key(box);
  mix(b.data(), sizeof(double) * b.size());
  const int m[2] = {int(o.functionals), int(o.selector)};
  mix(m, sizeof m);
  mix(&o.bandwidth_scale, sizeof o.bandwidth_scale);
  return h;
}
bool q_cache_get(std::uint64_t key, const Samples& Y, const Box& box, const KdeOptions& o, Eigen::MatrixXd& H,
                 std::string& sel) {
  std::lock_guard<std::mutex> lock(g_qmu);
  const auto it = g_qcache.find(key);
  if (it == g_qcache.end()) return false;
  const QEntry& e = it->second;
  if (e.Y.rows() != Y.rows() || e.Y.cols() != Y.cols() || !(e.Y.array() == Y.array()).all() || e.box != box_key(box) ||
      e.functionals != int(o.functionals) || e.selector != int(o.selector) || e.scale != o.bandwidth_scale)
    return false;
  H = e.H;
  sel = e.sel;
  return true;
}
void q_cache_put(std::uint64_t key, const Samples& Y, const Box& box, const KdeOptions& o, const Eigen::MatrixXd& H,
                 const std::string& sel) {
  std::lock_guard<std::mutex> lock(g_qmu);
  if (g_qcache.size() >= 32) g_qcache.clear();
  g_qcache[key] = QEntry{Y, box_key(box), int(o.functionals), int(o.selector), o.bandwidth_scale, H, sel};
}

// sum_i ln f_{-i}(z_i) over the sample itself.
double sum_log_loo(const Samples& Z, const std::vector<ZAxis>& ax, double h, const KdeOptions& opt, bool& binned,
                   std::size_t& fallback, std::size_t& isolated) {
  const Eigen::Index n = Z.rows();
  std::vector<double> f;
  Grid g;
  if (opt.eval != KdeOptions::Eval::exact) f = binned_density(Z, Z, ax, h, g);
  if (f.empty() && opt.eval == KdeOptions::Eval::binned) throw EntropyError("KDE: binned grid would be too large");
  binned = !f.empty();
  std::unique_ptr<BinnedSelf> self;
  if (binned) self = std::make_unique<BinnedSelf>(g, h);
  double s = 0;
  std::vector<Eigen::Index> sparse;  // exact sums: all points, or those whose own spike dominates the binned value
  for (Eigen::Index i = 0; i < n; ++i) {
    if (binned) {
      const double nf = double(n) * f[std::size_t(i)];
      const double loo = nf - (*self)(&Z(i, 0), Z.outerStride());
      if (loo > 0.1 * nf && nf > 0) { s += std::log(loo / double(n - 1)); continue; }
    }
    sparse.push_back(i);
  }
  if (binned) fallback += sparse.size();
  return s + exact_sum(Z, Z, sparse, ax, h, [](Eigen::Index i) { return i; }, isolated);
}

// qself[i] >= 0: p row i is q row qself[i] (p pooled into q^cs): that copy is left out of qhat
// at x_i (leave-one-out in q too), else qhat(x_i) carries the spike K_h(0)/M of x_i itself.
double sum_log_cross(const Samples& ZQ, const Samples& ZP, const std::vector<ZAxis>& ax, double h,
                     const KdeOptions& opt, std::size_t& fallback, std::size_t& isolated,
                     const std::vector<Eigen::Index>& qself) {
  std::vector<double> f;
  Grid g;
  if (opt.eval != KdeOptions::Eval::exact) f = binned_density(ZQ, ZP, ax, h, g);
  std::unique_ptr<BinnedSelf> self;
  if (!f.empty()) self = std::make_unique<BinnedSelf>(g, h);
  double s = 0;
  const double M = double(ZQ.rows());
  const double floor_f = 1e-3 * phi(0) / std::pow(h, double(ZP.cols())) / M;
  std::vector<Eigen::Index> sparse;  // exact sums: all points, or those where the binned qhat is too small to trust
  for (Eigen::Index i = 0; i < ZP.rows(); ++i) {
    const Eigen::Index me = qself[std::size_t(i)];
    if (!f.empty()) {
      double fi = f[std::size_t(i)];
      if (me >= 0) fi = (M * fi - (*self)(&ZP(i, 0), ZP.outerStride())) / (M - 1);
      if (fi > floor_f) { s += std::log(fi); continue; }
    }
    sparse.push_back(i);
  }
  if (!f.empty()) fallback += sparse.size();
  return s + exact_sum(ZQ, ZP, sparse, ax, h, [&qself](Eigen::Index i) { return qself[std::size_t(i)]; }, isolated);
}

}  // namespace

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

KdeResult kde_entropy(const Samples& X, const Box& box, const KdeOptions& opt) {
  const Prepared p = prepare(X, box, "KDE entropy");
  KdeResult r;
  r.n = std::size_t(X.rows());
  r.H = bandwidth(X, p, opt, opt.H, opt.h_whitened, r.selector);
  const Frame f = frame(X, p.w.mean, r.H, box);
  r.h = std::exp((f.log_det - p.w.log_det) / double(X.cols()));
  const double s = sum_log_loo(f.Z, f.ax, 1.0, opt, r.binned, r.fallback_points, r.isolated_points);
  r.value = -s / double(X.rows()) + f.log_det;
  return r;
}

KdeResult kde_kl(const Samples& X, const Samples& Y, const Box& box, const KdeOptions& opt) {
  if (X.cols() != Y.cols()) throw EntropyError("KDE KL: p and q have different dimensions");
  const Prepared p = prepare(X, box, "KDE KL");
  const Prepared q = prepare(Y, box, "KDE KL reference q");
  KdeResult r;
  r.n = std::size_t(X.rows());
  r.H = bandwidth(X, p, opt, opt.H, opt.h_whitened, r.selector);
  // q's own bandwidth (its own shape and scale), remembered across calls for the same q sample
  if (opt.Hq.size() || opt.h_whitened_q > 0) {
    r.Hq = bandwidth(Y, q, opt, opt.Hq, opt.h_whitened_q, r.selector_q);
  } else {
    const std::uint64_t key = q_key(Y, box, opt);
    if (!q_cache_get(key, Y, box, opt, r.Hq, r.selector_q)) {
      r.Hq = bandwidth(Y, q, opt, Eigen::MatrixXd(), 0, r.selector_q);
      q_cache_put(key, Y, box, opt, r.Hq, r.selector_q);
    }
  }
  // ln p-hat_{-i}(x_i) in p's kernel frame, ln q-hat(x_i) in q's; the frames' Jacobians are added
  const Frame fp = frame(X, p.w.mean, r.H, box);
  const Frame fq = frame(Y, p.w.mean, r.Hq, box), fqx = frame(X, p.w.mean, r.Hq, box);
  r.h = std::exp((fp.log_det - p.w.log_det) / double(X.cols()));
  r.hq = std::exp((fq.log_det - q.w.log_det) / double(X.cols()));
  std::size_t fb = 0;
  const double sp = sum_log_loo(fp.Z, fp.ax, 1.0, opt, r.binned, fb, r.isolated_points);
  // p rows that are q rows (exact copies)
  const std::vector<Eigen::Index> qself = match_rows(X, Y);
  for (Eigen::Index m : qself) r.coincident += m >= 0;
  const double sq = sum_log_cross(fq.Z, fqx.Z, fq.ax, 1.0, opt, fb, r.isolated_points, qself);
  r.fallback_points = fb;
  r.value = (sp - sq) / double(X.rows()) - fp.log_det + fq.log_det;
  return r;
}

}  // namespace gran::entropy

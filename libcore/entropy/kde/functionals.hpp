// Binned density-derivative functionals (Wand & Jones 1995, app. D), the selectors' building block.
#pragma once
#include "entropy/kde/internal.hpp"
#include "numeric/periodic.hpp"

#include <complex>
#include <map>
#include <vector>

#include <unsupported/Eigen/FFT>

namespace gran::entropy::kde_impl {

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
std::vector<Term> laplacian_terms(int d, int k);
std::size_t smooth_size(std::size_t n);  // smallest 2^a 3^b 5^c >= n (fast kissfft sizes)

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

}  // namespace gran::entropy::kde_impl

// The sphered two-stage direct plug-in bandwidth H = h^2 S (Wand & Jones 1994; kde.hpp).
#include "entropy/kde/functionals.hpp"

#include "numeric/periodic.hpp"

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

namespace gran::entropy::kde_impl {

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
    // column 0 stores its square (0 + dz^2 = dz^2 exactly: no zero fill pass), the others add theirs
    for (int c = 0; c < d; ++c) {
      const double* zc = col[std::size_t(c)].data() + i + 1;
      const double zi = col[std::size_t(c)][i];
      if (ax[std::size_t(c)].kind == Axis::Kind::periodic) {  // minimum image
        const double L = ax[std::size_t(c)].period() / g, iL = 1 / L;
        for (std::size_t j = 0; j < m; ++j) {
          double dz = zc[j] - zi;
          dz -= L * ((dz * iL + kMagic) - kMagic);
          sq[j] = c == 0 ? dz * dz : sq[j] + dz * dz;
        }
      } else if (c == 0) {
        for (std::size_t j = 0; j < m; ++j) { const double dz = zc[j] - zi; sq[j] = dz * dz; }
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

}  // namespace gran::entropy::kde_impl

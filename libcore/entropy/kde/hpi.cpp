// ks' unconstrained plug-in bandwidth matrix Hpi (Duong & Hazelton 2003; Chacon & Duong 2010).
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
namespace {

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


}  // namespace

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

}  // namespace gran::entropy::kde_impl

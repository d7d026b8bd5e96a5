#include "entropy/kde.hpp"

#include "entropy/kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

namespace gran::entropy {
namespace {

constexpr double kCut = 7.0;            // kernel truncation radius in bandwidths
constexpr std::size_t kMaxCells = 1u << 22;
constexpr std::size_t kPilotRows = 2500;
const double kInvSqrt2Pi = 1.0 / std::sqrt(2 * M_PI);

inline double phi(double u) { return kInvSqrt2Pi * std::exp(-0.5 * u * u); }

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

double quantile7(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (double(v.size()) - 1) * p;
  const std::size_t lo = std::size_t(std::floor(h)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - double(lo)) * (v[hi] - v[lo]);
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
double psi_hat(const Samples& Z, const std::vector<ZAxis>& ax, int k, double g) {
  const int d = int(Z.cols());
  const Eigen::Index n = Z.rows();
  const std::vector<double> P = laplacian_poly(d, k);
  auto poly = [&](double s) { double v = 0; for (std::size_t p = P.size(); p-- > 0;) v = v * s + P[p]; return v; };
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      double s = 0;
      for (int c = 0; c < d; ++c) {
        double dz = Z(i, c) - Z(j, c);
        if (ax[std::size_t(c)].kind == Axis::Kind::periodic) {
          const double L = ax[std::size_t(c)].period();
          dz -= L * std::round(dz / L);
        }
        s += dz * dz;
      }
      s /= g * g;
      if (s > 200) continue;
      sum += std::exp(-0.5 * s) * poly(s);
    }
  sum = 2 * sum + double(n) * poly(0);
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

double sphered_plugin(const Samples& Z0, const std::vector<ZAxis>& ax, bool& fallback) {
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
  const int d = int(Z.cols());
  const double n = double(Z.rows());
  // normal reference at the geometric-mean scale of the sample
  double logs = 0;
  for (int j = 0; j < d; ++j) {
    const Eigen::ArrayXd c = Z.col(j).array() - Z.col(j).mean();
    logs += 0.5 * std::log((c * c).sum() / (n - 1));
  }
  const double sbar = std::exp(logs / d);
  const double c2pi = std::pow(2 * M_PI, -0.5 * d);
  const double psi8 = c2pi * std::pow(std::sqrt(2.0) * sbar, -d - 8) * prod_d2j(d, 4);
  const double g1 = std::pow(2 * c2pi * prod_d2j(d, 3) / (n * psi8), 1.0 / (d + 8));
  const double nfull = double(Z0.rows());
  // normal-scale rule h = sbar (4 / ((d+2) n))^{1/(d+4)} (Silverman 1986 eq. 4.14): the fallback
  // when an estimated functional has the wrong sign (nearly flat density, e.g. orientations on a
  // circle close to uniform, where psi4 ~ 0 and the plug-in h would diverge)
  const double h_ns = sbar * std::pow(4.0 / ((d + 2) * nfull), 1.0 / (d + 4));
  fallback = false;
  double psi6 = psi_hat(Z, ax, 3, g1);
  if (!(psi6 < 0)) { fallback = true; return h_ns; }
  const double g2 = std::pow(-2 * c2pi * prod_d2j(d, 2) / (n * psi6), 1.0 / (d + 6));
  const double psi4 = psi_hat(Z, ax, 2, g2);
  if (!(psi4 > 0)) { fallback = true; return h_ns; }
  // h from the full-sample n (the functionals estimate properties of f, not of the subsample)
  return std::pow(d * std::pow(4 * M_PI, -0.5 * d) / (nfull * psi4), 1.0 / (d + 4));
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
      v = g.origin[std::size_t(j)] + std::fmod(std::fmod(v - g.origin[std::size_t(j)], L) + L, L);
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

void convolve_axis(const Grid& g, int j, double h, std::vector<double>& data) {
  const int M = g.M[std::size_t(j)];
  const double dl = g.delta[std::size_t(j)];
  const int K = int(std::ceil(kCut * h / dl));
  std::vector<double> w(std::size_t(K) + 1);
  for (int o = 0; o <= K; ++o) w[std::size_t(o)] = phi(o * dl / h) / h;
  const std::size_t st = g.stride[std::size_t(j)];
  std::vector<double> in(static_cast<std::size_t>(M)), out(static_cast<std::size_t>(M));
  const bool per = g.periodic[std::size_t(j)], rl = g.refl_lo[std::size_t(j)], rh = g.refl_hi[std::size_t(j)];
  // iterate over all lines along axis j
  const std::size_t outer = g.cells / (st * std::size_t(M));
  for (std::size_t a = 0; a < outer; ++a)
    for (std::size_t b = 0; b < st; ++b) {
      const std::size_t base = a * st * std::size_t(M) + b;
      bool any = false;
      for (int k = 0; k < M; ++k) { in[std::size_t(k)] = data[base + std::size_t(k) * st]; any |= in[std::size_t(k)] != 0; }
      if (!any) continue;
      for (int k = 0; k < M; ++k) {
        double s = 0;
        if (per) {
          for (int o = -K; o <= K; ++o) s += w[std::size_t(std::abs(o))] * in[std::size_t((((k - o) % M) + M) % M)];
        } else {
          for (int l = std::max(0, k - K); l <= std::min(M - 1, k + K); ++l) s += w[std::size_t(std::abs(k - l))] * in[std::size_t(l)];
          if (rl) for (int l = 0; l <= K - k && l < M; ++l) s += w[std::size_t(k + l)] * in[std::size_t(l)];
          if (rh) for (int l = std::max(0, 2 * (M - 1) - k - K); l < M; ++l) s += w[std::size_t(2 * (M - 1) - l - k)] * in[std::size_t(l)];
        }
        out[std::size_t(k)] = s;
      }
      for (int k = 0; k < M; ++k) data[base + std::size_t(k) * st] = out[std::size_t(k)];
    }
}

// f at the query rows from the src rows (normalised by n_src), binned.  Empty if grid too big.
std::vector<double> binned_density(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h) {
  Grid g;
  if (!make_grid(S, Q, ax, h, 8.0, g) && !make_grid(S, Q, ax, h, 5.0, g) && !make_grid(S, Q, ax, h, 3.0, g)) return {};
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

// Exact kernel sums with images (reflections, periodic shifts) via a kd-tree.
class ExactDensity {
 public:
  ExactDensity(const Samples& S, const std::vector<ZAxis>& ax, double h) : h_(h), d_(int(S.cols())), n_(S.rows()) {
    std::vector<std::vector<double>> pts;
    const double reach = kCut * h;
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
      std::vector<std::vector<double>> imgs{std::vector<double>(S.row(i).data(), S.row(i).data() + 0)};
      imgs[0].resize(std::size_t(d_));
      for (int j = 0; j < d_; ++j) imgs[0][std::size_t(j)] = S(i, j);
      for (int j = 0; j < d_; ++j) {
        const ZAxis& a = ax[std::size_t(j)];
        std::vector<double> vals;
        const double v = S(i, j);
        if (a.kind == Axis::Kind::periodic) {
          const double L = a.period();
          const double w = a.lo + std::fmod(std::fmod(v - a.lo, L) + L, L);
          const int mmax = int(std::ceil(reach / L)) + 1;
          for (int m = -mmax; m <= mmax; ++m) {
            const double x = w + m * L;
            if (x > a.lo - reach && x < a.hi + reach) vals.push_back(x);
          }
        } else {
          vals.push_back(v);
          if (a.kind == Axis::Kind::bounded && std::isfinite(a.lo) && v - a.lo < reach) vals.push_back(2 * a.lo - v);
          if (a.kind == Axis::Kind::bounded && std::isfinite(a.hi) && a.hi - v < reach) vals.push_back(2 * a.hi - v);
        }
        std::vector<std::vector<double>> next;
        for (const auto& p : imgs)
          for (double x : vals) { auto q = p; q[std::size_t(j)] = x; next.push_back(q); }
        imgs.swap(next);
      }
      for (auto& p : imgs) { pts.push_back(p); owner_.push_back(i); }
    }
    Samples A(Eigen::Index(pts.size()), d_);
    for (std::size_t r = 0; r < pts.size(); ++r)
      for (int j = 0; j < d_; ++j) A(Eigen::Index(r), j) = pts[r][std::size_t(j)];
    tree_ = std::make_unique<detail::KdTree>(A);
    lognorm_ = -0.5 * d_ * std::log(2 * M_PI) - d_ * std::log(h);
  }
  // ln fhat(q), leaving out all images of source row `self` (-1: none).
  double log_density(const double* q, Eigen::Index self) const {
    std::vector<std::pair<std::uint32_t, double>> found;
    tree_->radius(q, kCut * kCut * h_ * h_, found);
    double s = 0;
    for (const auto& [idx, d2] : found)
      if (owner_[idx] != self) s += std::exp(-0.5 * d2 / (h_ * h_));
    const double nn = double(self >= 0 ? n_ - 1 : n_);
    const double log_fk = s > 0 ? lognorm_ + std::log(s) - std::log(nn) : -INFINITY;
    // nearest non-self image: its 1-NN density (Kozachenko-Leonenko term) guards isolated points,
    // whose Gaussian LOO density underflows (heavy tails): ln f1 = psi(1) - psi(n) - ln c_d - d ln eps
    std::size_t k = 4;
    while (true) {
      std::vector<std::uint32_t> idx(k);
      std::vector<double> d2(k);
      const std::size_t got = tree_->knn(q, k, idx.data(), d2.data());
      for (std::size_t r = 0; r < got; ++r)
        if (owner_[idx[r]] != self) {
          if (!(d2[r] > 0)) return log_fk;
          const double log_f1 = digamma(1) - digamma(double(n_)) - log_unit_ball_volume(d_) - 0.5 * d_ * std::log(d2[r]);
          if (d2[r] < 16 * h_ * h_ || log_fk >= log_f1 - 10) return log_fk;  // only isolated points
          ++isolated_;
          return log_f1;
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
  std::unique_ptr<detail::KdTree> tree_;
  double lognorm_;
  mutable std::size_t isolated_ = 0;
};

// Self-contribution of a point to the binned density at its own location, computed exactly as
// the binning + convolution + interpolation chain does (separable: a product over axes of
// sum_{b,b'} w_b w_b' g(i0+b, i0+b'), g the 1-D grid kernel with its reflected/periodic images),
// so that n f - self is exactly the binned density of the other points.
double binned_self(const Grid& g, const double* z, Eigen::Index stride, double h) {
  double p = 1;
  for (int j = 0; j < g.d; ++j) {
    const std::size_t J = std::size_t(j);
    const int M = g.M[J];
    const double dl = g.delta[J];
    const int K = int(std::ceil(kCut * h / dl));
    auto w = [&](int o) { return std::abs(o) <= K ? phi(o * dl / h) / h : 0.0; };
    double v = z[j * stride];
    if (g.periodic[J]) {
      const double L = dl * M;
      v = g.origin[J] + std::fmod(std::fmod(v - g.origin[J], L) + L, L);
    }
    double t = (v - g.origin[J]) / dl;
    int i0 = int(std::floor(t));
    if (!g.periodic[J]) { i0 = std::clamp(i0, 0, M - 2); t = std::clamp(t, 0.0, double(M - 1)); }
    const double fr = t - i0;
    auto gk = [&](int k, int l) {
      if (g.periodic[J]) {
        k = ((k % M) + M) % M; l = ((l % M) + M) % M;
        double s = 0;
        for (int o = -K; o <= K; ++o)
          if ((((k - l - o) % M) + M) % M == 0) s += w(o);
        return s;
      }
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

struct Prepared {
  Whitening w;
  Samples Z;
  std::vector<ZAxis> ax;
};

Prepared prepare(const Samples& X, const Box& box, const char* who) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError(std::string(who) + ": box and sample dimensions differ");
  check_finite(X, who, 3);
  refuse_integer(X, who);
  refuse_ties(X, who);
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
      bool fb = false;
      h = sphered_plugin(A, p.ax, fb);
      const int d = int(X.cols());
      h *= std::pow(double(A.rows()) / double(p.Z.rows()), 1.0 / (d + 4));
      selector = std::string(fb ? "normal-scale rule (plug-in functional had the wrong sign)" : "sphered two-stage plug-in") +
                 ", H = h^2 " + (p.w.full ? "S" : "diag(S)") + (mirrored ? " (mirrored sample)" : "");
    }
  }
  return h * opt.bandwidth_scale;
}

// sum_i ln f_{-i}(z_i) over the sample itself.
double sum_log_loo(const Samples& Z, const std::vector<ZAxis>& ax, double h, const KdeOptions& opt, bool& binned,
                   std::size_t& fallback, std::size_t& isolated) {
  const Eigen::Index n = Z.rows();
  std::vector<double> f;
  if (opt.eval != KdeOptions::Eval::exact) f = binned_density(Z, Z, ax, h);
  if (f.empty() && opt.eval == KdeOptions::Eval::binned) throw EntropyError("KDE: binned grid would be too large");
  binned = !f.empty();
  std::unique_ptr<ExactDensity> ex;
  Grid g;
  if (binned) make_grid(Z, Z, ax, h, 8.0, g) || make_grid(Z, Z, ax, h, 5.0, g) || make_grid(Z, Z, ax, h, 3.0, g);
  double s = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (binned) {
      const double nf = double(n) * f[std::size_t(i)];
      const double loo = nf - binned_self(g, &Z(i, 0), Z.outerStride(), h);
      if (loo > 0.1 * nf && nf > 0) { s += std::log(loo / double(n - 1)); continue; }
    }
    if (!ex) ex = std::make_unique<ExactDensity>(Z, ax, h);
    if (binned) ++fallback;
    const Eigen::VectorXd zi = Z.row(i).transpose();
    s += ex->log_density(zi.data(), i);
  }
  if (ex) isolated += ex->isolated();
  return s;
}

// qself[i] >= 0: p row i is q row qself[i] (p pooled into q^cs): that copy is left out of qhat
// at x_i (leave-one-out in q too), else qhat(x_i) carries the spike K_h(0)/M of x_i itself.
double sum_log_cross(const Samples& ZQ, const Samples& ZP, const std::vector<ZAxis>& ax, double h,
                     const KdeOptions& opt, std::size_t& fallback, std::size_t& isolated,
                     const std::vector<Eigen::Index>& qself) {
  std::vector<double> f;
  if (opt.eval != KdeOptions::Eval::exact) f = binned_density(ZQ, ZP, ax, h);
  Grid g;
  if (!f.empty()) make_grid(ZQ, ZP, ax, h, 8.0, g) || make_grid(ZQ, ZP, ax, h, 5.0, g) || make_grid(ZQ, ZP, ax, h, 3.0, g);
  std::unique_ptr<ExactDensity> ex;
  double s = 0;
  const double M = double(ZQ.rows());
  const double floor_f = 1e-3 * phi(0) / std::pow(h, double(ZP.cols())) / M;
  for (Eigen::Index i = 0; i < ZP.rows(); ++i) {
    const Eigen::Index me = qself[std::size_t(i)];
    if (!f.empty()) {
      double fi = f[std::size_t(i)];
      if (me >= 0) fi = (M * fi - binned_self(g, &ZP(i, 0), ZP.outerStride(), h)) / (M - 1);
      if (fi > floor_f) { s += std::log(fi); continue; }
    }
    if (!ex) ex = std::make_unique<ExactDensity>(ZQ, ax, h);
    if (!f.empty()) ++fallback;
    const Eigen::VectorXd zi = ZP.row(i).transpose();
    s += ex->log_density(zi.data(), me);
  }
  if (ex) isolated += ex->isolated();
  return s;
}

}  // namespace

double dpik(const Eigen::VectorXd& x) {
  const std::size_t n = std::size_t(x.size());
  if (n < 3) throw EntropyError("dpik: need at least 3 points");
  std::vector<double> v(x.data(), x.data() + n);
  const double mean = x.mean();
  double ss = 0;
  for (double t : v) ss += (t - mean) * (t - mean);
  const double sd = std::sqrt(ss / double(n - 1));
  const double iqr = (quantile7(v, 0.75) - quantile7(v, 0.25)) / 1.349;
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
  r.h = select_h(X, p, opt, r.selector);
  Eigen::MatrixXd LLt = p.w.L * p.w.L.transpose();
  r.H = r.h * r.h * LLt;
  const double s = sum_log_loo(p.Z, p.ax, r.h, opt, r.binned, r.fallback_points, r.isolated_points);
  r.value = -s / double(X.rows()) + p.w.log_det;
  return r;
}

KdeResult kde_kl(const Samples& X, const Samples& Y, const Box& box, const KdeOptions& opt) {
  if (X.cols() != Y.cols()) throw EntropyError("KDE KL: p and q have different dimensions");
  const Prepared p = prepare(X, box, "KDE KL");
  Prepared q = prepare(Y, box, "KDE KL reference q");
  // q in p's whitened coordinates (KL is invariant under the common affine map)
  q.Z = p.w.apply(Y);
  q.ax = p.ax;
  q.w = p.w;
  KdeResult r;
  r.n = std::size_t(X.rows());
  r.h = select_h(X, p, opt, r.selector);
  std::string sel_q;
  const double hq = opt.h_whitened > 0 ? opt.h_whitened : select_h(Y, q, opt, sel_q);
  r.H = r.h * r.h * (p.w.L * p.w.L.transpose());
  std::size_t fb = 0;
  const double sp = sum_log_loo(p.Z, p.ax, r.h, opt, r.binned, fb, r.isolated_points);
  // p rows that are q rows (exact copies)
  std::map<std::vector<double>, Eigen::Index> qrow;
  for (Eigen::Index j = 0; j < Y.rows(); ++j) {
    std::vector<double> v(std::size_t(Y.cols()));
    for (Eigen::Index c = 0; c < Y.cols(); ++c) v[std::size_t(c)] = Y(j, c);
    qrow.emplace(v, j);
  }
  std::vector<Eigen::Index> qself(std::size_t(X.rows()), -1);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    std::vector<double> v(std::size_t(X.cols()));
    for (Eigen::Index c = 0; c < X.cols(); ++c) v[std::size_t(c)] = X(i, c);
    auto it = qrow.find(v);
    if (it != qrow.end()) { qself[std::size_t(i)] = it->second; ++r.coincident; }
  }
  const double sq = sum_log_cross(q.Z, p.Z, p.ax, hq, opt, fb, r.isolated_points, qself);
  r.fallback_points = fb;
  r.value = (sp - sq) / double(X.rows());
  return r;
}

}  // namespace gran::entropy

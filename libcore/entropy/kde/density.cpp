// Density evaluation: binned grid with the smear-corrected kernel, exact 7h sums, the 1-NN guard.
#include "entropy/kde/internal.hpp"

#include "entropy/kdtree.hpp"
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
#include <memory>

#include <unsupported/Eigen/FFT>

namespace gran::entropy::kde_impl {
namespace {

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

GRAN_KDE_SIMD_CLONES void convolve_axis(const Grid& g, int j, double h, std::vector<double>& data) {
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
        // (each out[k] gets the same products in the same order as a loop over w[|k - l|]: the
        // offsets are walked without a modulo or an abs per term, and the two halves vectorise)
        if (per) {
          std::size_t k = std::size_t((((l - K) % M) + M) % M);
          for (int o = -K; o <= K; ++o) {
            out[k] += w[std::size_t(std::abs(o))] * v;
            k = k + 1 == std::size_t(M) ? 0 : k + 1;
          }
          continue;
        }
        const int k_lo = std::max(0, l - K), k_hi = std::min(M - 1, l + K);
        double* o_l = out.data() + l;
        for (int o = l - k_lo; o >= 1; --o) o_l[-o] += w[std::size_t(o)] * v;  // k = l - o < l, ascending k
        for (int o = 0; o <= k_hi - l; ++o) o_l[o] += w[std::size_t(o)] * v;   // k = l + o >= l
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

// d2[r] (+)= (x[r] - q)^2 for r < m: stored on the first axis (0 + t^2 = t^2 exactly, no fill
// pass), added on the others
GRAN_KDE_SIMD_CLONES void add_squared_differences(const double* x, double q, double* d2, std::size_t m, bool first) {
  if (first)
    for (std::size_t r = 0; r < m; ++r) { const double t = x[r] - q; d2[r] = t * t; }
  else
    for (std::size_t r = 0; r < m; ++r) { const double t = x[r] - q; d2[r] += t * t; }
}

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
    // (axis 0 stores its square: 0 + t^2 = t^2 exactly, so no zero fill pass)
    std::vector<double>& d2 = buf_;
    if (d2.size() < hi - lo) d2.resize(hi - lo);
    for (int j = 0; j < d_; ++j) add_squared_differences(xs_[std::size_t(j)].data() + lo, q[j], d2.data(), hi - lo, j == 0);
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
    for (Eigen::Index j = 0; j < S_.cols(); ++j) add_squared_differences(&S_(0, j), q[j], d2_.data(), n, j == 0);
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

}  // namespace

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

}  // namespace gran::entropy::kde_impl

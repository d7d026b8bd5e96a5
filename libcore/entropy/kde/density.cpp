// Density evaluation: binned grid with the smear-corrected kernel (over the whole sample, or a
// core with exact tails), exact 7h sums, the 1-NN guard.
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

// The cell cap of a binned evaluation: ~cells * d * (2K+1) operations, worth it only when the grid
// is not much larger than the sample (small heavy-tailed joints would otherwise convolve millions
// of empty cells).  max_cells > 0 replaces it (tests).
double cell_cap(const Samples& S, const Samples& Q, std::size_t max_cells) {
  if (max_cells > 0) return double(max_cells);
  return std::min(double(kMaxCells), std::max(32768.0, 64.0 * double(S.rows() + Q.rows())));
}

// Build the grid over the range [lo_j, hi_j] of each non-periodic axis (periodic axes: the whole
// period; bounded ends within 7h of the range: extended to the bound, reflected); false if it
// would have more than cap cells.
bool make_grid(const std::vector<double>& lo_in, const std::vector<double>& hi_in, const std::vector<ZAxis>& ax, double h,
               double per_h, double cap, Grid& g) {
  g = Grid{};
  g.d = int(ax.size());
  double cells = 1;
  for (int j = 0; j < g.d; ++j) {
    const ZAxis& a = ax[std::size_t(j)];
    const double target = h / per_h;
    if (a.kind == Axis::Kind::periodic) {
      const int M = std::max(4, int(std::ceil(a.period() / target)));
      g.M.push_back(M); g.origin.push_back(a.lo); g.delta.push_back(a.period() / M);
      g.refl_lo.push_back(false); g.refl_hi.push_back(false); g.periodic.push_back(true);
    } else {
      double lo = lo_in[std::size_t(j)], hi = hi_in[std::size_t(j)];
      bool rl = false, rh = false;
      if (a.kind == Axis::Kind::bounded && std::isfinite(a.lo) && lo - a.lo < kCut * h) { lo = a.lo; rl = true; }
      if (a.kind == Axis::Kind::bounded && std::isfinite(a.hi) && a.hi - hi < kCut * h) { hi = a.hi; rh = true; }
      const int M = std::max(2, int(std::ceil((hi - lo) / target)) + 1);
      g.M.push_back(M); g.origin.push_back(lo); g.delta.push_back((hi - lo) / (M - 1));
      g.refl_lo.push_back(rl); g.refl_hi.push_back(rh); g.periodic.push_back(false);
    }
    cells *= g.M.back();
  }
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

// Grid spacing h/5, else h/3, else h/2 (per whitened axis) over the range [lo, hi] within the cap.
bool choose_grid(const std::vector<double>& lo, const std::vector<double>& hi, const std::vector<ZAxis>& ax, double h,
                 double cap, Grid& g) {
  for (double per_h : kEvalPerH)
    if (make_grid(lo, hi, ax, h, per_h, cap, g)) return true;
  return false;
}

// Sum of the grid kernel over the binned source rows (all, or those with src_in[i]) at the query
// rows (all, or those with q_in[i]; the others get 0): linear binning, separable convolution,
// multilinear interpolation on the grid g.
std::vector<double> grid_sums(const Samples& S, const Samples& Q, double h, const Grid& g, const std::vector<char>& src_in,
                              const std::vector<char>& q_in) {
  std::vector<double> data(g.cells, 0.0);
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (src_in.empty() || src_in[std::size_t(i)])
      stencil(g, &S(i, 0), S.outerStride(), [&](std::size_t idx, double w) { data[idx] += w; });
  for (int j = 0; j < g.d; ++j) convolve_axis(g, j, h, data);
  std::vector<double> v(std::size_t(Q.rows()), 0.0);
  for (Eigen::Index i = 0; i < Q.rows(); ++i)
    if (q_in.empty() || q_in[std::size_t(i)])
      stencil(g, &Q(i, 0), Q.outerStride(), [&](std::size_t idx, double w) { v[std::size_t(i)] += w * data[idx]; });
  return v;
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
  // axis: the coordinate the images are sorted by, whose 7h slab a query scans
  ExactDensity(const Samples& S, const std::vector<ZAxis>& ax, double h, int axis = 0)
      : h_(h), d_(int(S.cols())), axis_(axis), n_(S.rows()) {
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
    for (std::size_t r = 0; r < np; ++r) key[r] = {pts[r * D + std::size_t(axis_)], r};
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
  // sum_i K_h(q - x_i) over the source rows and their images, leaving out row `self` (-1: none):
  // the tail part of a binned core estimate
  double kernel_sum(const double* q, Eigen::Index self) const {
    double s, near2;
    slab_sum(q, self, s, near2);
    return std::exp(lognorm_) * s;
  }
  // ln fhat(q), leaving out all images of source row `self` (-1: none).
  double log_density(const double* q, Eigen::Index self) const {
    double s, near2;
    slab_sum(q, self, s, near2);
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
  // unnormalised kernel sum s of the 7h slab around q (no self) and the nearest squared distance
  void slab_sum(const double* q, Eigen::Index self, double& s, double& near2) const {
    const double R = kCut * h_, R2 = R * R, inv2h2 = 0.5 / (h_ * h_);
    const std::vector<double>& x0 = xs_[std::size_t(axis_)];
    const std::size_t lo = std::size_t(std::lower_bound(x0.begin(), x0.end(), q[axis_] - R) - x0.begin());
    const std::size_t hi = std::size_t(std::upper_bound(x0.begin(), x0.end(), q[axis_] + R) - x0.begin());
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
    kernel_sum_nearest(d2.data(), w.data(), m, R2, inv2h2, s, near2);
  }

  double h_;
  int d_, axis_;
  Eigen::Index n_;
  std::vector<Eigen::Index> owner_;
  std::vector<std::vector<double>> xs_;           // images by axis, sorted by coordinate axis_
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
// slab_axis non-empty: query queries[k] scans its slab on axis slab_axis[k] (one sorted set of
// images per axis used; the queries of each axis summed in turn).
template <class Self>
double exact_sum(const Samples& S, const Samples& Q, const std::vector<Eigen::Index>& queries, const std::vector<ZAxis>& ax,
                 double h, Self&& self, std::size_t& isolated, const std::vector<int>& slab_axis = {}) {
  if (queries.empty()) return 0;
  // adds ln fhat at the queries qs to s (one running sum, in query order)
  auto add = [&](auto& ex, const std::vector<Eigen::Index>& qs, double& s) {
    for (Eigen::Index i : qs) {
      const Eigen::VectorXd qi = Q.row(i).transpose();
      s += ex.log_density(qi.data(), self(i));
    }
    isolated += ex.isolated();
  };
  double s = 0;
  const bool open = std::all_of(ax.begin(), ax.end(), [](const ZAxis& a) { return a.kind == Axis::Kind::open; });
  if (open && double(queries.size()) < 2 * std::log2(double(std::max<Eigen::Index>(S.rows(), 2)))) {
    DirectDensity ex(S, h);
    add(ex, queries, s);
    return s;
  }
  if (slab_axis.empty()) {
    const ExactDensity ex(S, ax, h);
    add(ex, queries, s);
    return s;
  }
  for (int j = 0; j < int(S.cols()); ++j) {
    std::vector<Eigen::Index> mine;
    for (std::size_t k = 0; k < queries.size(); ++k)
      if (slab_axis[k] == j) mine.push_back(queries[k]);
    if (mine.empty()) continue;
    const ExactDensity ex(S, ax, h, j);
    add(ex, mine, s);
  }
  return s;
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

// ---------------------------------------------------------------- binned evaluation, core + tails
// The axis on which row i of X lies farthest outside the box [lo, hi] (0 inside it).
int farthest_out(const Samples& X, Eigen::Index i, const std::vector<ZAxis>& ax, const std::vector<double>& lo,
                 const std::vector<double>& hi) {
  int out = 0;
  double far = 0;
  for (std::size_t j = 0; j < ax.size(); ++j) {
    if (ax[j].kind == Axis::Kind::periodic) continue;
    const double v = X(i, Eigen::Index(j)), e = std::max(lo[j] - v, v - hi[j]);
    if (e > far) { far = e; out = int(j); }
  }
  return out;
}

// The binned part of a density evaluation at the query rows Q from the source rows S.
struct BinnedEval {
  std::vector<double> f;           // per query: sum of the kernel over all sources / n_src (empty: no grid)
  Grid g;
  std::vector<char> src_in, q_in;  // core + tails: source binned, query on the grid (empty: all)
  std::size_t tail = 0;            // source rows outside the core, summed exactly
  std::vector<double> lo, hi;      // core + tails: the core box (non-periodic axes)
  bool binned_source(Eigen::Index i) const { return src_in.empty() || src_in[std::size_t(i)]; }
  bool on_grid(Eigen::Index i) const { return q_in.empty() || q_in[std::size_t(i)]; }
  // the axis on which row i of X lies farthest outside the core box (0 inside it)
  int farthest_out(const Samples& X, Eigen::Index i, const std::vector<ZAxis>& ax) const {
    return kde_impl::farthest_out(X, i, ax, lo, hi);
  }
  // the exact sums' slab axes of the listed queries: on a core grid, the axis each lies farthest
  // out on (its slab there holds few rows), else none (axis 0 for all, as before)
  std::vector<int> slab_axes(const Samples& Q, const std::vector<Eigen::Index>& queries, const std::vector<ZAxis>& ax) const {
    if (tail == 0) return {};
    std::vector<int> out(queries.size());
    for (std::size_t k = 0; k < queries.size(); ++k) out[k] = farthest_out(Q, queries[k], ax);
    return out;
  }
};

// Rows of X whose non-periodic coordinates all lie in [lo_j, hi_j]; their number in count.
std::vector<char> inside(const Samples& X, const std::vector<ZAxis>& ax, const std::vector<double>& lo,
                         const std::vector<double>& hi, std::size_t& count) {
  std::vector<char> in(std::size_t(X.rows()), 1);
  count = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (std::size_t j = 0; j < ax.size(); ++j)
      if (ax[j].kind != Axis::Kind::periodic && !(X(i, Eigen::Index(j)) >= lo[j] && X(i, Eigen::Index(j)) <= hi[j])) {
        in[std::size_t(i)] = 0;
        break;
      }
    count += std::size_t(in[std::size_t(i)]);
  }
  return in;
}

// Rows of the sorted first coordinates x0 within R of q0 (on a periodic first axis: of its
// periodic copies too): the slab an exact sum scans, for the cost model.
double slab_rows(const std::vector<double>& x0, double q0, double R, const ZAxis& a) {
  auto count = [&](double c) {
    return double(std::upper_bound(x0.begin(), x0.end(), c + R) - std::lower_bound(x0.begin(), x0.end(), c - R));
  };
  if (a.kind != Axis::Kind::periodic) return count(q0);
  const double L = a.period();
  if (2 * R >= L) return double(x0.size());
  const double c = numeric::wrap(q0, a.lo, L);
  return count(c - L) + count(c) + count(c + L);
}

// The cost model of choose_core (kNsEvalPair, kNsConvTap): the exact path's pairs (query, row of
// its axis-0 slab) against the core grid's d convolutions (cells x kernel taps) plus the exact
// pairs it keeps, counted as binned_density and the callers scan them: at a query on the grid the
// tail rows in its slab of each tail group (grouped and sorted by the axis they lie farthest out
// on), at the others all rows in the slab of the axis they lie farthest out on.  Taken for a
// predicted saving of kCoreMinGain or more (the model is rough), and only where the exact sums
// cost more than kMinExactNs: the saving is small there, and small samples keep the exact path's
// values (binning errors average out only over many points).  sx: the sorted columns of S.
bool cheaper(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h, const Grid& g,
             const std::vector<char>& src_in, const std::vector<char>& q_in, const std::vector<double>& lo,
             const std::vector<double>& hi, const std::vector<const std::vector<double>*>& sx) {
  const double R = kCut * h;
  const std::size_t d = ax.size();
  std::vector<std::vector<double>> tx(d);  // the tail groups' coordinates on their own axis
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (!src_in[std::size_t(i)]) {
      const int a = farthest_out(S, i, ax, lo, hi);
      tx[std::size_t(a)].push_back(S(i, a));
    }
  for (auto& t : tx) std::sort(t.begin(), t.end());
  double exact_pairs = 0, core_pairs = 0, taps = 0;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    exact_pairs += slab_rows(*sx[0], Q(i, 0), R, ax[0]);
    if (q_in[std::size_t(i)]) {
      for (std::size_t j = 0; j < d; ++j)
        if (!tx[j].empty()) core_pairs += slab_rows(tx[j], Q(i, Eigen::Index(j)), R, ax[j]);
    } else {
      const int a = farthest_out(Q, i, ax, lo, hi);
      core_pairs += slab_rows(*sx[std::size_t(a)], Q(i, a), R, ax[std::size_t(a)]);
    }
  }
  for (std::size_t j = 0; j < d; ++j) taps += double(g.cells) * (2 * std::ceil(R / g.delta[j]) + 1);
  const double exact_ns = kNsEvalPair * exact_pairs;
  return exact_ns > kMinExactNs && kCoreMinGain * (kNsConvTap * taps + kNsEvalPair * core_pairs) < exact_ns;
}

// Core + tails, for samples whose bounding box would exceed the cell cap (heavy tails): the central
// box between the t/2 and 1 - t/2 quantiles of each non-periodic axis (sources and queries pooled;
// periodic axes keep their period; bounded ends within 7h of the box are reached and reflected as
// in make_grid) is binned.  The density at a query inside the box is the binned sum over the
// sources inside plus the exact sum over the others (the tails, with their images); queries
// outside take the exact path over all sources (their slab on the axis they lie farthest out on,
// BinnedEval::slab_axes).  Accuracy first: the finest of the kEvalPerH
// spacings at which a box with t <= kCoreMaxTrim fits the cap, with the smallest such t (bisected
// on the rows trimmed from each end), if the cost model says it is cheaper than the exact path
// (else the next spacing; forced: no cost test).  An empty core is never taken (the exact path),
// nor a joint of more than kCoreMaxDim axes unless forced.
bool choose_core(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h, double cap, bool forced,
                 BinnedEval& b) {
  const std::size_t d = ax.size();
  if (!forced && d > kCoreMaxDim) return false;
  const bool same = &S == &Q;
  std::vector<std::vector<double>> sorted(d);
  for (std::size_t j = 0; j < d; ++j) {
    if (ax[j].kind == Axis::Kind::periodic) continue;
    std::vector<double>& v = sorted[j];
    v.assign(S.col(Eigen::Index(j)).begin(), S.col(Eigen::Index(j)).end());
    if (!same) v.insert(v.end(), Q.col(Eigen::Index(j)).begin(), Q.col(Eigen::Index(j)).end());
    std::sort(v.begin(), v.end());
  }
  const std::size_t n = std::size_t(S.rows() + (same ? 0 : Q.rows()));  // pooled rows per axis
  // the sorted columns of S for the cost model (those of the loo sample: the pooled ones above)
  std::vector<std::vector<double>> own(d);
  std::vector<const std::vector<double>*> sx(d);
  if (!forced)
    for (std::size_t j = 0; j < d; ++j) {
      if (same && ax[j].kind != Axis::Kind::periodic) { sx[j] = &sorted[j]; continue; }
      own[j].assign(S.col(Eigen::Index(j)).begin(), S.col(Eigen::Index(j)).end());
      std::sort(own[j].begin(), own[j].end());
      sx[j] = &own[j];
    }
  // box trimming k rows from each end of every non-periodic axis (k = 0: the bounding box)
  auto box = [&](std::size_t k, std::vector<double>& lo, std::vector<double>& hi) {
    lo.assign(d, 0.0);
    hi.assign(d, 0.0);
    for (std::size_t j = 0; j < d; ++j)
      if (ax[j].kind != Axis::Kind::periodic) { lo[j] = sorted[j][k]; hi[j] = sorted[j][sorted[j].size() - 1 - k]; }
  };
  std::vector<double> lo, hi;
  for (double per_h : kEvalPerH) {
    // the cells fall as k grows: bisect for the smallest k whose grid fits (k = 0 does not)
    std::size_t bad = 0, good = std::size_t(0.5 * kCoreMaxTrim * double(n > 0 ? n - 1 : 0));
    Grid g;
    box(good, lo, hi);
    if (good == 0 || !make_grid(lo, hi, ax, h, per_h, cap, g)) continue;
    while (good - bad > 1) {
      const std::size_t mid = bad + (good - bad) / 2;
      box(mid, lo, hi);
      (make_grid(lo, hi, ax, h, per_h, cap, g) ? good : bad) = mid;
    }
    box(good, lo, hi);
    make_grid(lo, hi, ax, h, per_h, cap, g);
    for (std::size_t j = 0; j < d; ++j) {  // a reflected end takes the bound into the core
      if (g.refl_lo[j]) lo[j] = ax[j].lo;
      if (g.refl_hi[j]) hi[j] = ax[j].hi;
    }
    std::size_t n_src = 0, n_q = 0;
    std::vector<char> src_in = inside(S, ax, lo, hi, n_src);
    std::vector<char> q_in = same ? src_in : inside(Q, ax, lo, hi, n_q);
    if (same) n_q = n_src;
    if (n_src == 0 || n_q == 0) continue;  // nothing to bin at this spacing
    if (!forced && !cheaper(S, Q, ax, h, g, src_in, q_in, lo, hi, sx)) continue;  // a coarser spacing may pay
    b.g = std::move(g);
    b.src_in = std::move(src_in);
    b.q_in = std::move(q_in);
    b.tail = std::size_t(S.rows()) - n_src;
    b.lo = lo;
    b.hi = hi;
    return true;
  }
  return false;
}

// f at the query rows from the source rows (normalised by n_src): on the grid over the whole
// sample if it fits the cell cap, else on the core grid plus the tails' exact sums (choose_core;
// self(i): the source row left out of the tail sum at query i, -1 none).  Empty f: exact path.
BinnedEval binned_density(const Samples& S, const Samples& Q, const std::vector<ZAxis>& ax, double h, const KdeOptions& opt,
                          const std::function<Eigen::Index(Eigen::Index)>& self) {
  BinnedEval b;
  const std::size_t d = ax.size();
  const double cap = cell_cap(S, Q, opt.max_cells);
  std::vector<double> lo(d), hi(d);
  for (std::size_t j = 0; j < d; ++j) {
    lo[j] = std::min(S.col(Eigen::Index(j)).minCoeff(), Q.col(Eigen::Index(j)).minCoeff());
    hi[j] = std::max(S.col(Eigen::Index(j)).maxCoeff(), Q.col(Eigen::Index(j)).maxCoeff());
  }
  const bool full = choose_grid(lo, hi, ax, h, cap, b.g);
  if (!full && !choose_core(S, Q, ax, h, cap, opt.eval == KdeOptions::Eval::binned, b)) return b;
  b.f = grid_sums(S, Q, h, b.g, b.src_in, b.q_in);
  // the tail rows by the axis they lie farthest out on, each group sorted by that axis: a query in
  // the core meets a group only near that face of the box, so its slabs there hold few rows
  std::vector<std::vector<Eigen::Index>> group(d);
  std::vector<Eigen::Index> tail_of(b.tail > 0 ? std::size_t(S.rows()) : 0, -1);  // index in its group
  std::vector<int> group_of(tail_of.size(), -1);                                 // its group (axis)
  for (Eigen::Index i = 0; i < S.rows() && b.tail > 0; ++i)
    if (!b.src_in[std::size_t(i)]) {
      const int a = b.farthest_out(S, i, ax);
      auto& gj = group[std::size_t(a)];
      tail_of[std::size_t(i)] = Eigen::Index(gj.size());
      group_of[std::size_t(i)] = a;
      gj.push_back(i);
    }
  for (std::size_t j = 0; j < d; ++j) {
    if (group[j].empty()) continue;
    Samples T(Eigen::Index(group[j].size()), S.cols());
    for (std::size_t t = 0; t < group[j].size(); ++t) T.row(Eigen::Index(t)) = S.row(group[j][t]);
    const ExactDensity tails(T, ax, h, int(j));
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      if (!b.on_grid(i)) continue;
      const Eigen::VectorXd qi = Q.row(i).transpose();
      const Eigen::Index me = self(i);
      const bool mine = me >= 0 && group_of[std::size_t(me)] == int(j);
      b.f[std::size_t(i)] += tails.kernel_sum(qi.data(), mine ? tail_of[std::size_t(me)] : -1);
    }
  }
  const double inv_n = 1.0 / double(S.rows());
  for (double& v : b.f) v *= inv_n;
  return b;
}


}  // namespace

// sum_i ln f_{-i}(z_i) over the sample itself.
double sum_log_loo(const Samples& Z, const std::vector<ZAxis>& ax, double h, const KdeOptions& opt, KdeEvalPath& path,
                   std::size_t& fallback, std::size_t& isolated) {
  const Eigen::Index n = Z.rows();
  BinnedEval b;
  if (opt.eval != KdeOptions::Eval::exact) b = binned_density(Z, Z, ax, h, opt, [](Eigen::Index i) { return i; });
  if (b.f.empty() && opt.eval == KdeOptions::Eval::binned) throw EntropyError("KDE: binned grid would be too large");
  const bool binned = !b.f.empty();
  path = {binned, b.tail, binned ? b.g.cells : 0};
  std::unique_ptr<BinnedSelf> self;
  if (binned) self = std::make_unique<BinnedSelf>(b.g, h);
  double s = 0;
  // exact sums: all points, those off the core grid, or those whose own spike dominates the binned value
  std::vector<Eigen::Index> sparse;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (binned && b.on_grid(i)) {
      const double nf = double(n) * b.f[std::size_t(i)];
      // (a tail row's own term is already left out of its exact tail sum)
      const double loo = b.binned_source(i) ? nf - (*self)(&Z(i, 0), Z.outerStride()) : nf;
      if (loo > 0.1 * nf && nf > 0) { s += std::log(loo / double(n - 1)); continue; }
    }
    sparse.push_back(i);
  }
  if (binned) fallback += sparse.size();
  return s + exact_sum(Z, Z, sparse, ax, h, [](Eigen::Index i) { return i; }, isolated, b.slab_axes(Z, sparse, ax));
}

// qself[i] >= 0: p row i is q row qself[i] (p pooled into q^cs): that copy is left out of qhat
// at x_i (leave-one-out in q too), else qhat(x_i) carries the spike K_h(0)/M of x_i itself.
double sum_log_cross(const Samples& ZQ, const Samples& ZP, const std::vector<ZAxis>& ax, double h,
                     const KdeOptions& opt, std::size_t& fallback, std::size_t& isolated,
                     const std::vector<Eigen::Index>& qself) {
  const auto me_of = [&qself](Eigen::Index i) { return qself[std::size_t(i)]; };
  BinnedEval b;
  if (opt.eval != KdeOptions::Eval::exact) b = binned_density(ZQ, ZP, ax, h, opt, me_of);
  const bool binned = !b.f.empty();
  std::unique_ptr<BinnedSelf> self;
  if (binned) self = std::make_unique<BinnedSelf>(b.g, h);
  double s = 0;
  const double M = double(ZQ.rows());
  const double floor_f = 1e-3 * phi(0) / std::pow(h, double(ZP.cols())) / M;
  // exact sums: all points, those off the core grid, or those where the binned qhat is too small to trust
  std::vector<Eigen::Index> sparse;
  for (Eigen::Index i = 0; i < ZP.rows(); ++i) {
    const Eigen::Index me = qself[std::size_t(i)];
    if (binned && b.on_grid(i)) {
      double fi = b.f[std::size_t(i)];
      // a binned copy leaves the grid sum here; a tail copy was left out of the exact tail sum
      if (me >= 0) fi = (M * fi - (b.binned_source(me) ? (*self)(&ZP(i, 0), ZP.outerStride()) : 0.0)) / (M - 1);
      if (fi > floor_f) { s += std::log(fi); continue; }
    }
    sparse.push_back(i);
  }
  if (binned) fallback += sparse.size();
  return s + exact_sum(ZQ, ZP, sparse, ax, h, me_of, isolated, b.slab_axes(ZP, sparse, ax));
}

}  // namespace gran::entropy::kde_impl

#include "entropy/knn.hpp"

#include "numeric/periodic.hpp"

#include "entropy/kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

namespace gran::entropy {
namespace {

void check_box(const Samples& X, const Box& box, const char* who) {
  if (box.dim() != std::size_t(X.cols())) {
    std::ostringstream m;
    m << who << ": box has " << box.dim() << " axes, sample has " << X.cols() << " columns";
    throw EntropyError(m.str());
  }
  for (std::size_t j = 0; j < box.dim(); ++j)
    if (box.axes[j].kind == Axis::Kind::periodic && !(box.axes[j].length() > 0 && std::isfinite(box.axes[j].length())))
      throw EntropyError(std::string(who) + ": periodic axis needs a finite period (lo, hi)");
}

// Sample wrapped into [lo, hi) on periodic axes, plus images at +-period (3^p copies).
Samples with_images(const Samples& Z, const Box& zbox, std::size_t& n_orig) {
  n_orig = std::size_t(Z.rows());
  Samples A = Z;
  for (std::size_t j = 0; j < zbox.dim(); ++j) {
    const auto& a = zbox.axes[j];
    if (a.kind != Axis::Kind::periodic) continue;
    const double L = a.length();
    for (Eigen::Index i = 0; i < A.rows(); ++i) A(i, j) = numeric::wrap(A(i, j), a.lo, L);
    Samples B(A.rows() * 3, A.cols());
    B << A, A, A;
    B.block(A.rows(), j, A.rows(), 1).array() += L;
    B.block(2 * A.rows(), j, A.rows(), 1).array() -= L;
    A = B;
  }
  return A;
}

Box scaled_box(const Box& box, const Whitening& w) {
  Box z = box;
  for (std::size_t j = 0; j < box.dim(); ++j) {
    const double s = w.L(Eigen::Index(j), Eigen::Index(j));
    z.axes[j].lo = (box.axes[j].lo - w.mean(Eigen::Index(j))) / s;
    z.axes[j].hi = (box.axes[j].hi - w.mean(Eigen::Index(j))) / s;
  }
  return z;
}

// d = 1: the nearest points of a value by walking outwards from its place in a sorted copy; gives
// the kd-tree's squared distances, ascending (same arithmetic: the difference, squared)
struct Sorted1D {
  std::vector<double> v;
  // (radix_sort: the values std::sort gives; equal values' order changes no distance or count)
  explicit Sorted1D(const Samples& A) : v(A.data(), A.data() + A.rows()) { radix_sort(v); }
  // the `count` smallest squared distances from x, ascending, into d2; returns how many there are
  std::size_t nearest(double x, std::size_t count, double* d2) const {
    const std::ptrdiff_t N = std::ptrdiff_t(v.size());
    std::ptrdiff_t r = std::lower_bound(v.begin(), v.end(), x) - v.begin(), l = r - 1;
    std::size_t got = 0;
    while (got < count && (l >= 0 || r < N)) {
      const double dl = l >= 0 ? x - v[std::size_t(l)] : INFINITY, dr = r < N ? v[std::size_t(r)] - x : INFINITY;
      if (dl <= dr) { d2[got++] = dl * dl; --l; }
      else { d2[got++] = dr * dr; ++r; }
    }
    return got;
  }
  std::size_t equal(double x) const {
    const auto e = std::equal_range(v.begin(), v.end(), x);
    return std::size_t(e.second - e.first);
  }
};

// Squared distance to the k-th nearest row of A, by the sorted copy (d = 1) or a kd-tree: from a
// point (nothing left out: nu_k, and rho_k when A holds the other specimens only), or from row i
// of A itself with that row left out (rho_k of one sample).
class KthNeighbour {
 public:
  KthNeighbour(const Samples& A, std::size_t k, bool sorted) : k_(k), rows_(std::size_t(A.rows())), idx_(k + 1), d2_(k + 1) {
    if (sorted) s1_ = std::make_unique<Sorted1D>(A);
    else tree_ = std::make_unique<detail::KdTree>(A);
  }
  double of_point(const double* x) {
    if (rows_ < k_) throw EntropyError("kNN: fewer than k rows to search");
    if (s1_) s1_->nearest(x[0], k_, d2_.data());
    else tree_->knn(x, k_, idx_.data(), d2_.data());
    return d2_[k_ - 1];
  }
  double of_row(const Samples& A, std::size_t i) {
    if (s1_) {
      // the first distance is the point's own (0; no ties), the k-th other is next
      if (s1_->nearest(A(Eigen::Index(i), 0), k_ + 1, d2_.data()) < k_ + 1) throw EntropyError("kNN: fewer than k + 1 points");
      return d2_[k_];
    }
    tree_->knn(tree_->point(i), k_ + 1, idx_.data(), d2_.data());
    double dk2 = 0;
    std::size_t found = 0;  // skip self (index i; distance 0)
    for (std::size_t q = 0; q < k_ + 1 && found < k_; ++q) {
      if (idx_[q] == i) continue;
      dk2 = d2_[q];
      ++found;
    }
    return dk2;
  }
  const double* point(std::size_t i) const { return tree_->point(i); }

 private:
  std::size_t k_, rows_;
  std::unique_ptr<Sorted1D> s1_;
  std::unique_ptr<detail::KdTree> tree_;
  std::vector<std::uint32_t> idx_;
  std::vector<double> d2_;
};

// Rows of Z whose label is not g, with periodic images; and their count before the images.
Samples others(const Samples& Z, const std::vector<std::uint32_t>& lab, std::uint32_t g, const Box& zbox, std::size_t& n) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < Z.rows(); ++i)
    if (lab[std::size_t(i)] != g) keep.push_back(i);
  Samples S(Eigen::Index(keep.size()), Z.cols());
  for (std::size_t r = 0; r < keep.size(); ++r) S.row(Eigen::Index(r)) = Z.row(keep[r]);
  return with_images(S, zbox, n);
}

void check_groups(const Samples& X, const std::vector<std::uint32_t>& g, const char* who) {
  if (g.size() != std::size_t(X.rows())) throw EntropyError(std::string(who) + ": one group label per row needed");
  for (std::uint32_t v : g)
    if (v != g[0]) return;
  throw EntropyError(std::string(who) + ": leave-group-out needs at least 2 groups (specimens)");
}

// Wrapped query points (periodic axes into [lo, hi)), one row each.
Samples wrapped(const Samples& Z, const Box& zbox) {
  Samples W = Z;
  for (std::size_t j = 0; j < zbox.dim(); ++j) {
    const auto& a = zbox.axes[j];
    if (a.kind != Axis::Kind::periodic) continue;
    const double L = a.length();
    for (Eigen::Index i = 0; i < W.rows(); ++i) W(i, Eigen::Index(j)) = numeric::wrap(W(i, Eigen::Index(j)), a.lo, L);
  }
  return W;
}


// The checks every kNN estimator makes of its sample p (in this order, so the first failing check
// names the problem), and of q for the KL.
void check_p(const Samples& X, const Box& box, const KnnOptions& opt, const char* who) {
  check_box(X, box, who);
  check_finite(X, who, std::size_t(std::max(opt.k, 1)) + 2);
  refuse_integer(X, who);
  refuse_degenerate(X, who, opt.rows_distinct);
}

void check_p_q(const Samples& X, const Samples& Y, const Box& box, const KnnOptions& opt, const char* who) {
  check_box(X, box, who);
  if (X.cols() != Y.cols()) throw EntropyError(std::string(who) + ": p and q have different dimensions");
  check_finite(X, who, std::size_t(opt.k) + 2);
  check_finite(Y, "kNN KL reference q", std::size_t(opt.k) + 2);
  refuse_integer(X, who);
  refuse_degenerate(X, who, opt.rows_distinct);
}

// p's whitening (Mahalanobis map; identity with log_det 0 when switched off).
Whitening whitening_of(const Samples& X, const Box& box, const KnnOptions& opt, const char* who) {
  Whitening w = whitening(X, !box.any_constrained() && opt.whiten, who);
  if (!opt.whiten) {
    const Eigen::Index d = X.cols();
    w.L.setIdentity(d, d); w.mean.setZero(d); w.log_det = 0;
  }
  return w;
}

// What rho_k depends on besides the sample and the box: k, the search, the whitening and (leave-
// specimen-out) the labels
std::vector<double> rho_key(const KnnOptions& opt, const std::vector<std::uint32_t>* groups) {
  std::vector<double> key{double(opt.k), double(opt.whiten), double(opt.tree_1d), groups ? 1.0 : 0.0};
  if (groups) key.insert(key.end(), groups->begin(), groups->end());
  return key;
}

std::shared_ptr<const std::vector<double>> cached_rho(const Samples& X, const Box& box, const KnnOptions& opt,
                                                      const std::vector<std::uint32_t>* groups) {
  return opt.rho_cache ? opt.rho_cache->get(X, box, rho_key(opt, groups)) : nullptr;
}

void keep_rho(const Samples& X, const Box& box, const KnnOptions& opt, const std::vector<std::uint32_t>* groups,
              std::vector<double>&& rho2) {
  if (opt.rho_cache) opt.rho_cache->put(X, box, rho_key(opt, groups), std::make_shared<const std::vector<double>>(std::move(rho2)));
}

}  // namespace

KnnResult knn_entropy(const Samples& X, const Box& box, const KnnOptions& opt, const std::vector<std::uint32_t>& groups) {
  const char* who = "kNN entropy (leave-specimen-out)";
  check_p(X, box, opt, who);
  check_groups(X, groups, who);
  const int d = int(X.cols());
  const std::size_t n = std::size_t(X.rows()), k = std::size_t(opt.k);
  const Whitening w = whitening_of(X, box, opt, who);
  const Samples Z = w.apply(X);
  const Box zbox = scaled_box(box, w);
  const Samples Q = wrapped(Z, zbox);
  std::vector<std::uint32_t> labels(groups);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  double sum = 0;
  std::vector<double> rho2(opt.rho_cache ? n : 0);
  for (std::uint32_t g : labels) {
    std::size_t n_other = 0;
    const Samples A = others(Z, groups, g, zbox, n_other);
    if (n_other <= k) throw EntropyError(std::string(who) + ": fewer than k + 1 rows outside a specimen");
    KthNeighbour kth(A, k, d == 1 && !opt.tree_1d);
    const double c = digamma(double(n_other) + 1);
    for (std::size_t i = 0; i < n; ++i) {
      if (groups[i] != g) continue;
      const Eigen::RowVectorXd x = Q.row(Eigen::Index(i));
      const double dk2 = kth.of_point(x.data());
      if (!(dk2 > 0)) throw EntropyError(std::string(who) + ": zero k-NN distance (a row repeated in another specimen)");
      sum += c + 0.5 * d * std::log(dk2);
      if (opt.rho_cache) rho2[i] = dk2;
    }
  }
  keep_rho(X, box, opt, &groups, std::move(rho2));
  KnnResult r;
  r.n = n; r.k = opt.k;
  r.value = sum / double(n) - digamma(double(k)) + log_unit_ball_volume(d) + w.log_det;
  return r;
}

KnnResult wkv_kl(const Samples& X, const Samples& Y, const Box& box, const KnnOptions& opt,
                 const std::vector<std::uint32_t>& gx, const std::vector<std::uint32_t>& gy) {
  const char* who = "kNN KL (Wang-Kulkarni-Verdu, leave-specimen-out)";
  check_p_q(X, Y, box, opt, who);
  check_groups(X, gx, who);
  if (gy.size() != std::size_t(Y.rows())) throw EntropyError(std::string(who) + ": one group label per q row needed");
  const int d = int(X.cols());
  const std::size_t n = std::size_t(X.rows()), k = std::size_t(opt.k);
  const Whitening w = whitening_of(X, box, opt, who);
  const Samples ZX = w.apply(X), ZY = w.apply(Y);
  const Box zbox = scaled_box(box, w);
  const Samples QX = wrapped(ZX, zbox);
  std::vector<std::uint32_t> labels(gx);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  const bool sorted = d == 1 && !opt.tree_1d;
  const auto kept = cached_rho(X, box, opt, &gx);  // knn_entropy's rho_k^2 of this sample
  double sum = 0;
  for (std::uint32_t g : labels) {
    std::size_t n_other = 0, m_other = 0;
    Samples AX;
    if (kept) n_other = std::size_t(std::count_if(gx.begin(), gx.end(), [g](std::uint32_t v) { return v != g; }));
    else AX = others(ZX, gx, g, zbox, n_other);
    const Samples AY = others(ZY, gy, g, zbox, m_other);
    if (n_other < k || m_other < k) throw EntropyError(std::string(who) + ": fewer than k rows of p or q outside a specimen");
    std::unique_ptr<KthNeighbour> rho;
    if (!kept) rho = std::make_unique<KthNeighbour>(AX, k, sorted);
    KthNeighbour nu(AY, k, sorted);
    const double c = std::log(double(m_other) / double(n_other));
    for (std::size_t i = 0; i < n; ++i) {
      if (gx[i] != g) continue;
      const Eigen::RowVectorXd x = QX.row(Eigen::Index(i));
      const double r2 = kept ? (*kept)[i] : rho->of_point(x.data()), v2 = nu.of_point(x.data());
      if (!(r2 > 0) || !(v2 > 0)) throw EntropyError(std::string(who) + ": zero k-NN distance (a row repeated in another specimen)");
      sum += 0.5 * d * (std::log(v2) - std::log(r2)) + c;
    }
  }
  KnnResult r;
  r.n = n; r.m = std::size_t(Y.rows()); r.k = opt.k;
  r.value = sum / double(n);
  return r;
}

KnnResult knn_entropy(const Samples& X, const Box& box, const KnnOptions& opt) {
  const char* who = "kNN entropy";
  check_p(X, box, opt, who);
  const int d = int(X.cols());
  const std::size_t n = std::size_t(X.rows());
  const Whitening w = whitening_of(X, box, opt, who);
  const Samples Z = w.apply(X);
  const Box zbox = scaled_box(box, w);
  std::size_t n0 = 0;
  const Samples A = with_images(Z, zbox, n0);
  const std::size_t k = std::size_t(opt.k);
  double sum_log = 0;
  KthNeighbour kth(A, k, d == 1 && !opt.tree_1d);
  std::vector<double> rho2(opt.rho_cache ? n : 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double dk2 = kth.of_row(A, i);
    if (!(dk2 > 0)) throw EntropyError("kNN entropy: zero k-NN distance after whitening (near-tied data)");
    sum_log += 0.5 * std::log(dk2);
    if (opt.rho_cache) rho2[i] = dk2;
  }
  keep_rho(X, box, opt, nullptr, std::move(rho2));
  KnnResult r;
  r.n = n; r.k = opt.k;
  r.value = digamma(double(n)) - digamma(double(k)) + log_unit_ball_volume(d) + d * sum_log / double(n) + w.log_det;
  return r;
}

KnnResult wkv_kl(const Samples& X, const Samples& Y, const Box& box, const KnnOptions& opt) {
  const char* who = "kNN KL (Wang-Kulkarni-Verdu)";
  check_p_q(X, Y, box, opt, who);
  const int d = int(X.cols());
  const std::size_t n = std::size_t(X.rows()), m = std::size_t(Y.rows());
  const Whitening w = whitening_of(X, box, opt, who);
  const Samples ZX = w.apply(X), ZY = w.apply(Y);
  const Box zbox = scaled_box(box, w);
  std::size_t n0 = 0, m0 = 0;
  const Samples AX = with_images(ZX, zbox, n0), AY = with_images(ZY, zbox, m0);
  const std::size_t k = std::size_t(opt.k);
  const bool sorted = d == 1 && !opt.tree_1d;
  const auto kept = cached_rho(X, box, opt, nullptr);  // knn_entropy's rho_k^2 of this sample
  std::unique_ptr<KthNeighbour> rho;  // p's own k-th neighbour (when not kept)
  if (!kept) rho = std::make_unique<KthNeighbour>(AX, k, sorted);
  std::unique_ptr<Sorted1D> sy;
  std::unique_ptr<detail::KdTree> ty;
  if (sorted) sy = std::make_unique<Sorted1D>(AY);
  else ty = std::make_unique<detail::KdTree>(AY);
  // q neighbours (tree): ask for extra in case of exact coincidences with p points.
  std::size_t kq = std::min<std::size_t>(AY.rows(), k + 8);
  std::vector<std::uint32_t> idx(std::max(kq, k + 1));
  std::vector<double> d2(idx.size());
  double s = 0, s_logm = 0;
  KnnResult r;
  r.n = n; r.m = m; r.k = opt.k;
  std::vector<double> xrow(static_cast<std::size_t>(d));
  for (std::size_t i = 0; i < n; ++i) {
    const double rho2 = kept ? (*kept)[i] : rho->of_row(AX, i);
    double nu2 = 0;
    std::size_t coinc = 0;  // q points that are this p point (p pooled into q^cs)
    if (sorted) {
      const double x = AX(Eigen::Index(i), 0);
      coinc = sy->equal(x);
      if (coinc + k > std::size_t(AY.rows())) throw EntropyError(std::string(who) + ": q has fewer than k points distinct from p's");
      if (d2.size() < coinc + k) d2.resize(coinc + k);
      sy->nearest(x, coinc + k, d2.data());
      nu2 = d2[coinc + k - 1];
    } else {
      for (int j = 0; j < d; ++j) xrow[std::size_t(j)] = AX(Eigen::Index(i), j);  // the tree's copy of row i
      const double* xi = xrow.data();
      std::size_t got = ty->knn(xi, kq, idx.data(), d2.data());
      while (coinc < got && d2[coinc] == 0) ++coinc;
      while (coinc + k > got && got < std::size_t(AY.rows())) {  // many coincidences: widen search
        kq = std::min<std::size_t>(AY.rows(), 2 * kq + k);
        idx.resize(kq); d2.resize(kq);
        got = ty->knn(xi, kq, idx.data(), d2.data());
        coinc = 0;
        while (coinc < got && d2[coinc] == 0) ++coinc;
      }
      if (coinc + k > got) throw EntropyError(std::string(who) + ": q has fewer than k points distinct from p's");
      nu2 = d2[coinc + k - 1];
    }
    r.coincident += coinc;
    s += 0.5 * (std::log(nu2) - std::log(rho2));
    s_logm += std::log(double(m - coinc));
  }
  r.value = d * s / double(n) + s_logm / double(n) - std::log(double(n - 1));
  return r;
}

}  // namespace gran::entropy

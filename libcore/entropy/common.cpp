#include "entropy/common.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <sstream>

namespace gran::entropy {

bool Box::finite() const {
  for (const auto& a : axes)
    if (!std::isfinite(a.lo) || !std::isfinite(a.hi)) return false;
  return true;
}

double Box::log_volume() const {
  double s = 0;
  for (std::size_t j = 0; j < axes.size(); ++j) {
    const auto& a = axes[j];
    if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || !(a.hi > a.lo)) {
      std::ostringstream m;
      m << "phase-space box axis " << j << " is [" << a.lo << ", " << a.hi
        << "]: ln vol(Omega) needs finite lo < hi (give --box)";
      throw EntropyError(m.str());
    }
    s += std::log(a.hi - a.lo);
  }
  return s;
}

bool Box::any_periodic() const {
  return std::any_of(axes.begin(), axes.end(), [](const Axis& a) { return a.kind == Axis::Kind::periodic; });
}
bool Box::any_constrained() const {
  return std::any_of(axes.begin(), axes.end(), [](const Axis& a) { return a.kind != Axis::Kind::open; });
}
Box Box::open(std::size_t d) { Box b; b.axes.resize(d); return b; }

Samples take_rows(const Samples& X, const std::vector<std::size_t>& idx) {
  Samples R(Eigen::Index(idx.size()), X.cols());
  for (Eigen::Index j = 0; j < X.cols(); ++j)  // column by column: Eigen stores columns contiguously
    for (std::size_t r = 0; r < idx.size(); ++r) R(Eigen::Index(r), j) = X(Eigen::Index(idx[r]), j);
  return R;
}

std::size_t count_outside(const Samples& X, const Box& box) {
  std::size_t n = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols() && j < Eigen::Index(box.dim()); ++j)
      if (X(i, j) < box.axes[j].lo || X(i, j) > box.axes[j].hi) { ++n; break; }
  return n;
}

void check_finite(const Samples& X, const char* who, std::size_t min_n) {
  if (X.cols() < 1) throw EntropyError(std::string(who) + ": sample has no columns");
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols(); ++j)
      if (!std::isfinite(X(i, j))) {
        std::ostringstream m;
        m << who << ": non-finite value (" << X(i, j) << ") at row " << i << ", column " << j
          << "; remove or impute it explicitly";
        throw EntropyError(m.str());
      }
  if (std::size_t(X.rows()) < min_n) {
    std::ostringstream m;
    m << who << ": N = " << X.rows() << " observations, this estimator needs at least " << min_n;
    throw EntropyError(m.str());
  }
}

namespace {

// hash of a row's values, -0 folded onto +0 so that equal rows (==) hash alike; splitmix64's
// finaliser per value (all bits mixed: table slots are the low bits)
std::uint64_t row_hash(const Samples& X, Eigen::Index i) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    const double v = X(i, j) == 0 ? 0.0 : X(i, j);
    std::uint64_t z;
    std::memcpy(&z, &v, sizeof z);
    z += h;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    h = z ^ (z >> 31);
  }
  return h;
}

bool rows_equal(const Samples& A, Eigen::Index i, const Samples& B, Eigen::Index j) {
  for (Eigen::Index c = 0; c < A.cols(); ++c)
    if (A(i, c) != B(j, c)) return false;
  return true;
}

// Open-addressing table of the distinct rows of X (linear probing, load <= 1/2): O(N) expected,
// where sorting the rows cost O(N log N) in every continuous estimator's tie check.
class RowTable {
 public:
  explicit RowTable(const Samples& X) : X_(X) {
    std::size_t cap = 16;
    while (cap < 2 * std::size_t(X.rows())) cap *= 2;
    mask_ = cap - 1;
    e_.assign(cap, Entry{});
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const std::uint64_t h = row_hash(X, i);
      std::size_t p = h & mask_;
      while (e_[p].row >= 0 && !(e_[p].hash == h && rows_equal(X, e_[p].row, X, i))) p = (p + 1) & mask_;
      if (e_[p].row < 0) { e_[p].row = i; e_[p].hash = h; }
      ++e_[p].count;
    }
  }
  // the first row of X equal to row i of Y, or -1
  Eigen::Index find(const Samples& Y, Eigen::Index i) const {
    const std::uint64_t h = row_hash(Y, i);
    for (std::size_t p = h & mask_; e_[p].row >= 0; p = (p + 1) & mask_)
      if (e_[p].hash == h && rows_equal(X_, e_[p].row, Y, i)) return e_[p].row;
    return -1;
  }
  template <class F> void each_group(F&& f) const {  // (first row, count) of every distinct row
    for (const Entry& e : e_)
      if (e.row >= 0) f(e.row, e.count);
  }

 private:
  struct Entry { std::uint64_t hash = 0; Eigen::Index row = -1; std::size_t count = 0; };
  const Samples& X_;
  std::size_t mask_ = 0;
  std::vector<Entry> e_;
};

bool row_less(const Samples& X, Eigen::Index a, Eigen::Index b) {
  for (Eigen::Index j = 0; j < X.cols(); ++j)
    if (X(a, j) != X(b, j)) return X(a, j) < X(b, j);
  return false;
}

}  // namespace

TieReport find_ties(const Samples& X) {
  TieReport r;
  Eigen::Index most = -1;  // first row of the largest group (lexicographically smallest among equals)
  RowTable(X).each_group([&](Eigen::Index row, std::size_t g) {
    if (g < 2) return;
    r.n_tied_rows += g;
    if (g > r.largest_group || (g == r.largest_group && row_less(X, row, most))) { r.largest_group = g; most = row; }
  });
  if (most >= 0) r.most_common_value = X(most, 0);
  return r;
}

std::vector<Eigen::Index> match_rows(const Samples& X, const Samples& Y) {
  std::vector<Eigen::Index> m(std::size_t(X.rows()), -1);
  if (X.cols() != Y.cols() || Y.rows() == 0) return m;
  const RowTable t(Y);
  for (Eigen::Index i = 0; i < X.rows(); ++i) m[std::size_t(i)] = t.find(X, i);
  return m;
}

void refuse_ties(const Samples& X, const char* who) {
  const TieReport t = find_ties(X);
  if (t.n_tied_rows == 0) return;
  std::ostringstream m;
  m << who << ": " << t.n_tied_rows << " of " << X.rows()
    << " observations are tied (largest group: " << t.largest_group << " copies, first coordinate "
    << t.most_common_value << "). A tie is an atom of probability where the differential entropy "
    << "is -infinity. Integer (lattice) data: --discrete, or --dequantise W. An atom in continuous "
    << "data (e.g. stuck particles): estimate the tied rows as atoms of mass w_a and the remaining "
    << "rows with a continuous family (h_c, mass w_c); the entropy of the mixture relative to "
    << "counting + Lebesgue measure is H = -sum w_a ln w_a - w_c ln w_c + w_c h_c (ESTIMATORS.md, "
    << "\"Degenerate samples\")";
  throw EntropyError(m.str());
}

void refuse_degenerate(const Samples& X, const char* who, bool rows_distinct) {
  if (!rows_distinct) refuse_ties(X, who);
  if (X.cols() > 1) whitening(X, true, who);  // throws on a constant column or collinear joint
}

namespace {

// ascending doubles -> ascending unsigned integers, and back (bit-exact)
std::uint64_t order_bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b >> 63 ? ~b : b | (std::uint64_t(1) << 63);
}
double from_order_bits(std::uint64_t k) {
  const std::uint64_t b = k >> 63 ? k ^ (std::uint64_t(1) << 63) : ~k;
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// LSD radix sort of k (and idx along, if given), 8 bits a pass
void radix_passes(std::vector<std::uint64_t>& k, std::vector<std::size_t>* idx) {
  const std::size_t n = k.size();
  if (n < 2) return;
  std::vector<std::uint64_t> k2(n);
  std::vector<std::size_t> i2(idx ? n : 0);
  for (int pass = 0; pass < 8; ++pass) {
    const int shift = 8 * pass;
    std::size_t count[257] = {};
    for (std::size_t i = 0; i < n; ++i) ++count[((k[i] >> shift) & 0xff) + 1];
    if (count[((k[0] >> shift) & 0xff) + 1] == n) continue;  // one digit value: nothing moves
    for (int c = 0; c < 256; ++c) count[c + 1] += count[c];
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t at = count[(k[i] >> shift) & 0xff]++;
      k2[at] = k[i];
      if (idx) i2[at] = (*idx)[i];
    }
    k.swap(k2);
    if (idx) idx->swap(i2);
  }
}

}  // namespace

void radix_sort(std::vector<double>& v) {
  std::vector<std::uint64_t> k(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) k[i] = order_bits(v[i]);
  radix_passes(k, nullptr);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = from_order_bits(k[i]);
}

void radix_order(const double* key, std::vector<std::size_t>& idx) {
  std::iota(idx.begin(), idx.end(), std::size_t(0));
  std::vector<std::uint64_t> k(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) k[i] = order_bits(key[i]);
  radix_passes(k, &idx);
}

bool integer_valued(const Samples& X) {
  for (Eigen::Index i = 0; i < X.size(); ++i)
    if (X.data()[i] != std::round(X.data()[i])) return false;
  return X.size() > 0;
}

void refuse_integer(const Samples& X, const char* who) {
  if (!integer_valued(X)) return;
  throw EntropyError(std::string(who) +
                     ": all values are integers; a continuous estimator on lattice data measures "
                     "the lattice, not a density. Use --discrete, or --dequantise to add U(-w/2,w/2) "
                     "noise (then h = H_discrete + ln w)");
}

Samples dequantise(const Samples& X, const std::vector<double>& spacing, std::uint64_t seed) {
  if (spacing.size() != std::size_t(X.cols()))
    throw EntropyError("dequantise: need one lattice spacing per column");
  Rng rng(seed);
  Samples Y = X;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols(); ++j) Y(i, j) += spacing[j] * (rng.uniform() - 0.5);
  return Y;
}

Samples Whitening::apply(const Samples& X) const {
  Samples Z = X.rowwise() - mean.transpose();
  // Z = (X - mean) L^{-T}  (rows are observations)
  Eigen::MatrixXd Zt = L.triangularView<Eigen::Lower>().solve(Z.transpose());
  return Zt.transpose();
}

Whitening whitening(const Samples& X, bool full, const char* who) {
  const Eigen::Index n = X.rows(), d = X.cols();
  Whitening w;
  w.full = full;
  w.mean = X.colwise().mean().transpose();
  Samples C = X.rowwise() - w.mean.transpose();
  Eigen::MatrixXd S = (C.transpose() * C) / double(n - 1);
  for (Eigen::Index j = 0; j < d; ++j)
    if (!(S(j, j) > 0)) {
      std::ostringstream m;
      m << who << ": column " << j << " is constant; a degenerate joint has no density "
        << "(differential entropy -infinity); drop the column or treat it as discrete";
      throw EntropyError(m.str());
    }
  if (!full) {
    w.L = S.diagonal().cwiseSqrt().asDiagonal();
  } else {
    // Check conditioning on the correlation matrix so that axes scaled 1e4 apart are fine.
    Eigen::VectorXd s = S.diagonal().cwiseSqrt();
    Eigen::MatrixXd R = s.cwiseInverse().asDiagonal() * S * s.cwiseInverse().asDiagonal();
    Eigen::LLT<Eigen::MatrixXd> llt(R);
    Eigen::MatrixXd Lr = llt.matrixL();
    double minpiv = 1;
    for (Eigen::Index j = 0; j < d; ++j) minpiv = std::min(minpiv, Lr(j, j));
    if (llt.info() != Eigen::Success || !std::isfinite(minpiv)) minpiv = 0;  // not positive definite
    if (llt.info() != Eigen::Success || !(minpiv > 1e-6)) {
      std::ostringstream m;
      m << who << ": the " << d << "-D joint sample is (numerically) collinear: the correlation "
        << "matrix is singular (smallest Cholesky pivot " << minpiv << "); the joint density does "
        << "not exist (differential entropy -infinity). Drop the dependent column";
      throw EntropyError(m.str());
    }
    w.L = s.asDiagonal() * Lr;
  }
  w.log_det = 0;
  for (Eigen::Index j = 0; j < d; ++j) w.log_det += std::log(w.L(j, j));
  return w;
}

// Digamma by recurrence to x >= 6 and the asymptotic series (Abramowitz & Stegun 6.3.18).
double digamma(double x) {
  if (!(x > 0)) throw EntropyError("digamma: argument must be positive");
  double r = 0;
  while (x < 6) { r -= 1 / x; x += 1; }
  const double f = 1 / (x * x);
  return r + std::log(x) - 0.5 / x -
         f * (1.0 / 12 - f * (1.0 / 120 - f * (1.0 / 252 - f * (1.0 / 240 - f / 132))));
}

double log_unit_ball_volume(int d) { return 0.5 * d * std::log(M_PI) - std::lgamma(0.5 * d + 1); }

}  // namespace gran::entropy

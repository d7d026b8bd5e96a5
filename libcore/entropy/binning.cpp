#include "entropy/binning.hpp"

#include "numeric/periodic.hpp"
#include "numeric/quantile.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gran::entropy {

const char* to_string(BinRule r) {
  return r == BinRule::scott ? "scott: w = 3.49 sd N^(-1/(d+2))" : "freedman-diaconis: w = 2 IQR N^(-1/(d+2))";
}

double BinGrid::log_bin_volume() const {
  double s = 0;
  for (double w : width) s += std::log(w);
  return s;
}

State BinGrid::cell(const double* row, Eigen::Index stride) const {
  State s(width.size());
  cell(row, stride, s.data());
  return s;
}

void BinGrid::cell(const double* row, Eigen::Index stride, long long* s) const {
  for (std::size_t j = 0; j < width.size(); ++j) {
    double v = row[Eigen::Index(j) * stride];
    if (periodic[j]) v = numeric::wrap(v, origin[j], period[j]);
    long long b = static_cast<long long>(std::floor((v - origin[j]) / width[j]));
    if (periodic[j]) {
      const long long nb = std::llround(period[j] / width[j]);
      b = ((b % nb) + nb) % nb;
    } else if (b == nbins[j]) {
      b = nbins[j] - 1;  // the value on the upper edge (data maximum or box hi) joins the last bin
    }
    s[j] = b;
  }
}

BinGrid make_grid(const Samples& X, const Box& box, BinRule rule) {
  const Eigen::Index n = X.rows(), d = X.cols();
  BinGrid g;
  for (Eigen::Index j = 0; j < d; ++j) {
    // the quartiles by selection and the range by min/max: the order statistics a sort gives
    const std::vector<double> v(X.col(j).data(), X.col(j).data() + n);
    const double mean = X.col(j).mean();
    const double sd = std::sqrt((X.col(j).array() - mean).square().sum() / double(n - 1));
    const double iqr = numeric::quantile7(v, 0.75) - numeric::quantile7(v, 0.25);
    const double rate = std::pow(double(n), -1.0 / double(d + 2));
    double w = (rule == BinRule::freedman_diaconis && iqr > 0) ? 2 * iqr * rate : 3.49 * sd * rate;
    if (!(w > 0)) throw EntropyError("binning: column " + std::to_string(j) + " is constant (an atom; use --discrete)");
    const Axis& a = box.axes[std::size_t(j)];
    const bool finite_box = a.kind != Axis::Kind::open && std::isfinite(a.lo) && std::isfinite(a.hi);
    double lo, L;
    if (finite_box) { lo = a.lo; L = a.hi - a.lo; }
    else {
      const double mn = *std::min_element(v.begin(), v.end()), mx = *std::max_element(v.begin(), v.end());
      lo = mn; L = mx - mn;
    }
    const double nb = std::max(1.0, std::ceil(L / w));
    w = L / nb;
    g.origin.push_back(lo);
    g.width.push_back(w);
    g.nbins.push_back(static_cast<long long>(nb));
    g.periodic.push_back(a.kind == Axis::Kind::periodic);
    g.period.push_back(a.kind == Axis::Kind::periodic ? L : 0);
  }
  return g;
}

Histogram bin_counts(const Samples& X, const BinGrid& g) {
  Histogram h;
  h.dim = g.width.size();
  h.n = double(X.rows());
  const std::size_t d = h.dim, n = std::size_t(X.rows());
  // every row's cell (the maximum of an open axis falls on the upper edge: in the last bin)
  std::vector<long long> cells(n * d), lo(d), hi(d);
  for (std::size_t i = 0; i < n; ++i) {
    long long* s = &cells[i * d];
    g.cell(&X(Eigen::Index(i), 0), X.outerStride(), s);
    for (std::size_t j = 0; j < d; ++j) {
      if (i == 0 || s[j] < lo[j]) lo[j] = s[j];
      if (i == 0 || s[j] > hi[j]) hi[j] = s[j];
    }
  }
  // the occupied range a small lattice: counted in a flat array (lexicographic, column 0 most
  // significant: the map's order), the map filled in order; the same counts as one insert a row
  double span = 1;
  for (std::size_t j = 0; j < d; ++j) span *= double(hi[j] - lo[j] + 1);
  if (n > 0 && span <= std::max(4096.0, 4.0 * double(n))) {
    std::vector<double> c(std::size_t(span), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t idx = 0;
      for (std::size_t j = 0; j < d; ++j) idx = idx * std::size_t(hi[j] - lo[j] + 1) + std::size_t(cells[i * d + j] - lo[j]);
      c[idx] += 1;
    }
    State s(d);
    for (std::size_t idx = 0; idx < c.size(); ++idx) {
      if (c[idx] == 0) continue;
      std::size_t r = idx;
      for (std::size_t j = d; j-- > 0;) {
        const std::size_t w = std::size_t(hi[j] - lo[j] + 1);
        s[j] = lo[j] + static_cast<long long>(r % w);
        r /= w;
      }
      h.counts.emplace_hint(h.counts.end(), s, c[idx]);
    }
    return h;
  }
  State s(d);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) s[j] = cells[i * d + j];
    h.counts[s] += 1;
  }
  return h;
}

static void check(const Samples& X, const Box& box, const char* who, const BinningOptions& opt) {
  check_finite(X, who, 2);
  if (box.dim() != std::size_t(X.cols())) throw EntropyError(std::string(who) + ": box and sample dimensions differ");
  refuse_integer(X, who);
  if (opt.refuse_degenerate) refuse_degenerate(X, who);
}

BinnedEntropy binned_entropy(const Samples& X, const Box& box, const BinningOptions& opt) {
  const char* who = "binned entropy";
  check(X, box, who, opt);
  BinGrid g = make_grid(X, box, opt.rule);
  const Histogram h = bin_counts(X, g);
  const DiscreteEntropy de = discrete_entropy(h);
  BinnedEntropy r;
  r.plugin = de.plugin + g.log_bin_volume();
  r.value = (opt.miller_madow ? de.miller_madow : de.plugin) + g.log_bin_volume();
  r.n = std::size_t(X.rows());
  r.occupied = de.k_observed;
  r.width = g.width;
  r.rule = to_string(opt.rule);
  return r;
}

KLResult binned_kl(const Samples& X, const Samples& Y, const Box& box, const BinningOptions& opt) {
  const char* who = "binned KL";
  check(X, box, who, opt);
  check_finite(Y, "binned KL reference q", 2);
  if (X.cols() != Y.cols()) throw EntropyError("binned KL: p and q have different dimensions");
  const BinGrid g = make_grid(X, box, opt.rule);  // origin on p's grid; cells extend over q
  KLResult r = discrete_kl(bin_counts(X, g), bin_counts(Y, g), opt.pseudo_count);
  if (!opt.miller_madow) r.kl_bias_corrected = r.kl;
  return r;
}

}  // namespace gran::entropy

#include "entropy/bootstrap.hpp"

#include "numeric/quantile.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace gran::entropy {
namespace {

// The rows of one replicate (numeric/resample.hpp: bootstrap in draw order, subsample in row order).
Samples resample(const Samples& X, Rng& rng, Resampling method) {
  return take_rows(X, numeric::draw(std::size_t(X.rows()), rng, method));
}

// Rows of each cluster, in row order.
std::vector<std::vector<std::size_t>> rows_of(const std::vector<std::uint32_t>& label, std::size_t G,
                                              Eigen::Index n) {
  if (label.size() != std::size_t(n)) throw EntropyError("confidence interval: one cluster label per row needed");
  std::vector<std::vector<std::size_t>> r(G);
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] >= G) throw EntropyError("confidence interval: cluster label out of range");
    r[label[i]].push_back(i);
  }
  return r;
}

// The rows of the drawn clusters, pooled.
Samples gather(const Samples& X, const std::vector<std::vector<std::size_t>>& rows,
               const std::vector<std::size_t>& drawn) {
  Eigen::Index n = 0;
  for (std::size_t c : drawn) n += Eigen::Index(rows[c].size());
  Samples R(n, X.cols());
  Eigen::Index r = 0;
  for (std::size_t c : drawn)
    for (std::size_t i : rows[c]) R.row(r++) = X.row(Eigen::Index(i));
  return R;
}

// n: rows, or clusters when G > 0 (the resampled units).
Interval finish(std::vector<double>& reps, int failed, double estimate, std::size_t n, int B,
                Resampling method, double level, CiKind kind, std::size_t G) {
  Interval ci;
  ci.clusters = G;
  ci.replicates = int(reps.size());
  ci.failed = failed;
  ci.level = level;
  ci.method = method;
  ci.kind = kind;
  if (failed > B / 10 || reps.size() < 2) {
    std::ostringstream m;
    m << "confidence interval: " << failed << " of " << B << " replicates failed";
    throw EntropyError(m.str());
  }
  const double a = (1 - level) / 2;
  double mean = std::accumulate(reps.begin(), reps.end(), 0.0) / double(reps.size()), ss = 0;
  for (double r : reps) ss += (r - mean) * (r - mean);
  const double sd = std::sqrt(ss / double(reps.size() - 1));
  // subsampling: finite-population correction, Var(theta_b - theta_N) = sigma^2 (1/b - 1/N) for a mean
  const double b = double(n / 2), rn = std::sqrt(double(n));
  const double tau_b = std::sqrt(b / (1 - b / double(n)));
  ci.se = method == Resampling::bootstrap ? sd : sd * tau_b / rn;
  // clusters: the plug-in bootstrap variance of G units is (G-1)/G of the unbiased one
  if (G > 0 && method == Resampling::bootstrap) ci.se *= std::sqrt(double(G) / double(G - 1));
  // t's degrees of freedom: R - 1 for the replicates' sd, at most G - 1 when it rests on G clusters
  ci.df = double(reps.size() - 1);
  if (G > 0) ci.df = std::min(ci.df, double(G - 1));
  if (kind == CiKind::normal) {
    const double t = boost::math::quantile(boost::math::students_t(ci.df), 1 - a);
    // centred on the estimate: the reported estimators are bias-corrected already (Chao-Shen,
    // Miller-Madow); the bootstrap's own bias on with-replacement resamples (duplicated rows,
    // fewer occupied bins) is not theirs, and subtracting it shifted binned 2-D intervals off
    // their target (coverage 56 %; ESTIMATORS.md, "Confidence intervals")
    ci.lo = estimate - t * ci.se;
    ci.hi = estimate + t * ci.se;
  } else if (method == Resampling::bootstrap) {
    // basic (reflected) bootstrap: the replicates' bias relative to the estimate mirrors the
    // estimate's bias relative to the truth (plug-in entropies are biased down)
    ci.lo = 2 * estimate - numeric::quantile7(reps, 1 - a);
    ci.hi = 2 * estimate - numeric::quantile7(reps, a);
  } else {
    for (double& r : reps) r = tau_b * (r - estimate);
    ci.lo = estimate - numeric::quantile7(reps, 1 - a) / rn;
    ci.hi = estimate - numeric::quantile7(reps, a) / rn;
  }
  return ci;
}

}  // namespace

Interval confidence_interval(const Samples& X, const Estimator1& f, double estimate, int B,
                             std::uint64_t seed, Resampling method, double level, CiKind kind,
                             const Clusters* clusters) {
  if (B < 2) throw EntropyError("confidence interval: need >= 2 replicates");
  const bool by_cluster = clusters && clusters->count >= kMinClusters;
  const std::size_t G = by_cluster ? clusters->count : 0;
  const auto rows = by_cluster ? rows_of(clusters->x, G, X.rows()) : std::vector<std::vector<std::size_t>>{};
  std::vector<double> reps;
  int failed = 0;
  for (int r = 0; r < B; ++r) {
    Rng rng = numeric::replicate_rng(seed, r);
    try {
      const double v = f(by_cluster ? gather(X, rows, numeric::draw(G, rng, method)) : resample(X, rng, method));
      if (std::isfinite(v)) reps.push_back(v); else ++failed;
    } catch (const EntropyError&) {
      ++failed;
    }
  }
  Interval ci = finish(reps, failed, estimate, by_cluster ? G : std::size_t(X.rows()), B, method, level, kind, G);
  ci.fallback = clusters && !by_cluster;
  return ci;
}

Interval confidence_interval(const Samples& X, const Samples& Y, const Estimator2& f, double estimate,
                             int B, std::uint64_t seed, Resampling method, double level, CiKind kind,
                             const Clusters* clusters) {
  if (B < 2) throw EntropyError("confidence interval: need >= 2 replicates");
  const bool by_cluster = clusters && clusters->count >= kMinClusters;
  const std::size_t G = by_cluster ? clusters->count : 0;
  std::vector<std::vector<std::size_t>> rx, ry;
  if (by_cluster) { rx = rows_of(clusters->x, G, X.rows()); ry = rows_of(clusters->y, G, Y.rows()); }
  std::vector<double> reps;
  int failed = 0;
  for (int r = 0; r < B; ++r) {
    Rng rng = numeric::replicate_rng(seed, r);
    try {
      double v;
      if (by_cluster) {
        const auto drawn = numeric::draw(G, rng, method);  // the same specimens for p and q^cs
        v = f(gather(X, rx, drawn), gather(Y, ry, drawn));
      } else {
        const Samples Xr = resample(X, rng, method);
        const Samples Yr = resample(Y, rng, method);
        v = f(Xr, Yr);
      }
      if (std::isfinite(v)) reps.push_back(v); else ++failed;
    } catch (const EntropyError&) {
      ++failed;
    }
  }
  Interval ci = finish(reps, failed, estimate, by_cluster ? G : std::size_t(X.rows()), B, method, level, kind, G);
  ci.fallback = clusters && !by_cluster;
  return ci;
}

}  // namespace gran::entropy

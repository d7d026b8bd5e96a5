// Seeded, deterministic confidence intervals for any estimator.
//
// basic bootstrap (Davison & Hinkley 1997, eq. 5.6): resample N rows with replacement,
//   CI = [2 theta - q_{1-a/2}, 2 theta - q_{a/2}] of the replicates q.  The plain percentile
//   interval inherits the downward bias of plug-in entropies on resamples (fewer distinct
//   values) and can miss its own estimate; the basic interval reflects it.  For plug-in/binned.
// subsampling (Politis, Romano & Wolf 1999, ch. 2): resample b = floor(N/2) rows WITHOUT
//   replacement, c = quantiles of tau_b (theta_b - theta_N), tau_b = sqrt(b / (1 - b/N)) (the
//   finite-population correction, exact for a mean),
//   CI = [theta_N - c_{1-a/2}/sqrt(N), theta_N - c_{a/2}/sqrt(N)].
//   Needed for spacing / kNN / Voronoi estimators: a with-replacement resample contains ties,
//   whose zero distances make ln(volume) = -inf.  Assumes root-N convergence.
// Resampling unit.  Rows (default): the N rows are taken as independent draws.  Clusters: each
//   row carries the label of the independent unit it comes from (in the study: the specimen);
//   whole clusters are resampled, the same draw for p and q^cs (a p snapshot and the q^cs
//   snapshots of one specimen are dependent, so the pair is kept together), and a replicate
//   pools the chosen clusters' rows.  Rows of one snapshot are not independent (contacts share
//   particles, voids share contacts, all share the specimen's fabric), so row resampling makes
//   intervals too narrow (issue 16: 6-7 of 40 null H^cs intervals excluded 0).  Cluster
//   bootstrap: G clusters with replacement, se = sd sqrt(G/(G-1)) (the plug-in variance of G
//   units is biased by (G-1)/G); cluster subsampling: b = floor(G/2) without replacement,
//   se = sd sqrt(b/(G-b)) (finite-population factor, exact for a mean of cluster means).  The
//   normal interval then uses t with min(R, G) - 1 degrees of freedom: the se rests on G units
//   (Cameron & Miller 2015, "A practitioner's guide to cluster-robust inference", s. VI: t_{G-1}).
//   Fewer than kMinClusters clusters: too few distinct resamples (G = 2: 3 bootstrap multisets,
//   2 half-subsamples) for an se, so rows are resampled and Interval::fallback says so.
// Seeds: replicate r uses Rng(seed + r) so results do not depend on thread order; the same
// seed gives the same bytes.  Replicates that throw are counted; > 10 % failed -> EntropyError.
#pragma once
#include "entropy/common.hpp"
#include "numeric/resample.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace gran::entropy {

using Resampling = numeric::Resampling;  // the draws: numeric/resample.hpp

// How the replicates become an interval.
//   normal (default): theta +- t_{R-1, 1-a/2} se, se the replicates' sd (rescaled to N for
//     subsampling): the normal interval of Davison & Hinkley 1997 (eq. 5.5) with Student's t for
//     the R - 1 degrees of freedom of se, and without their bias term, because the reported
//     estimators are bias-corrected already (Chao-Shen, Miller-Madow) and a with-replacement
//     resample's bias (duplicated rows) is not the estimator's.  With the study's R = 20 the
//     quantile intervals below fall between the 1st and 2nd order statistics of the replicates
//     and are ~20 % too narrow: coverage 80-90 % at 95 %, the normal-t interval 92-98 %
//     (tests/bench/ci_coverage.sh, ESTIMATORS.md).
//   quantile: the basic-bootstrap / subsampling quantile intervals above (no normality assumed;
//     needs a few hundred replicates to hold its level).
enum class CiKind { normal, quantile };

// Cluster label of every row of X (and of Y for two-sample intervals), 0 .. count-1.
struct Clusters {
  std::vector<std::uint32_t> x, y;
  std::size_t count = 0;
  // false: the labels are known but the CIs resample rows (--ci-resampling rows); the labels
  // still serve the leave-specimen-out kNN (knn.hpp)
  bool resample = true;
};
// Smallest number of clusters resampled as clusters (6: C(6,3) = 20 distinct half-subsamples,
// t_5 = 2.57); below it the rows are resampled (Interval::fallback).
inline constexpr std::size_t kMinClusters = 6;

struct Interval {
  double lo = 0, hi = 0;   // CI bounds
  double se = 0;           // replicate standard deviation (rescaled to N for subsampling)
  int replicates = 0, failed = 0;
  double level = 0.95;
  Resampling method = Resampling::bootstrap;
  CiKind kind = CiKind::normal;
  std::size_t clusters = 0;  // > 0: clusters resampled (their number); 0: rows
  bool fallback = false;     // clusters were given but fewer than kMinClusters: rows resampled
  double df = 0;             // degrees of freedom of the normal (t) interval
};

using Estimator1 = std::function<double(const Samples&)>;
using Estimator2 = std::function<double(const Samples&, const Samples&)>;

// clusters: nullptr = rows; else the label of each row of X (clusters->x).
Interval confidence_interval(const Samples& X, const Estimator1& f, double estimate, int B,
                             std::uint64_t seed, Resampling method, double level = 0.95,
                             CiKind kind = CiKind::normal, const Clusters* clusters = nullptr);
// Two-sample (KL): rows of p and q resampled independently; clusters: one draw of clusters for
// both (clusters->x labels X's rows, clusters->y Y's).
Interval confidence_interval(const Samples& X, const Samples& Y, const Estimator2& f, double estimate,
                             int B, std::uint64_t seed, Resampling method, double level = 0.95,
                             CiKind kind = CiKind::normal, const Clusters* clusters = nullptr);

}  // namespace gran::entropy

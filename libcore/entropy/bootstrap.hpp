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
// Seeds: replicate r uses Rng(seed + r) so results do not depend on thread order; the same
// seed gives the same bytes.  Replicates that throw are counted; > 10 % failed -> EntropyError.
#pragma once
#include "entropy/common.hpp"

#include <functional>

namespace gran::entropy {

enum class Resampling { bootstrap, subsampling };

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

struct Interval {
  double lo = 0, hi = 0;   // CI bounds
  double se = 0;           // replicate standard deviation (rescaled to N for subsampling)
  int replicates = 0, failed = 0;
  double level = 0.95;
  Resampling method = Resampling::bootstrap;
  CiKind kind = CiKind::normal;
};

using Estimator1 = std::function<double(const Samples&)>;
using Estimator2 = std::function<double(const Samples&, const Samples&)>;

Interval confidence_interval(const Samples& X, const Estimator1& f, double estimate, int B,
                             std::uint64_t seed, Resampling method, double level = 0.95,
                             CiKind kind = CiKind::normal);
// Two-sample (KL): p and q resampled independently.
Interval confidence_interval(const Samples& X, const Samples& Y, const Estimator2& f, double estimate,
                             int B, std::uint64_t seed, Resampling method, double level = 0.95,
                             CiKind kind = CiKind::normal);

}  // namespace gran::entropy

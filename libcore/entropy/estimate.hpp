// One call that runs the selected estimator families on a sample (and its q^cs reference) and
// returns H, H^u = H - ln vol(Omega) (or - ln|Omega|), H^cs = -KL(p || q^cs), CIs and timings.
// Pure: arrays in, records out (the entropy-estimate tool does the files).
//
// Families: "plugin" (discrete; plug-in H with Miller-Madow / Chao-Shen columns, integer data
// only), "binning", "kde", "spacing" (1-D only), "voronoi" (d <= 4), "knn".  Continuous families
// on integer data and discrete on non-integer data are skipped with the reason recorded.
// Reported H: plugin -> Chao-Shen (coverage-corrected); binning -> Miller-Madow corrected.
// CIs: percentile bootstrap for plugin/binning; subsampling (b = N/2) for kde/spacing/voronoi/knn
// (resamples with replacement create ties), see bootstrap.hpp; none for Voronoi in d >= 3 (cost).
// Voronoi in d >= 3 above voronoi_max_n_dd rows: the mean over disjoint subsamples (note says so).  Seeds: seed + hash of the
// estimator name, so each record is reproducible on its own.
// Omega: H^u needs a finite box; rows outside Omega make KL(p||q^u) = +inf: H^u is then flagged
// (finite = false) and the count reported, never dropped.
#pragma once
#include "entropy/bootstrap.hpp"
#include "entropy/common.hpp"
#include "entropy/reference_cache.hpp"

#include <string>
#include <vector>

namespace gran::entropy {

// The estimator families, in their default order (the names --estimators accepts): the names of
// the registry (family.hpp, registry.cpp).
const std::vector<std::string>& estimator_families();
// Throws EntropyError naming the first unknown family and the valid ones (a typo is a usage error).
void check_estimator_names(const std::vector<std::string>& names);

struct EstimateSpec {
  std::vector<std::string> estimators = estimator_families();
  int bootstrap = 0;             // replicates (0: no CI)
  double level = 0.95;
  std::uint64_t seed = 1;
  int knn_k = 4;
  // kNN with specimen labels (study mode): neighbours from the other specimens only (knn.hpp,
  // ESTIMATORS.md "kNN on dependent rows"); false: all rows, as for one iid sample
  bool knn_leave_specimen_out = true;
  // plugin H^cs with specimen labels: bias by the delete-a-specimen jackknife instead of the
  // first-order formula (rows of one specimen are dependent; estimate.cpp, ESTIMATORS.md)
  bool kl_specimen_jackknife = true;
  double pseudo_count = 0;       // discrete/binned KL smoothing of q
  // d >= 3: above this many rows of p or q^cs the Voronoi estimate is the mean over disjoint random
  // subsamples of at most this size, stated in the note (families/voronoi.cpp). A memory bound (4-D:
  // ~4.3 kB a point, 0.34 GB at 80,000), not a cost one: the triangulation's time grows about
  // linearly in N, so the parts cost what the whole does. The study's samples (q^cs <= ~90,000
  // rows) stay under it, i.e. at full N (ESTIMATORS.md "Voronoi at full scale").
  std::size_t voronoi_max_n_dd = 200000;
  // KDE CIs: false (default) = replicates reuse the full-sample bandwidths rescaled by
  // (b/N)^(-1/(d+4)); true = the plug-in bandwidth is re-selected on every replicate (cost)
  bool kde_ci_reselect = false;
  // KDE on open multi-D samples: ks' unconstrained plug-in matrix Hpi instead of H = h^2 S
  bool kde_hpi = false;
  bool kde_exact = false;  // KDE densities by exact sums only (no grid: checks, benchmarks)
  // Voronoi H^cs: prepare each q^cs once (its cells under its own map) and reuse it for every p
  // given the same q (study mode: one q^cs per quantity, 43 snapshots); see voronoi_reference
  bool voronoi_reuse_reference = false;
  // CI from the replicates: normal (estimate +- Student t x the replicates' sd) or quantile
  // (basic bootstrap / subsampling quantiles); bootstrap.hpp
  CiKind ci_kind = CiKind::normal;
};

struct Value {
  double v = 0;
  bool ok = false;               // false: not computed or not finite (see flag)
  std::string flag;              // why not ok (e.g. "p has mass where q^cs has none: KL = +inf")
};

struct EstimateRecord {
  std::string estimator;
  std::string variant;           // e.g. "chao-shen", "miller-madow", "loo, dpik", "k=4"
  std::size_t n = 0, m = 0, dim = 0;
  std::size_t outside_omega = 0;  // rows of p outside Omega
  // H, H^u, H^cs; a Value may be ok (finite) and still carry a flag a script must see (rows
  // outside a bounded/periodic support, no CI when one was asked for, unseen-state mass)
  Value H, Hu, Hcs;
  // plugin H^cs: p mass on states q^cs never saw (the KL is on the common support), -1 = n/a
  double cs_unsupported_mass = -1;
  double ci_lo = 0, ci_hi = 0, cs_ci_lo = 0, cs_ci_hi = 0;
  bool has_ci = false, has_cs_ci = false;
  std::string ci_method;
  std::string ci_flag;           // non-empty: why the intervals fall back to row resampling
  double seconds = 0;
  std::string note;              // extra info (bandwidth, bin widths, plug-in/MM values)
  std::string error;             // non-empty: the estimator refused (message), H not ok
};

struct VoronoiReference;
struct KdeQSelection;
// What estimate_all may reuse between calls that share a q^cs (study mode: the same q^cs at every
// snapshot of a phase). Owned by the caller, one per study run; the values are those a fresh
// computation gives, so results are the same with or without it (only faster).
struct EstimateCache {
  ReferenceCache<VoronoiReference> voronoi{8};  // q^cs cells under q's own map (voronoi_reuse_reference)
  ReferenceCache<KdeQSelection> kde{32};        // q^cs plug-in bandwidths (kde.hpp)
};

// X: p sample; Y: q^cs reference (nullptr: no H^cs); box: Omega and axis kinds.
// clusters: nullptr = CIs resample rows; else the independent unit (specimen) of every row of X
// and Y, resampled as whole clusters (bootstrap.hpp; rows if fewer than kMinClusters, flagged).
// cache: nullptr = nothing kept between calls.
std::vector<EstimateRecord> estimate_all(const Samples& X, const Samples* Y, const Box& box,
                                         const EstimateSpec& spec, const Clusters* clusters = nullptr,
                                         EstimateCache* cache = nullptr);

}  // namespace gran::entropy

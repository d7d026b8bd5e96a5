// Bulk stationarity, ergodicity and dense-vs-loose convergence (study.md section 6) on plain
// per-specimen series. Strains are fractions (0.25 = 25 %), compression positive.
//
// Definitions (stated here because the spec leaves them open). The independent units are the
// specimens: consecutive bulk samples of one specimen are correlated over a good part of a 5 %
// window, and specimens differ by more than their own fluctuations imply, so every interval and
// test below rests on one value per specimen (README, "Stationarity and ergodicity").
//  - Stationarity: for each strain interval [a, b) of the forward phase, each specimen's window
//    mean of q/p. Interval mean = mean of the specimen means, CI by Student t over specimens
//    (n_specimens - 1 dof); variance = variance of all samples pooled, CI by resampling whole
//    specimens. Equality of means between intervals: paired t over specimens of the window means;
//    of variances: paired t over specimens of log(within-window variance). Cross-checks reported
//    next to them: the effective sample size that the spread of the specimen means implies
//    (pooled variance / squared standard error), Sokal's sum of n/tau_int and batch means
//    (o.batches batches per specimen window); a ratio of the between-specimen variance of the
//    window means to what the batch means predict from within each specimen.
//  - Size of the equal-means test, measured two ways: on the study's data split into halves
//    (every balanced split of the specimens, one test per split and interval; each interval cut
//    at its midpoint) and on synthetic stationary series with the measured autocorrelation
//    (AR(1) of the measured tau_int and variance plus a specimen offset of the measured
//    between-specimen variance). The former test (Welch on all samples, n = sum of n/tau_int)
//    is run on the same data for comparison.
//  - Ergodicity: the ensemble statistic is q/p of each specimen at eps11 = ensemble_strain
//    (linear interpolation in the series), one value per specimen; the time statistics are the
//    mean and variance of each specimen's own series over time_window. Tests: paired t over
//    specimens of time mean vs ensemble value; per specimen, Welch t of the ensemble mean
//    against that specimen's time mean with a batch-means variance; Brown-Forsythe of the
//    ensemble values against the pooled time series thinned to one sample per tau_int.
//  - Convergence: per specimen, the time mean over the critical-state window (forward: 25-30 %;
//    reverse: the final window, e.g. eps11 in [1, 5] % of phase 2) of q/p, e, fabric
//    anisotropy F11-F22 and coordination; dense vs loose by Welch t and a bootstrap CI of each
//    density's mean.
#pragma once
#include <nlohmann/json.hpp>

#include <cmath>

#include <string>
#include <utility>
#include <vector>

#include "stats/stats.hpp"

namespace gran::stats {

struct SpecimenSeries {
  std::string name;
  std::vector<double> strain;             // eps11
  std::vector<int> phase;                 // 1 forward, 2 reverse (others ignored)
  std::vector<double> stress_ratio;       // q/p, q = s11 - s22, p = (s11 + s22)/2
  std::vector<double> void_ratio;
  std::vector<double> fabric_anisotropy;  // F11 - F22
  std::vector<double> coordination;
  std::vector<double> coordination_rattler_free;  // 2M'/N' (the snapshots' measure; empty in the bulk series)
};

struct StationarityOptions {
  std::vector<std::pair<double, double>> intervals{{0.20, 0.25}, {0.25, 0.30}};
  double ensemble_strain = 0.25;
  std::pair<double, double> time_window{0.20, 0.30};
  std::pair<double, double> forward_cs_window{0.25, 0.30};
  std::pair<double, double> reverse_cs_window{0.01, 0.05};
  double alpha = 0.05;
  double level = 0.95;
  int bootstrap_reps = 2000;
  unsigned long long seed = 1;
  int batches = 5;         // batch-means cross-check: batches per specimen window
  int size_reps = 1000;    // synthetic replicates of the size check (0 = skip it)
  int max_splits = 500;    // specimen-halves splits: all balanced splits if fewer, else this many at random
};

// Equal window means between two strain windows of the same specimens (a[i], b[i]: specimen i).
struct WindowComparison {
  TestResult paired;         // paired t over specimens of the window means: the verdict
  double p_sokal_welch = 1;  // the former test (Welch, all samples, n = sum of n/tau_int): comparison only
};
WindowComparison compare_windows(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                                 double alpha);

// Synthetic stationary specimens: x_ij = u_i + y_ij, u_i ~ N(0, var_between) one offset per
// specimen, y an AR(1) series of marginal variance var_within and phi = (tau - 1)/(tau + 1)
// (so tau_int = tau), started in its stationary law; window a = the first n_a samples, window b
// the next n_b. The rejection fractions of compare_windows at alpha over `reps` replicates, and
// how often the (1 - alpha) CI of window a's mean misses the true mean: Student t over specimen
// means (as stationarity_and_ergodicity reports it) and the former one on Sokal's sizes.
struct SizeModel {
  std::size_t specimens = 0, n_a = 0, n_b = 0;
  double tau = 1, var_within = 1, var_between = 0;
};
struct SizeResult {
  int reps = 0;
  double rejected_paired = 0, rejected_sokal_welch = 0;  // fractions of replicates rejected
  double ci_miss_specimens = 0, ci_miss_sokal = 0;       // fractions of CIs missing the true mean
};
SizeResult synthetic_size(const SizeModel& m, double alpha, int reps, unsigned long long seed);


// One density's specimens -> {"stationarity": ..., "ergodicity": ...}.
nlohmann::json stationarity_and_ergodicity(const std::vector<SpecimenSeries>& specimens,
                                           const StationarityOptions& o);
// Dense vs loose critical-state bulk values, forward and after reversal. `snapshots`: the series
// are the specimens' snapshots (extract-micro's bulk measures, e.g. at the slow rate of a rate
// schedule), a few per window: the windows are then closed and widened by kSnapshotStrainTolerance
// (a snapshot taken at the window's end, e.g. the forward 30 % or the reverse 1 %, is in it)
// instead of the series' half-open [lo, hi). A quantity no specimen has (2M'/N' in the series) is
// left out.
inline constexpr double kSnapshotStrainTolerance = 5e-5;  // snapshots overshoot their strain by < one step
nlohmann::json convergence(const std::vector<SpecimenSeries>& dense, const std::vector<SpecimenSeries>& loose,
                           const StationarityOptions& o, bool snapshots = false);

// Strain at which a H^cs curve reaches zero within its CI, snapshots in path order (forward:
// increasing eps11; reverse: decreasing). Reached at the first snapshot from which every later
// CI covers 0 (lo <= 0 <= hi): a single touch followed by an excluding snapshot does not count.
// Its uncertainty is the bracket (last excluding snapshot, first covering one]: the curve
// reached zero somewhere in it, at the resolution of the snapshots.
struct ZeroReach {
  bool reached = false;
  double strain = NAN;           // first snapshot of the final covering run
  double last_excluding = NAN;   // the snapshot before it; NaN: covered from the first snapshot on
  double first_touch = NAN;      // first snapshot whose CI covers 0 at all
  std::size_t covering_run = 0;  // snapshots in the final covering run
  std::size_t snapshots = 0;
  std::size_t skipped = 0;       // path snapshots without H^cs or its CI (set by the caller; not in `snapshots`)
  // set by the caller: snapshots inside the q^cs window with a CI, and those whose CI covers 0.
  // There p is part of q^cs and H^cs = 0 in a stationary state: a family none of whose reference
  // snapshots covers 0 is biased (or its reference drifts), and its verdict on the curve says nothing.
  std::size_t reference_snapshots = 0, reference_covered = 0;
  bool reference_not_covered() const { return reference_snapshots > 0 && reference_covered == 0; }
};
ZeroReach reach_zero(const std::vector<double>& strain, const std::vector<double>& lo, const std::vector<double>& hi);
nlohmann::json zero_reach_json(const ZeroReach& z);
// Agreement between estimator families on one curve (same quantity, density, phase): they agree
// when their brackets (last_excluding, strain] have a common point along the path (decreasing:
// the path runs to smaller eps11), or when none reaches zero. A family missing more snapshots
// than it has (skipped > snapshots) takes no part: it is listed as "incomplete"; nor does one
// whose CI covers 0 at none of its reference snapshots ("reference_not_covered"). {"families"
// (taking part), "incomplete", "reference_not_covered", "reached", "agree" (null with fewer than
// 2 taking part), "common_bracket", "strain_range", "not_reached"}.
nlohmann::json family_agreement(const std::vector<std::pair<std::string, ZeroReach>>& families, bool decreasing);

}  // namespace gran::stats

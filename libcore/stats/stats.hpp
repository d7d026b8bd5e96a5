// Statistics for stationarity and ergodicity (study.md section 6). Plain arrays in, numbers out;
// nothing here knows about DEM types or files. Distribution functions: Boost.Math (exact
// Student t, F and chi-square quantiles; shipped with CGAL's Boost dependency).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace gran::stats {

using Sample = std::vector<double>;

// Mean and variance with confidence intervals: mean by Student t (n-1 dof), variance by
// chi-square (n-1 dof), both assuming independent observations. `n_eff` (if > 0) replaces n in
// the CIs for autocorrelated series (see effective_sample_size).
struct Summary {
  std::size_t n = 0;
  double n_eff = 0;
  double mean = 0, variance = 0, sd = 0, se = 0;
  double mean_lo = 0, mean_hi = 0;
  double var_lo = 0, var_hi = 0;
};
Summary summarize(const Sample& x, double level = 0.95, double n_eff = 0);

struct TestResult {
  std::string test;        // "welch_t", "brown_forsythe", ...
  double statistic = 0;
  double df1 = 0, df2 = 0;
  double p_value = 1;
  double alpha = 0.05;
  bool equal = true;       // not rejected at alpha
};
// Welch's unequal-variance t test of equal means (Welch 1947). n_eff overrides (0 = use sizes).
TestResult welch_t(const Sample& a, const Sample& b, double alpha = 0.05, double neff_a = 0, double neff_b = 0);
// Brown-Forsythe test of equal variances: one-way ANOVA on |x - median| (Brown & Forsythe 1974).
TestResult brown_forsythe(const std::vector<Sample>& groups, double alpha = 0.05);

// Percentile bootstrap CI of a statistic of one sample (seeded, deterministic).
struct Interval { double estimate = 0, lo = 0, hi = 0; };
Interval bootstrap_mean(const Sample& x, double level, int reps, std::uint64_t seed);
Interval bootstrap_variance(const Sample& x, double level, int reps, std::uint64_t seed);

// Effective number of independent samples of a stationary series, n / tau_int, with the
// integrated autocorrelation time from Sokal's automatic window (c = 5).
double effective_sample_size(const Sample& series);

// Throws std::invalid_argument naming the problem if x is too small or non-finite.
void require_finite(const Sample& x, std::size_t min_n, const std::string& what);

}  // namespace gran::stats

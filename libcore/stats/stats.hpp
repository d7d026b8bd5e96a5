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
// Welch's t from moments: two means, the variances of those means and their degrees of freedom
// (Welch-Satterthwaite), for means whose variance comes from elsewhere (e.g. batch means).
TestResult welch_t_moments(double mean_a, double var_of_mean_a, double df_a, double mean_b, double var_of_mean_b,
                           double df_b, double alpha = 0.05);
// Paired Student t test of equal means: one-sample t on the differences b_i - a_i, n-1 dof.
// The pairs must be independent of each other (here: one pair per specimen).
TestResult paired_t(const Sample& a, const Sample& b, double alpha = 0.05);
// Brown-Forsythe test of equal variances: one-way ANOVA on |x - median| (Brown & Forsythe 1974).
TestResult brown_forsythe(const std::vector<Sample>& groups, double alpha = 0.05);

// Percentile bootstrap CI of a statistic of one sample (seeded, deterministic).
struct Interval { double estimate = 0, lo = 0, hi = 0; };
Interval bootstrap_mean(const Sample& x, double level, int reps, std::uint64_t seed);
Interval bootstrap_variance(const Sample& x, double level, int reps, std::uint64_t seed);
// Variance of all values pooled over groups, CI by resampling whole groups (the independent
// units, e.g. specimens) with replacement.
Interval bootstrap_pooled_variance(const std::vector<Sample>& groups, double level, int reps, std::uint64_t seed);

// Integrated autocorrelation time tau_int = 1 + 2 sum_{t=1}^{W} rho(t) of a stationary series,
// W = the smallest lag with W >= 5 tau(W) (Sokal's automatic window, Sokal 1997, c = 5), at least 1.
// AR(1) with coefficient phi: tau_int = (1 + phi) / (1 - phi). On a series only a few tau long the
// estimate is biased low (the mean is estimated from the same series).
double integrated_autocorrelation_time(const Sample& series);
// Effective number of independent samples of a stationary series, n / tau_int.
double effective_sample_size(const Sample& series);
// Variance of the sample mean by non-overlapping batch means (Flegal & Jones 2010): the series is
// cut into `batches` consecutive batches of floor(n / batches) samples (the remainder at the end
// is dropped), var(batch means) / batches. Valid when a batch is much longer than tau_int; it
// has batches - 1 degrees of freedom.
double batch_means_variance(const Sample& series, int batches);

// Throws std::invalid_argument naming the problem if x is too small or non-finite.
void require_finite(const Sample& x, std::size_t min_n, const std::string& what);

}  // namespace gran::stats

#include "stats/stats.hpp"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "numeric/quantile.hpp"
#include "numeric/resample.hpp"

namespace gran::stats {
namespace {

double mean_of(const Sample& x) { return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size()); }
double var_of(const Sample& x, double m) {
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}
double median_of(Sample x) {
  std::sort(x.begin(), x.end());
  std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

// Percentile bootstrap: replicate b resamples the values with its own generator
// (numeric/resample.hpp, the engine of the entropy CIs).
template <class F>
Interval bootstrap(const Sample& x, double level, int reps, std::uint64_t seed, F stat) {
  require_finite(x, 2, "bootstrap sample");
  Sample draws(static_cast<std::size_t>(reps)), r(x.size());
  for (int b = 0; b < reps; ++b) {
    numeric::Rng rng = numeric::replicate_rng(seed, b);
    const auto idx = numeric::draw(x.size(), rng, numeric::Resampling::bootstrap);
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = x[idx[i]];
    draws[static_cast<std::size_t>(b)] = stat(r);
  }
  std::sort(draws.begin(), draws.end());
  double a = 0.5 * (1 - level);
  return {stat(x), numeric::quantile7_sorted(draws, a), numeric::quantile7_sorted(draws, 1 - a)};
}

}  // namespace

void require_finite(const Sample& x, std::size_t min_n, const std::string& what) {
  if (x.size() < min_n)
    throw std::invalid_argument(what + ": needs at least " + std::to_string(min_n) + " values, has " + std::to_string(x.size()));
  for (double v : x)
    if (!std::isfinite(v)) throw std::invalid_argument(what + ": contains a non-finite value");
}

Summary summarize(const Sample& x, double level, double n_eff) {
  require_finite(x, 2, "summary");
  Summary s;
  s.n = x.size();
  s.n_eff = n_eff > 0 ? std::min<double>(n_eff, static_cast<double>(s.n)) : static_cast<double>(s.n);
  s.mean = mean_of(x);
  s.variance = var_of(x, s.mean);
  s.sd = std::sqrt(s.variance);
  double nu = std::max(1.0, s.n_eff - 1);
  s.se = s.sd / std::sqrt(s.n_eff);
  boost::math::students_t t(nu);
  double tq = boost::math::quantile(boost::math::complement(t, 0.5 * (1 - level)));
  s.mean_lo = s.mean - tq * s.se;
  s.mean_hi = s.mean + tq * s.se;
  boost::math::chi_squared c(nu);
  s.var_lo = nu * s.variance / boost::math::quantile(boost::math::complement(c, 0.5 * (1 - level)));
  s.var_hi = nu * s.variance / boost::math::quantile(c, 0.5 * (1 - level));
  return s;
}

TestResult welch_t_moments(double ma, double va, double dfa, double mb, double vb, double dfb, double alpha) {
  TestResult r;
  r.test = "welch_t";
  r.alpha = alpha;
  if (va + vb == 0) {  // two constant samples: equal iff identical means
    r.statistic = ma == mb ? 0 : INFINITY;
    r.p_value = ma == mb ? 1 : 0;
    r.df1 = dfa + dfb;
    r.equal = ma == mb;
    return r;
  }
  r.statistic = (ma - mb) / std::sqrt(va + vb);
  // Welch-Satterthwaite degrees of freedom
  r.df1 = (va + vb) * (va + vb) / (va * va / std::max(1.0, dfa) + vb * vb / std::max(1.0, dfb));
  boost::math::students_t t(r.df1);
  r.p_value = 2 * boost::math::cdf(boost::math::complement(t, std::abs(r.statistic)));
  r.equal = r.p_value >= alpha;
  return r;
}

TestResult welch_t(const Sample& a, const Sample& b, double alpha, double neff_a, double neff_b) {
  require_finite(a, 2, "Welch t, first sample");
  require_finite(b, 2, "Welch t, second sample");
  double na = neff_a > 0 ? neff_a : static_cast<double>(a.size());
  double nb = neff_b > 0 ? neff_b : static_cast<double>(b.size());
  double ma = mean_of(a), mb = mean_of(b);
  return welch_t_moments(ma, var_of(a, ma) / na, na - 1, mb, var_of(b, mb) / nb, nb - 1, alpha);
}

TestResult paired_t(const Sample& a, const Sample& b, double alpha) {
  if (a.size() != b.size()) throw std::invalid_argument("paired t: samples of different sizes");
  require_finite(a, 2, "paired t, first sample");
  require_finite(b, 2, "paired t, second sample");
  Sample d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = b[i] - a[i];
  const double n = static_cast<double>(d.size()), m = mean_of(d), v = var_of(d, m);
  TestResult r;
  r.test = "paired_t";
  r.alpha = alpha;
  r.df1 = n - 1;
  if (v == 0) {  // identical differences: equal iff they are all zero
    r.statistic = m == 0 ? 0 : INFINITY;
    r.p_value = m == 0 ? 1 : 0;
  } else {
    r.statistic = m / std::sqrt(v / n);
    boost::math::students_t t(r.df1);
    r.p_value = 2 * boost::math::cdf(boost::math::complement(t, std::abs(r.statistic)));
  }
  r.equal = r.p_value >= alpha;
  return r;
}

TestResult brown_forsythe(const std::vector<Sample>& groups, double alpha) {
  if (groups.size() < 2) throw std::invalid_argument("Brown-Forsythe: needs at least two groups");
  std::vector<Sample> z;
  std::size_t N = 0;
  for (auto& g : groups) {
    require_finite(g, 2, "Brown-Forsythe group");
    double med = median_of(g);
    Sample d;
    for (double v : g) d.push_back(std::abs(v - med));
    N += d.size();
    z.push_back(std::move(d));
  }
  const double k = static_cast<double>(z.size());
  double grand = 0;
  for (auto& d : z) grand += std::accumulate(d.begin(), d.end(), 0.0);
  grand /= static_cast<double>(N);
  double between = 0, within = 0;
  for (auto& d : z) {
    double m = mean_of(d);
    between += static_cast<double>(d.size()) * (m - grand) * (m - grand);
    for (double v : d) within += (v - m) * (v - m);
  }
  TestResult r;
  r.test = "brown_forsythe";
  r.alpha = alpha;
  r.df1 = k - 1;
  r.df2 = static_cast<double>(N) - k;
  if (within == 0) {
    r.statistic = between == 0 ? 0 : INFINITY;
    r.p_value = between == 0 ? 1 : 0;
  } else {
    r.statistic = (between / r.df1) / (within / r.df2);
    boost::math::fisher_f f(r.df1, r.df2);
    r.p_value = boost::math::cdf(boost::math::complement(f, r.statistic));
  }
  r.equal = r.p_value >= alpha;
  return r;
}

Interval bootstrap_mean(const Sample& x, double level, int reps, std::uint64_t seed) {
  return bootstrap(x, level, reps, seed, [](const Sample& s) { return mean_of(s); });
}
Interval bootstrap_variance(const Sample& x, double level, int reps, std::uint64_t seed) {
  return bootstrap(x, level, reps, seed, [](const Sample& s) { return var_of(s, mean_of(s)); });
}

Interval bootstrap_pooled_variance(const std::vector<Sample>& groups, double level, int reps, std::uint64_t seed) {
  if (groups.size() < 2) throw std::invalid_argument("group bootstrap: needs at least 2 groups");
  auto pooled_var = [](const std::vector<const Sample*>& gs) {
    Sample all;
    for (auto* g : gs) all.insert(all.end(), g->begin(), g->end());
    return var_of(all, mean_of(all));
  };
  std::vector<const Sample*> orig;
  for (auto& g : groups) { require_finite(g, 1, "group bootstrap group"); orig.push_back(&g); }
  Sample draws(static_cast<std::size_t>(reps));
  std::vector<const Sample*> r(groups.size());
  for (int b = 0; b < reps; ++b) {
    numeric::Rng rng = numeric::replicate_rng(seed, b);
    const auto idx = numeric::draw(groups.size(), rng, numeric::Resampling::bootstrap);
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = &groups[idx[i]];
    draws[static_cast<std::size_t>(b)] = pooled_var(r);
  }
  std::sort(draws.begin(), draws.end());
  double a = 0.5 * (1 - level);
  return {pooled_var(orig), numeric::quantile7_sorted(draws, a), numeric::quantile7_sorted(draws, 1 - a)};
}

double integrated_autocorrelation_time(const Sample& x) {
  require_finite(x, 2, "autocorrelation time");
  const std::size_t n = x.size();
  double m = mean_of(x), c0 = 0;
  for (double v : x) c0 += (v - m) * (v - m);
  if (c0 == 0) return 1;
  // tau = 1 + 2 sum_{t=1}^{W} rho(t), W = smallest t with t >= 5 tau(t)  (Sokal 1997)
  double tau = 1;
  for (std::size_t lag = 1; lag < n; ++lag) {
    double c = 0;
    for (std::size_t i = 0; i + lag < n; ++i) c += (x[i] - m) * (x[i + lag] - m);
    tau += 2 * c / c0;
    if (static_cast<double>(lag) >= 5 * tau) break;
  }
  return std::max(tau, 1.0);
}

double effective_sample_size(const Sample& x) {
  return static_cast<double>(x.size()) / integrated_autocorrelation_time(x);
}

double batch_means_variance(const Sample& x, int batches) {
  if (batches < 2) throw std::invalid_argument("batch means: needs at least 2 batches");
  const auto b = static_cast<std::size_t>(batches);
  require_finite(x, 2 * b, "batch means");
  const std::size_t len = x.size() / b;
  Sample means(b);
  for (std::size_t k = 0; k < b; ++k)
    means[k] = std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(k * len),
                               x.begin() + static_cast<std::ptrdiff_t>((k + 1) * len), 0.0) / static_cast<double>(len);
  return var_of(means, mean_of(means)) / static_cast<double>(b);
}

}  // namespace gran::stats

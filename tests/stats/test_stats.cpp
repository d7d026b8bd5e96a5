// stats room against reference values (scipy.stats 1.10 computed by hand once:
// ttest_ind(equal_var=False), levene(center='median'), t and chi2 quantiles).
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "stats/stats.hpp"

using namespace gran::stats;

TEST_CASE("summary: mean CI by Student t, variance CI by chi-square") {
  Sample x{2, 4, 4, 4, 5, 5, 7, 9};
  auto s = summarize(x);
  CHECK(s.mean == Approx(5.0));
  CHECK(s.variance == Approx(4.571428571428571));
  CHECK(s.mean_hi - s.mean == Approx(1.7874879177958927));
  CHECK(s.var_lo == Approx(1.998405737521591));
  CHECK(s.var_hi == Approx(18.936377067468236));
}

TEST_CASE("Welch t matches scipy ttest_ind(equal_var=False)") {
  auto r = welch_t({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  CHECK(r.statistic == Approx(-1.8973665961010275));
  CHECK(r.df1 == Approx(5.882352941).epsilon(1e-8));
  CHECK(r.p_value == Approx(0.10753119493062718).epsilon(1e-8));
  CHECK(r.equal);
  auto far = welch_t({1, 1.1, 0.9, 1.05}, {5, 5.1, 4.9, 5.05});
  CHECK_FALSE(far.equal);
}

TEST_CASE("Brown-Forsythe matches scipy levene(center='median')") {
  auto r = brown_forsythe({{1, 2, 3, 4, 5}, {2, 4, 6, 8, 10}, {1, 1, 2, 9, 3}});
  CHECK(r.statistic == Approx(0.4869565217391304));
  CHECK(r.p_value == Approx(0.6261257711545719).epsilon(1e-8));
  CHECK(r.df1 == 2);
  CHECK(r.df2 == 12);
}

TEST_CASE("degenerate and bad samples: exact answers or clear errors") {
  auto same = welch_t({1, 1, 1}, {1, 1, 1});
  CHECK(same.p_value == 1);
  CHECK(same.equal);
  auto differ = welch_t({1, 1, 1}, {2, 2, 2});
  CHECK(differ.p_value == 0);
  CHECK_THROWS_AS(welch_t({1}, {1, 2}), std::invalid_argument);
  CHECK_THROWS_WITH(summarize({1, NAN, 2}), Catch::Contains("non-finite"));
}

TEST_CASE("bootstrap is deterministic and covers the mean") {
  Sample x;
  for (int i = 0; i < 200; ++i) x.push_back(std::sin(0.37 * i) + 0.01 * i);
  auto a = bootstrap_mean(x, 0.95, 2000, 42), b = bootstrap_mean(x, 0.95, 2000, 42);
  CHECK(a.lo == b.lo);
  CHECK(a.hi == b.hi);
  CHECK(a.lo < a.estimate);
  CHECK(a.estimate < a.hi);
  auto s = summarize(x);
  CHECK(a.hi - a.lo == Approx(s.mean_hi - s.mean_lo).epsilon(0.2));  // bootstrap ~ t interval here
}

TEST_CASE("effective sample size: white noise ~ n, AR(1) ~ n (1-phi)/(1+phi)") {
  std::uint64_t s = 1;
  auto u = [&]() { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return ((s >> 11) * 0x1.0p-53) - 0.5; };
  Sample w(20000), ar(20000);
  double prev = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    w[i] = u();
    prev = 0.8 * prev + u();
    ar[i] = prev;
  }
  CHECK(effective_sample_size(w) / 20000 == Approx(1.0).epsilon(0.15));
  CHECK(effective_sample_size(ar) / 20000 == Approx(0.2 / 1.8).epsilon(0.25));
}

#include "stats/stationarity.hpp"

namespace {
// Synthetic specimen: forward 0 -> 30 %, q/p = level + slope*(eps - 0.25) + AR(1) noise.
SpecimenSeries synthetic(std::uint64_t seed, double level, double slope, double noise) {
  SpecimenSeries s;
  s.name = "s" + std::to_string(seed);
  std::uint64_t st = seed * 7919 + 1;
  auto u = [&]() { st = st * 6364136223846793005ULL + 1442695040888963407ULL; return ((st >> 11) * 0x1.0p-53) - 0.5; };
  double ar = 0;
  for (int k = 0; k <= 3000; ++k) {
    double e = 0.3 * k / 3000.0;
    ar = 0.9 * ar + noise * u();
    s.strain.push_back(e);
    s.phase.push_back(1);
    s.stress_ratio.push_back(level + slope * (e - 0.25) + ar);
    s.void_ratio.push_back(0.2);
    s.fabric_anisotropy.push_back(0.1);
    s.coordination.push_back(3.6);
  }
  return s;
}
}  // namespace

TEST_CASE("stationarity: a stationary ensemble passes, a trending one is rejected") {
  StationarityOptions o;
  o.bootstrap_reps = 200;
  std::vector<SpecimenSeries> flat, trend;
  for (std::uint64_t k = 1; k <= 6; ++k) {
    flat.push_back(synthetic(k, 0.5, 0.0, 0.05));
    trend.push_back(synthetic(k, 0.5, 3.0, 0.05));
  }
  auto a = stationarity_and_ergodicity(flat, o);
  CHECK(a["stationarity"]["tests"][0]["mean"]["equal"] == true);
  CHECK(a["stationarity"]["intervals"][0]["mean"].get<double>() == Approx(0.5).margin(0.02));
  auto b = stationarity_and_ergodicity(trend, o);
  CHECK(b["stationarity"]["tests"][0]["mean"]["equal"] == false);
  // ergodic by construction: every specimen is the same process
  CHECK(a["ergodicity"]["fraction_time_mean_equal"].get<double>() >= 0.5);
}

TEST_CASE("convergence: equal critical states compare equal, shifted ones do not") {
  StationarityOptions o;
  o.bootstrap_reps = 200;
  std::vector<SpecimenSeries> d, l, l2;
  for (std::uint64_t k = 1; k <= 5; ++k) {
    d.push_back(synthetic(k, 0.5, 0, 0.05));
    l.push_back(synthetic(k + 10, 0.5, 0, 0.05));
    l2.push_back(synthetic(k + 10, 0.8, 0, 0.05));
  }
  CHECK(convergence(d, l, o)["forward"]["stress_ratio"]["equal_means"]["equal"] == true);
  CHECK(convergence(d, l2, o)["forward"]["stress_ratio"]["equal_means"]["equal"] == false);
  CHECK(convergence(d, l, o)["reverse"].is_null());  // no reversal in the data
}

TEST_CASE("strain at which H^cs reaches zero within its CI") {
  std::vector<double> e{0.01, 0.05, 0.1, 0.2, 0.3}, lo{-2, -1, -0.1, -0.05, -0.02}, hi{-1.5, -0.5, 0.02, 0.01, 0.03};
  CHECK(strain_reaching_zero(e, lo, hi).get<double>() == 0.1);
  std::vector<double> hi2{-1.5, -0.5, 0.02, -0.01, 0.03};  // leaves zero again at 0.2
  CHECK(strain_reaching_zero(e, lo, hi2).get<double>() == 0.3);
  std::vector<double> hi3{-1, -1, -1, -1, -1};
  CHECK(strain_reaching_zero(e, lo, hi3).is_null());
}

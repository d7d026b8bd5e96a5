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

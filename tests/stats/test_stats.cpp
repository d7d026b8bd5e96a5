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

#include "numeric/rng.hpp"

namespace {
// Gaussian AR(1) started in its stationary law (unit marginal variance).
Sample ar1(std::size_t n, double phi, gran::numeric::Rng& rng) {
  Sample x(n);
  double y = rng.normal();
  for (auto& v : x) { v = y; y = phi * y + std::sqrt(1 - phi * phi) * rng.normal(); }
  return x;
}
}  // namespace

TEST_CASE("tau_int of AR(1) series: analytic (1 + phi) / (1 - phi)") {
  gran::numeric::Rng rng(7);
  for (double phi : {0.0, 0.5, 0.8}) {
    const double tau = (1 + phi) / (1 - phi);
    // Sokal's estimate has relative sd ~ sqrt(2 (2W + 1) / n), W ~ 5 tau: <= 4 % here; 12 % is 3 sd
    auto x = ar1(200000, phi, rng);
    CHECK(integrated_autocorrelation_time(x) == Approx(tau).epsilon(0.12));
    CHECK(effective_sample_size(x) == Approx(200000 / tau).epsilon(0.12));
  }
}

TEST_CASE("batch means: variance of the mean of AR(1) against the exact value") {
  // Var(mean) = (1/n) [1 + 2 sum_{k=1}^{n-1} (1 - k/n) phi^k] for unit marginal variance
  const double phi = 0.8;
  const std::size_t n = 4000;
  double exact = 1;
  for (std::size_t k = 1; k < n; ++k) exact += 2 * (1 - static_cast<double>(k) / n) * std::pow(phi, static_cast<double>(k));
  exact /= n;
  gran::numeric::Rng rng(11);
  double sum = 0;
  const int reps = 400;
  for (int r = 0; r < reps; ++r) sum += batch_means_variance(ar1(n, phi, rng), 20);  // batches of 200 = 22 tau
  // one estimate has relative sd sqrt(2/19) = 0.32; the mean of 400: 0.016 (+ a -5 % bias of batch length 22 tau)
  CHECK(sum / reps == Approx(exact).epsilon(0.10));
  CHECK_THROWS_WITH(batch_means_variance({1, 2, 3}, 2), Catch::Contains("at least 4"));
  CHECK_THROWS_AS(batch_means_variance({1, 2, 3, 4}, 1), std::invalid_argument);
}

TEST_CASE("paired t: hand-computed t = sqrt(5), 4 dof") {
  // differences 1 0 2 0 2: mean 1, sd 1, t = 1 / (1 / sqrt 5); two-sided p from the closed-form
  // t(4) CDF, F(t) = 1/2 + (3/8) x (1 - x^2 / 12), x = t / sqrt(1 + t^2 / 4)
  auto r = paired_t({1, 2, 3, 4, 5}, {2, 2, 5, 4, 7});
  CHECK(r.statistic == Approx(std::sqrt(5.0)));
  CHECK(r.df1 == 4);
  CHECK(r.p_value == Approx(0.0890093425).epsilon(1e-8));
  CHECK(r.equal);
  CHECK(paired_t({1, 2, 3}, {2, 3, 4}).p_value == 0);  // identical nonzero differences
  CHECK(paired_t({1, 2, 3}, {1, 2, 3}).p_value == 1);
  CHECK_THROWS_WITH(paired_t({1, 2}, {1, 2, 3}), Catch::Contains("different sizes"));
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
  o.size_reps = 50;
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

TEST_CASE("convergence at the snapshots: closed windows, the specimens' snapshot means by hand") {
  StationarityOptions o;
  o.bootstrap_reps = 200;
  o.forward_cs_window = {0.25, 0.30};
  o.reverse_cs_window = {0.01, 0.05};
  // snapshots at 22, 25 and 30 % forward (overshooting by a fraction of a step) and 5, 1 % reverse
  auto snaps = [](double z25, double z30, double z5, double z1) {
    SpecimenSeries s;
    s.strain = {0.22, 0.25 + 2e-6, 0.30 + 3e-6, 0.05 - 1e-6, 0.01 - 2e-6};
    s.phase = {1, 1, 1, 2, 2};
    s.coordination_rattler_free = {9.0, z25, z30, z5, z1};
    s.coordination = {9.0, z25 - 1, z30 - 1, z5 - 1, z1 - 1};
    s.stress_ratio = s.void_ratio = s.fabric_anisotropy = {0, 0, 0, 0, 0};
    return s;
  };
  const std::vector<SpecimenSeries> d = {snaps(3.0, 3.2, 3.1, 3.3), snaps(3.2, 3.4, 3.3, 3.5)};
  const std::vector<SpecimenSeries> l = {snaps(3.1, 3.3, 3.0, 3.2), snaps(3.3, 3.5, 3.2, 3.4), snaps(3.2, 3.4, 3.1, 3.3)};
  const auto c = convergence(d, l, o, true);
  CHECK(c["forward"]["samples"] == "snapshots");
  // forward: the 25 and 30 % snapshots (30.0003 % is in the closed window; 22 % is not):
  // dense specimen means 3.1, 3.3 -> 3.2; loose 3.2, 3.4, 3.3 -> 3.3
  CHECK(c["forward"]["coordination_rattler_free"]["dense"]["mean"].get<double>() == Approx(3.2));
  CHECK(c["forward"]["coordination_rattler_free"]["loose"]["mean"].get<double>() == Approx(3.3));
  CHECK(c["forward"]["coordination_rattler_free"]["dense"]["n"] == 2);
  CHECK(c["forward"]["coordination"]["dense"]["mean"].get<double>() == Approx(2.2));
  // reverse: 5 % and the final 0.9998 % both in [1, 5] %: dense 3.2, 3.4 -> 3.3; loose 3.1, 3.3, 3.2 -> 3.2
  CHECK(c["reverse"]["coordination_rattler_free"]["dense"]["mean"].get<double>() == Approx(3.3));
  CHECK(c["reverse"]["coordination_rattler_free"]["loose"]["mean"].get<double>() == Approx(3.2));
  // Welch t by hand: means 3.2 / 3.3, variances 0.02 / 0.01, n 2 / 3: t = -0.1 / sqrt(0.01 + 0.01/3)
  CHECK(c["forward"]["coordination_rattler_free"]["equal_means"]["statistic"].get<double>() ==
        Approx(-0.1 / std::sqrt(0.01 + 0.01 / 3)));
  // the series' half-open window misses both end snapshots of the reverse window's 1 % and the 30 %
  const auto h = convergence(d, l, o, false);
  CHECK(h["forward"]["coordination_rattler_free"]["dense"]["mean"].get<double>() == Approx(3.1));
  CHECK(h["reverse"]["coordination_rattler_free"]["dense"]["mean"].get<double>() == Approx(3.2));
  // a measure no specimen has is left out (the bulk series carry no 2M'/N')
  std::vector<SpecimenSeries> d2 = d, l2 = l;
  for (auto* v : {&d2, &l2})
    for (auto& s : *v) s.coordination_rattler_free.clear();
  CHECK(!convergence(d2, l2, o, true)["forward"].contains("coordination_rattler_free"));
  CHECK(convergence(d2, l2, o, true)["forward"].contains("coordination"));
}

TEST_CASE("convergence: the size of the dense-vs-loose test on the study's own specimens split into halves") {
  StationarityOptions o;
  o.bootstrap_reps = 50;
  auto at = [](double v) {  // one specimen whose forward 25-30 % snapshots all have value v
    SpecimenSeries s;
    s.strain = {0.25, 0.30};
    s.phase = {1, 1};
    s.stress_ratio = s.void_ratio = s.fabric_anisotropy = s.coordination = {v, v};
    return s;
  };
  // dense: 4 specimens, two clusters far apart. Splits with specimen 0 in half A: {0,1} | {2,3}
  // (means 0.0005 / 10.0005, tiny spread: rejected), {0,2} | {1,3} and {0,3} | {1,2} (means 5 /
  // 5.0005 or 5.0005 / 5, huge spread: not rejected) -> 1 of 3. Loose: 3 specimens, no split.
  const std::vector<SpecimenSeries> d = {at(0), at(0.001), at(10), at(10.001)};
  const std::vector<SpecimenSeries> l = {at(5), at(5.1), at(5.2)};
  const auto z = convergence(d, l, o, true)["forward"]["stress_ratio"]["size_split_data"];
  CHECK(z["tests"] == 3);
  CHECK(z["rejected"] == 1);
  CHECK(z["splits"] == 3);
  CHECK(z["test"] == "welch_t_over_specimen_means");
  // three specimens a side: nothing to split, said so
  const auto none = convergence(l, l, o, true)["forward"]["stress_ratio"]["size_split_data"];
  CHECK(none["tests"] == 0);
  CHECK(none["fraction"].is_null());
  CHECK(none.contains("note"));
  // 12 specimens (C(12,6)/2 = 462 splits <= 500: all of them) of values sin(1.7 i): 24 of the 462
  // Welch tests reject at 0.05 (scipy.stats.ttest_ind(equal_var=False) over the same splits), per side
  std::vector<SpecimenSeries> e;
  for (int i = 0; i < 12; ++i) e.push_back(at(std::sin(1.7 * i)));
  const auto w = convergence(e, e, o, true)["forward"]["stress_ratio"]["size_split_data"];
  CHECK(w["tests"] == 2 * 462);
  CHECK(w["rejected"] == 2 * 24);
}

TEST_CASE("size of the equal-means test on synthetic dependent series") {
  // 8 specimens, windows of 100 samples, tau_int = 10: a window mean carries ~10 independent samples
  SizeModel m;
  m.specimens = 8;
  m.n_a = m.n_b = 100;
  m.tau = 10;
  m.var_within = 1;
  auto a = synthetic_size(m, 0.05, 600, 3);
  // binomial sd of a fraction near 0.05 at 600 replicates: 0.009; bounds are 3 sd
  CHECK(a.rejected_paired == Approx(0.05).margin(0.027));
  CHECK(a.ci_miss_specimens == Approx(0.05).margin(0.027));
  // the former test: Sokal's tau_int on a window only 10 tau long is biased low (the mean is
  // estimated from the same samples), so its sizes are too large and it rejects ~20 %
  CHECK(a.rejected_sokal_welch > 0.12);
  // a specimen offset (variance twice that of a window mean) cancels in the paired test; the
  // specimen-based CI of a window mean still covers, the former one misses far more often
  m.var_between = 0.2;
  auto b = synthetic_size(m, 0.05, 600, 3);
  CHECK(b.rejected_paired == Approx(0.05).margin(0.027));
  CHECK(b.ci_miss_specimens == Approx(0.05).margin(0.027));
  CHECK(b.ci_miss_sokal > 0.3);
  CHECK_THROWS_AS(synthetic_size(SizeModel{}, 0.05, 10, 1), std::invalid_argument);
}

TEST_CASE("window comparison: paired over specimens, offsets cancel") {
  gran::numeric::Rng rng(5);
  std::vector<Sample> A, B, Bs;
  for (int i = 0; i < 8; ++i) {
    const double u = 0.5 * rng.normal();  // specimen level, far larger than the within noise of a mean
    auto x = ar1(200, 0.8, rng);
    A.emplace_back(x.begin(), x.begin() + 100);
    B.emplace_back(x.begin() + 100, x.end());
    for (auto& v : A.back()) v += u;
    for (auto& v : B.back()) v += u;
    Bs.push_back(B.back());
    for (auto& v : Bs.back()) v += 1.0;  // a real change between the windows
  }
  auto same = compare_windows(A, B, 0.05);
  CHECK(same.paired.test == "paired_t");
  CHECK(same.paired.df1 == 7);
  auto shifted = compare_windows(A, Bs, 0.05);
  CHECK_FALSE(shifted.paired.equal);
  CHECK(shifted.paired.p_value < 1e-4);
  CHECK_THROWS_AS(compare_windows({A[0]}, {B[0]}, 0.05), std::invalid_argument);
}

namespace {
// Specimen with a level offset: forward 0 -> 30 %, q/p = level + AR(1) noise, 3001 samples.
SpecimenSeries offset_specimen(std::uint64_t seed, double level, double noise, double phi) {
  SpecimenSeries s;
  s.name = "o" + std::to_string(seed);
  gran::numeric::Rng rng(seed);
  auto x = ar1(3001, phi, rng);
  for (int k = 0; k <= 3000; ++k) {
    s.strain.push_back(0.3 * k / 3000.0);
    s.phase.push_back(1);
    s.stress_ratio.push_back(level + noise * x[static_cast<std::size_t>(k)]);
    s.void_ratio.push_back(0.2);
    s.fabric_anisotropy.push_back(0.1);
    s.coordination.push_back(3.6);
  }
  return s;
}
}  // namespace

TEST_CASE("stationarity on specimens: offsets between specimens do not make a stationary state reject") {
  StationarityOptions o;
  o.bootstrap_reps = 200;
  o.size_reps = 200;
  std::vector<SpecimenSeries> sp;
  gran::numeric::Rng lv(99);
  for (std::uint64_t k = 1; k <= 8; ++k) sp.push_back(offset_specimen(k, 0.5 + 0.05 * lv.normal(), 0.05, 0.95));
  auto r = stationarity_and_ergodicity(sp, o)["stationarity"];
  auto& i0 = r["intervals"][0];
  CHECK(i0["specimens"] == 8);
  CHECK(i0["n"] == 4000);
  // the specimen means spread more than the within-specimen noise implies: n_eff from the
  // specimens is far below Sokal's and the batch-means estimate
  CHECK(i0["n_eff"].get<double>() < 0.25 * i0["n_eff_sokal"].get<double>());
  CHECK(i0["between_over_batch_means"].get<double>() > 4);
  // the CI of the mean is the t interval of the 8 specimen means
  Sample m = i0["specimen_means"];
  auto sm = summarize(m);
  CHECK(i0["mean_ci"][0].get<double>() == Approx(sm.mean_lo));
  CHECK(i0["mean"].get<double>() == Approx(sm.mean));
  CHECK(r["tests"][0]["mean"]["test"] == "paired_t");
  // the synthetic check measured the offset and found the paired test near 5 %, the former not
  auto& z = r["tests"][0]["size_synthetic"];
  CHECK(z["model"]["var_between"].get<double>() > 0);
  CHECK(z["model"]["tau_int"].get<double>() > 10);
  CHECK(z["ar1_plus_specimen_offset"]["fraction"].get<double>() < 0.12);
  CHECK(z["ar1_plus_specimen_offset"]["mean_ci_miss"]["fraction"].get<double>() < 0.12);
  CHECK(z["ar1_plus_specimen_offset"]["mean_ci_miss_sokal"]["fraction"].get<double>() > 0.3);
  // split data: 35 balanced splits of 8 specimens, 2 intervals
  auto& sh = r["size_split_data"]["specimen_halves"];
  CHECK(sh["splits"] == 35);
  CHECK(sh["tests"] == 70);
  CHECK(r["size_split_data"]["strain_halves"]["tests"] == 2);
  // fewer than 2 specimens: a clear error
  CHECK_THROWS_WITH(stationarity_and_ergodicity({sp[0]}, o), Catch::Contains("at least 2 specimens"));
}

TEST_CASE("H^cs reaches zero: first strain of the final covering run, with its bracket") {
  // hand-made forward curve: excluded, a single touch at 0.05, excluded again, covered from 0.15 on
  std::vector<double> e{0.01, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30};
  std::vector<double> lo{-2.0, -0.30, -0.40, -0.10, -0.05, -0.02, -0.01};
  std::vector<double> hi{-1.5, 0.01, -0.05, 0.02, 0.03, 0.01, 0.02};
  auto z = reach_zero(e, lo, hi);
  CHECK(z.reached);
  CHECK(z.strain == 0.15);          // not the touch at 0.05
  CHECK(z.last_excluding == 0.10);  // bracket (0.10, 0.15]
  CHECK(z.first_touch == 0.05);
  CHECK(z.covering_run == 4);
  auto j = zero_reach_json(z);
  CHECK(j["bracket"][0] == 0.10);
  CHECK(j["bracket"][1] == 0.15);
  // the last snapshot excludes 0: not reached, however often it touched before
  auto hi2 = hi;
  hi2.back() = -0.001;
  auto n = reach_zero(e, lo, hi2);
  CHECK_FALSE(n.reached);
  CHECK(zero_reach_json(n)["strain"].is_null());
  CHECK(zero_reach_json(n)["bracket"].is_null());
  // covered from the first snapshot on: the lower end of the bracket is open (null)
  std::vector<double> lo3(e.size(), -1), hi3(e.size(), 1);
  auto f = reach_zero(e, lo3, hi3);
  CHECK(f.strain == 0.01);
  CHECK(zero_reach_json(f)["bracket"][0].is_null());
  CHECK(reach_zero({}, {}, {}).reached == false);
}

TEST_CASE("H^cs reaches zero: agreement between families") {
  ZeroReach a, b, c, none;
  a.reached = b.reached = c.reached = true;
  a.last_excluding = 0.10; a.strain = 0.15;
  b.last_excluding = 0.10; b.strain = 0.15;
  c.last_excluding = 0.20; c.strain = 0.25;  // reaches zero two snapshots later
  auto same = family_agreement({{"knn", a}, {"binning", b}}, false);
  CHECK(same["agree"] == true);
  CHECK(same["common_bracket"][0] == 0.10);
  CHECK(same["common_bracket"][1] == 0.15);
  auto differ = family_agreement({{"knn", a}, {"binning", c}}, false);
  CHECK(differ["agree"] == false);
  CHECK(differ["strain_range"][0] == 0.15);
  CHECK(differ["strain_range"][1] == 0.25);
  auto partial = family_agreement({{"knn", a}, {"plugin", none}}, false);
  CHECK(partial["agree"] == false);
  CHECK(partial["not_reached"][0] == "plugin");
  CHECK(family_agreement({{"knn", none}, {"plugin", none}}, false)["agree"] == true);
  CHECK(family_agreement({{"knn", a}}, false)["agree"].is_null());
  // a family with most of its curve missing takes no part
  ZeroReach sparse = c;
  sparse.snapshots = 2;
  sparse.skipped = 20;
  auto inc = family_agreement({{"knn", a}, {"binning", b}, {"plugin", sparse}}, false);
  CHECK(inc["agree"] == true);
  CHECK(inc["families"] == 2);
  CHECK(inc["incomplete"][0] == "plugin");
  // reverse path (decreasing eps11): brackets (5 %, 4 %] and (4.5 %, 3 %] share (4.5 %, 4 %]
  ZeroReach r1, r2;
  r1.reached = r2.reached = true;
  r1.last_excluding = 0.05; r1.strain = 0.04;
  r2.last_excluding = 0.045; r2.strain = 0.03;
  auto rev = family_agreement({{"knn", r1}, {"kde", r2}}, true);
  CHECK(rev["agree"] == true);
  CHECK(rev["common_bracket"][0] == 0.045);
  CHECK(rev["common_bracket"][1] == 0.04);
}

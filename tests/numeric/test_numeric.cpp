// The numeric room against published or hand-computed values.
#include "numeric/periodic.hpp"
#include "numeric/quantile.hpp"
#include "numeric/resample.hpp"
#include "numeric/rng.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

using namespace gran::numeric;

TEST_CASE("xoshiro256** seeded by SplitMix64 gives the reference stream") {
  // seed 0: SplitMix64's state words e220a8397b1dcdaf, ...; xoshiro256**'s first outputs computed
  // by the reference algorithm (Blackman & Vigna, xoshiro256starstar.c) on that state
  Rng r(0);
  CHECK(r.next() == 0x99ec5f36cb75f2b4ULL);
  CHECK(r.next() == 0xbf6e1f784956452aULL);
  CHECK(r.next() == 0x1a5f849d4933e6e0ULL);
  Rng a(42), b(42), c(43);
  bool same = true, differ = false;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    same = same && x == b.next();
    differ = differ || x != c.next();
  }
  CHECK(same);
  CHECK(differ);
}

TEST_CASE("uniform, below and normal have their laws' moments") {
  Rng r(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  std::vector<int> count(10, 0);
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    REQUIRE(u >= 0);
    REQUIRE(u < 1);
    su += u;
    const double z = r.normal();
    sn += z; sn2 += z * z;
    ++count[r.below(10)];
  }
  // mean of U(0,1): sd 1/sqrt(12 n) = 6.5e-4; of N(0,1): sd 1/sqrt(n) = 2.2e-3; 5 sd margins
  CHECK(su / n == Approx(0.5).margin(3.3e-3));
  CHECK(sn / n == Approx(0).margin(0.011));
  CHECK(sn2 / n == Approx(1).margin(5 * std::sqrt(2.0 / n)));
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / 10.0) * (c - n / 10.0) / (n / 10.0);
  CHECK(chi2 < 27.9);  // chi-square 9 df, upper 0.1 %
}

TEST_CASE("type-7 quantile equals R's quantile(x, p)") {
  // R: quantile(c(1, 2, 3, 4, 5, 6, 7, 8, 9, 10), c(0, .25, .5, .9, 1)) = 1, 3.25, 5.5, 9.1, 10
  const std::vector<double> s{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<double> u{7, 3, 10, 1, 9, 2, 8, 5, 4, 6};
  const double p[] = {0, 0.25, 0.5, 0.9, 1}, q[] = {1, 3.25, 5.5, 9.1, 10};
  for (int i = 0; i < 5; ++i) {
    CHECK(quantile7_sorted(s, p[i]) == Approx(q[i]).epsilon(1e-14));
    CHECK(quantile7(u, p[i]) == quantile7_sorted(s, p[i]));
  }
  CHECK(quantile7({4.5}, 0.3) == 4.5);
}

TEST_CASE("resampling draws: bootstrap with replacement, subsample of half without") {
  Rng r(3);
  const auto b = draw(9, r, Resampling::bootstrap);
  CHECK(b.size() == 9);
  CHECK(*std::max_element(b.begin(), b.end()) < 9);
  const auto s = draw(9, r, Resampling::subsampling);
  CHECK(s.size() == 4);
  CHECK(std::is_sorted(s.begin(), s.end()));
  CHECK(std::set<std::size_t>(s.begin(), s.end()).size() == 4);
  // every unit equally likely in a half subsample: 20000 draws of 4 of 9, each unit 4/9
  std::vector<int> hits(9, 0);
  for (int k = 0; k < 20000; ++k) {
    Rng g = replicate_rng(11, k);
    for (std::size_t i : draw(9, g, Resampling::subsampling)) ++hits[i];
  }
  for (int h : hits) CHECK(h / 20000.0 == Approx(4.0 / 9).margin(0.02));  // sd 0.0035
  // replicate r's generator depends on seed + r only
  Rng x = replicate_rng(5, 2), y(7);
  CHECK(x.next() == y.next());
}

TEST_CASE("partition: k disjoint near-equal parts covering every unit, each ascending, seeded") {
  Rng r(4);
  const auto parts = partition(10, 3, r);
  REQUIRE(parts.size() == 3);
  CHECK(parts[0].size() == 4);  // 10 = 4 + 3 + 3: the first n mod k parts get one more
  CHECK(parts[1].size() == 3);
  CHECK(parts[2].size() == 3);
  std::set<std::size_t> all;
  for (const auto& p : parts) {
    CHECK(std::is_sorted(p.begin(), p.end()));
    all.insert(p.begin(), p.end());
  }
  CHECK(all.size() == 10);  // disjoint and covering
  CHECK(*all.rbegin() == 9);
  Rng again(4);
  CHECK(partition(10, 3, again) == parts);  // the same seed, the same parts
  // random: unit 0 lands in part 0 (4 of 10 places) with probability 0.4 (sd of the mean 0.0035)
  int in0 = 0;
  for (int k = 0; k < 20000; ++k) {
    Rng g = replicate_rng(17, k);
    const auto q = partition(10, 3, g);
    in0 += std::find(q[0].begin(), q[0].end(), 0) != q[0].end();
  }
  CHECK(in0 / 20000.0 == Approx(0.4).margin(0.02));
  Rng one(1);
  CHECK(partition(5, 1, one)[0] == std::vector<std::size_t>{0, 1, 2, 3, 4});
  CHECK_THROWS(partition(3, 4, one));
  CHECK_THROWS(partition(3, 0, one));
}

TEST_CASE("periodic axis: wrap into [lo, lo + L) and the minimum image") {
  CHECK(wrap(-0.25, 0, 1) == 0.75);
  CHECK(wrap(2.5, 0, 1) == 0.5);
  CHECK(wrap(1.0, -1, 2) == -1.0);   // hi maps onto lo
  CHECK(wrap(-1e-300, 0, 1) == 0);   // fmod(-tiny) + 1 rounds to 1, folded onto 0, never L
  CHECK(wrap_offset(3.5, 1.0, 2.0) == 0.5);
  CHECK(minimum_image(0.7, 1) == Approx(-0.3).epsilon(1e-15));
  CHECK(minimum_image(-0.2, 1) == -0.2);
  CHECK(minimum_image(5.25, 2) == Approx(-0.75).epsilon(1e-15));
}

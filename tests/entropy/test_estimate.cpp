// estimate_all, the one call behind entropy-estimate: names, degenerate samples, flags on finite
// values (issue 14 "Estimates never mislead"), discrete H^cs with unseen states (issue 16).
#include <catch2/catch.hpp>

#include "entropy/discrete.hpp"
#include "entropy/estimate.hpp"
#include "entropy/family.hpp"
#include "entropy/voronoi.hpp"
#include "numeric/resample.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

namespace {
const EstimateRecord& rec(const std::vector<EstimateRecord>& v, const std::string& name) {
  for (const auto& r : v)
    if (r.estimator == name) return r;
  FAIL("no record " << name);
  return v.front();
}
EstimateSpec continuous(int bootstrap = 0) {
  EstimateSpec s;
  s.estimators = {"binning", "kde", "spacing", "voronoi", "knn"};
  s.bootstrap = bootstrap;
  return s;
}
}  // namespace

TEST_CASE("estimator names: a typo is refused naming the valid ones", "[estimate]") {
  CHECK_NOTHROW(check_estimator_names({"plugin", "knn"}));
  CHECK_THROWS_WITH(check_estimator_names({"knn", "kdee"}),
                    Catch::Contains("'kdee'") && Catch::Contains("plugin, binning, kde, spacing, voronoi, knn"));
  EstimateSpec s;
  s.estimators = {"foo"};
  CHECK_THROWS_AS(estimate_all(normal(50, 1, 1), nullptr, Box::open(1), s), EntropyError);
}

TEST_CASE("degenerate samples: every continuous family refuses, binning included", "[estimate][hard]") {
  // collinear 2-D (y = 2x + 1): the joint has no density; with open and with periodic axes
  // (periodic/bounded axes are whitened per axis, the collinearity check must still run)
  Samples x = normal(1000, 1, 3), c(1000, 2);
  c.col(0) = x.col(0);
  c.col(1) = 2 * x.col(0).array() + 1;
  Box per = Box::open(2);
  per.axes[0] = {-10, 10, Axis::Kind::periodic};
  for (const Box& b : {Box::open(2), per})
    for (const auto& r : estimate_all(c, nullptr, b, continuous()))
      if (r.estimator != "spacing") {
        CHECK_FALSE(r.H.ok);
        CHECK_THAT(r.error, Catch::Contains("collinear"));
      }
  // 40 % of the values tied at one point (an atom): refused by all, with a route that works
  Samples t = normal(1000, 1, 4);
  for (int i = 0; i < 400; ++i) t(i, 0) = 0.5;
  for (const auto& r : estimate_all(t, nullptr, Box::open(1), continuous())) {
    CHECK_FALSE(r.H.ok);
    CHECK_THAT(r.error, Catch::Contains("400 of 1000 observations are tied"));
    CHECK_THAT(r.error, Catch::Contains("w_c h_c"));  // the mixed-entropy route, not a circle to --discrete
  }
}

TEST_CASE("N = 5: values without the requested CI are flagged", "[estimate][hard]") {
  const auto v = estimate_all(normal(5, 1, 5), nullptr, Box::open(1), continuous(20));
  for (const char* name : {"kde", "spacing", "voronoi"}) {
    const auto& r = rec(v, name);
    REQUIRE(r.H.ok);
    CHECK_FALSE(r.has_ci);
    CHECK_THAT(r.H.flag, Catch::Contains("no CI") && Catch::Contains("N = 5"));
  }
  CHECK(rec(v, "binning").has_ci);  // bootstrap resamples of 5 rows still give a CI
  CHECK(rec(v, "binning").H.flag.empty());
  CHECK_FALSE(rec(v, "knn").H.ok);  // k = 4 needs N >= 6
}

TEST_CASE("rows outside a bounded or periodic support flag H itself", "[estimate][hard]") {
  Samples x = uniform(2000, 1, 6);  // on [0, 1]; support said to be [0.1, 0.9]
  for (Axis::Kind k : {Axis::Kind::bounded, Axis::Kind::periodic}) {
    Box b = Box::open(1);
    b.axes[0] = {0.1, 0.9, k};
    EstimateSpec s;
    s.estimators = {"knn", "spacing", "binning"};
    for (const auto& r : estimate_all(x, nullptr, b, s)) {
      REQUIRE(r.H.ok);
      CHECK(r.outside_omega > 300);
      CHECK_THAT(r.H.flag, Catch::Contains("outside the bounded/periodic support"));
      CHECK_FALSE(r.Hu.ok);
    }
  }
  // an open axis: Omega only bounds q^u; H is not flagged, H^u is
  Box o = Box::open(1);
  o.axes[0] = {0.1, 0.9, Axis::Kind::open};
  EstimateSpec s;
  s.estimators = {"knn"};
  const auto r = estimate_all(x, nullptr, o, s)[0];
  CHECK(r.H.flag.empty());
  CHECK_FALSE(r.Hu.ok);
}

TEST_CASE("a box given as the support: H^u of a uniform sample on it is ~0 for every family", "[estimate]") {
  // issue 14: with the box open (only Omega) KDE and Voronoi gave +0.11 / +0.15 here (the
  // density leaks past the edges); with the box as the bounded support all are within 0.05
  const Samples x = uniform(3000, 2, 7);
  Box b = Box::open(2);
  for (auto& a : b.axes) a = {0, 1, Axis::Kind::bounded};
  EstimateSpec s;
  s.estimators = {"binning", "kde", "voronoi", "knn"};
  for (const auto& r : estimate_all(x, nullptr, b, s)) {
    INFO(r.estimator);
    REQUIRE(r.Hu.ok);
    CHECK(std::abs(r.Hu.v) < 0.05);
  }
}

TEST_CASE("plugin H^cs with states unseen in q^cs: finite, on the common support, mass reported", "[estimate][discrete]") {
  // p: 1 x3, 2 x1, 3 x2; q: 1 x2, 2 x2, 4 x4 (state 3 unseen in q).  By hand: S = {1, 2},
  // p~ = (3/4, 1/4), q = (2/8, 2/8): KL_S = 3/4 ln 3; bias (2-1)/(2*4) + (3/4)(3/4)/(2*8/4)
  // + (1/4)(3/4)/(2*8/4) = 0.125 + 0.140625 + 0.046875 = 0.3125
  Samples p(6, 1), q(8, 1);
  p << 1, 1, 1, 2, 3, 3;
  q << 1, 1, 2, 2, 4, 4, 4, 4;
  EstimateSpec s;
  s.estimators = {"plugin"};
  const auto r = estimate_all(p, &q, Box::open(1), s)[0];
  REQUIRE(r.Hcs.ok);
  CHECK(r.Hcs.v == Approx(-(0.75 * std::log(3.0) - 0.3125)).epsilon(1e-12));
  CHECK(r.cs_unsupported_mass == Approx(2.0 / 6).epsilon(1e-12));
  CHECK(r.Hcs.flag.empty());  // 2 rows unseen: Poisson(6/9) tail 0.144, sampling explains it
}

TEST_CASE("plugin H^cs with specimen labels: delete-a-specimen jackknife, by hand", "[estimate][discrete]") {
  // specimen 0: p {1, 1}, q {1, 2}; specimen 1: p {1, 2}, q {2, 2}.
  // all: p (3/4, 1/4), q (1/4, 3/4): KL = 3/4 ln 3 - 1/4 ln 3 = 1/2 ln 3
  // without 0: p (1/2, 1/2), q {2, 2}: state 1 unseen, p~ = 1 on state 2, q_2 = 1: KL_S = 0
  // without 1: p {1, 1}, q (1/2, 1/2): KL = ln 2
  // jackknife: 2 (1/2 ln 3) - (2 - 1)(0 + ln 2)/2 = ln 3 - ln 2 / 2
  Samples p(4, 1), q(4, 1);
  p << 1, 1, 1, 2;
  q << 1, 2, 2, 2;
  Clusters c;
  c.x = {0, 0, 1, 1};
  c.y = {0, 0, 1, 1};
  c.count = 2;
  EstimateSpec s;
  s.estimators = {"plugin"};
  const auto r = estimate_all(p, &q, Box::open(1), s, &c)[0];
  REQUIRE(r.Hcs.ok);
  CHECK(r.Hcs.v == Approx(-(std::log(3.0) - 0.5 * std::log(2.0))).epsilon(1e-12));
  CHECK_THAT(r.note, Catch::Contains("jackknife"));
  s.kl_specimen_jackknife = false;  // the first-order formula: 1/2 ln 3 - [1/8 + (3/4)(3/4)/(8/4) + (1/4)(1/4)/(8*3/4)]
  const auto f = estimate_all(p, &q, Box::open(1), s, &c)[0];
  CHECK(f.Hcs.v == Approx(-(0.5 * std::log(3.0) - (0.125 + 0.28125 + 0.0104166666667))).epsilon(1e-9));
}

TEST_CASE("registry: each family by name, what it supports, in the default order", "[estimate]") {
  const auto& names = estimator_families();
  REQUIRE(names == std::vector<std::string>{"plugin", "binning", "kde", "spacing", "voronoi", "knn"});
  for (const auto& n : names) {
    const Family* f = find_family(n);
    REQUIRE(f);
    CHECK(f->name == n);
    CHECK(f->estimate != nullptr);
  }
  CHECK(find_family("kdee") == nullptr);
  CHECK(find_family("plugin")->data == Family::Data::discrete);
  CHECK(find_family("knn")->data == Family::Data::continuous);
  // the declared limits are what estimate_all refuses
  CHECK(find_family("spacing")->max_dim == 1);
  CHECK(find_family("voronoi")->max_dim == 4);
  EstimateSpec s;
  s.estimators = {"spacing", "plugin"};
  const auto r = estimate_all(normal(200, 2, 4), nullptr, Box::open(2), s);
  CHECK(r[0].error == find_family("spacing")->dim_error);
  CHECK_THAT(r[1].error, Catch::Contains("needs integer data"));
}

TEST_CASE("EstimateCache: the caller's cache gives the records of a fresh computation", "[estimate]") {
  // two p snapshots against one q^cs, as in study mode; Voronoi reuses q's prepared cells
  EstimateSpec s;
  s.estimators = {"voronoi", "kde"};
  s.voronoi_reuse_reference = true;
  const Samples q = normal(800, 2, 21), p1 = normal(600, 2, 22), p2 = normal(600, 2, 23);
  EstimateCache cache;
  for (const Samples* p : {&p1, &p2}) {
    const auto fresh = estimate_all(*p, &q, Box::open(2), s);
    const auto kept = estimate_all(*p, &q, Box::open(2), s, nullptr, &cache);
    REQUIRE(fresh.size() == kept.size());
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      CHECK(fresh[i].Hcs.v == kept[i].Hcs.v);  // bit for bit
      CHECK(fresh[i].H.v == kept[i].H.v);
      CHECK(fresh[i].note == kept[i].note);
    }
  }
  CHECK(cache.voronoi.size() == 1);  // q^cs prepared once, found for the second p
}

TEST_CASE("Voronoi in 3-D above its cap: the mean over disjoint random subsamples, stated, never dropped", "[estimate][voronoi]") {
  // 3-D N(0, I) (h = 1.5 ln(2 pi e)) against q^cs = N(0.5, 1.5^2 I) of 2N rows (KL = 3 (ln 1.5 +
  // 1.25 / 4.5 - 1/2)), the cap lowered to 1000: 6 parts of 500 rows of p and 1000 of q^cs.
  // Tolerances from `voronoi_kl_map --scale 3 3000 20 1000 gauss kl` (20 seeds): H bias -0.023,
  // sd 0.023; H^cs bias +0.087 (the Voronoi KL's bias at parts of 500 rows), sd 0.019; margins
  // bias + 3 sd, rounded up: 0.1 and 0.15.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd m0 = Eigen::VectorXd::Zero(3), m1 = Eigen::VectorXd::Constant(3, 0.5);
  const Samples p = normal(3000, 3, 31);
  Samples q = normal(6000, 3, 32, 1.5);
  q.array() += 0.5;
  const double h = h_normal(I), kl = kl_normal(m0, I, m1, 2.25 * I);
  EstimateSpec s;
  s.estimators = {"voronoi"};
  s.seed = 5;
  s.voronoi_max_n_dd = 1000;
  const Box box = Box::open(3);
  const EstimateRecord r = estimate_all(p, &q, box, s).at(0);
  REQUIRE(r.error.empty());  // the old path threw "skipped: N > cap" and the record had no value
  REQUIRE(r.H.ok);
  REQUIRE(r.Hcs.ok);
  CHECK(r.n == 3000);
  CHECK(r.m == 6000);
  CHECK(std::abs(r.H.v - h) < 0.1);
  CHECK(std::abs(r.Hcs.v + kl) < 0.15);
  CHECK(r.note.find("mean of 6 disjoint random subsamples of 500 rows (q^cs: 1000)") != std::string::npos);
  CHECK(r.note.find("cap of 1000 rows") != std::string::npos);
  // by hand: the parts of numeric::partition under the record's seed (p: stream 0, q^cs: 1)
  gran::numeric::Rng gp = gran::numeric::replicate_rng(5, 0), gq = gran::numeric::replicate_rng(5, 1);
  const auto pp = gran::numeric::partition(3000, 6, gp), pq = gran::numeric::partition(6000, 6, gq);
  double hh = 0, kk = 0;
  for (int j = 0; j < 6; ++j) {
    Samples pj(Eigen::Index(pp[j].size()), 3), qj(Eigen::Index(pq[j].size()), 3);
    for (std::size_t i = 0; i < pp[j].size(); ++i) pj.row(Eigen::Index(i)) = p.row(Eigen::Index(pp[j][i]));
    for (std::size_t i = 0; i < pq[j].size(); ++i) qj.row(Eigen::Index(i)) = q.row(Eigen::Index(pq[j][i]));
    hh += voronoi_entropy(pj, box).value;
    kk += voronoi_kl(pj, qj, box).value;
  }
  CHECK(r.H.v == hh / 6);
  CHECK(r.Hcs.v == -kk / 6);
  // the same seed, the same bytes; another seed, other parts
  CHECK(estimate_all(p, &q, box, s).at(0).H.v == r.H.v);
  s.seed = 6;
  CHECK(estimate_all(p, &q, box, s).at(0).H.v != r.H.v);
  // at or below the cap (the default's regime for the study): the full-N estimate, no note of parts
  s.voronoi_max_n_dd = 6000;
  const EstimateRecord full = estimate_all(p, &q, box, s).at(0);
  CHECK(full.H.v == voronoi_entropy(p, box).value);
  CHECK(full.Hcs.v == -voronoi_kl(p, q, box).value);
  CHECK(full.note.find("subsamples") == std::string::npos);
  // in 1-D and 2-D the cap never applies
  s.voronoi_max_n_dd = 1000;
  const Samples p2 = normal(3000, 2, 33);
  const EstimateRecord r2 = estimate_all(p2, nullptr, Box::open(2), s).at(0);
  CHECK(r2.H.v == voronoi_entropy(p2, Box::open(2)).value);
  CHECK(r2.note.find("subsamples") == std::string::npos);
}

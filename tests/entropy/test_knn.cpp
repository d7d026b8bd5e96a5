#include <catch2/catch.hpp>

#include "entropy/knn.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

TEST_CASE("Kozachenko-Leonenko on analytic cases", "[knn]") {
  SECTION("standard normal 1D") {
    const auto r = knn_entropy(normal(20000, 1, 1), Box::open(1));
    CHECK(r.value == Approx(0.5 * std::log(2 * M_PI * M_E)).margin(0.02));
  }
  SECTION("uniform(0, 3) 1D") {
    CHECK(knn_entropy(uniform(20000, 1, 2, 0, 3), Box::open(1)).value == Approx(std::log(3.0)).margin(0.02));
  }
  SECTION("exponential rate 2: h = 1 - ln 2") {
    CHECK(knn_entropy(exponential(20000, 3, 2), Box::open(1)).value == Approx(1 - std::log(2.0)).margin(0.02));
  }
  for (int d = 2; d <= 4; ++d) {
    DYNAMIC_SECTION("correlated Gaussian d = " << d) {
      const Eigen::MatrixXd S = equicorrelated(d, 0.6) * 2.0;
      CHECK(knn_entropy(correlated(20000, S, 10 + d), Box::open(d)).value == Approx(h_normal(S)).margin(0.03 * d));
    }
  }
}

TEST_CASE("Wang-Kulkarni-Verdu KL between known Gaussians", "[knn]") {
  const int d = 2;
  Eigen::MatrixXd S0 = equicorrelated(d, 0.5), S1 = Eigen::MatrixXd::Identity(d, d) * 2;
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(d), m1 = Eigen::VectorXd::Constant(d, 0.5);
  const Samples X = correlated(10000, S0, 21, &m0), Y = correlated(10000, S1, 22, &m1);
  const double kl = kl_normal(m0, S0, m1, S1);
  CHECK(wkv_kl(X, Y, Box::open(d)).value == Approx(kl).margin(0.03));
  // same distribution: ~0
  CHECK(std::fabs(wkv_kl(X, correlated(10000, S0, 23, &m0), Box::open(d)).value) < 0.03);
}

TEST_CASE("WKV: p contained in q (snapshot pooled into q^cs) is handled, not -inf", "[knn][hard]") {
  const Samples X = normal(3000, 1, 5), Y0 = normal(6000, 1, 6);
  Samples Y(9000, 1);
  Y << X, Y0;
  const auto r = wkv_kl(X, Y, Box::open(1));
  CHECK(r.coincident == 3000);
  CHECK(std::isfinite(r.value));
  CHECK(std::fabs(r.value) < 0.05);
}

TEST_CASE("kNN on a periodic axis uses the minimum image", "[knn]") {
  // uniform on [0, pi) periodic: h = ln pi; near the wrap the plain metric would overestimate.
  Box b = Box::open(1);
  b.axes[0] = {0, M_PI, Axis::Kind::periodic};
  CHECK(knn_entropy(uniform(5000, 1, 8, 0, M_PI), b).value == Approx(std::log(M_PI)).margin(0.03));
  // a von-Mises-like bump centred on the wrap point: same h as centred in the middle
  Samples X = normal(5000, 1, 9, 0.3);
  Samples Xw = X;
  for (Eigen::Index i = 0; i < X.rows(); ++i) Xw(i, 0) = std::fmod(X(i, 0) + 2 * M_PI, M_PI);
  CHECK(knn_entropy(Xw, b).value == Approx(knn_entropy(X, Box::open(1)).value).margin(0.02));
}

TEST_CASE("kNN in 1-D: the sorted search gives the kd-tree's values exactly", "[knn]") {
  KnnOptions fast, tree;
  tree.tree_1d = true;
  Box per = Box::open(1);
  per.axes[0] = {0, M_PI, Axis::Kind::periodic};
  Box half = Box::open(1);
  half.axes[0] = {0, 20, Axis::Kind::bounded};
  for (int k : {1, 4, 7}) {
    fast.k = tree.k = k;
    const Samples X = normal(2000, 1, 30 + k), Y0 = normal(3000, 1, 40 + k, 1.5);
    CHECK(knn_entropy(X, Box::open(1), fast).value == knn_entropy(X, Box::open(1), tree).value);
    CHECK(wkv_kl(X, Y0, Box::open(1), fast).value == wkv_kl(X, Y0, Box::open(1), tree).value);
    // p pooled into q^cs: coincidences counted the same way
    Samples Y(5000, 1);
    Y << X, Y0;
    const KnnResult a = wkv_kl(X, Y, Box::open(1), fast), b = wkv_kl(X, Y, Box::open(1), tree);
    CHECK(a.value == b.value);
    CHECK(a.coincident == 2000);
    CHECK(b.coincident == 2000);
    // periodic axis (images at +-period) and a half-bounded one
    const Samples U = uniform(1500, 1, 50 + k, 0, M_PI), V = uniform(1500, 1, 60 + k, 0, M_PI);
    CHECK(knn_entropy(U, per, fast).value == knn_entropy(U, per, tree).value);
    CHECK(wkv_kl(U, V, per, fast).value == wkv_kl(U, V, per, tree).value);
    const Samples E = X.array().abs() + 0.01;
    CHECK(knn_entropy(E, half, fast).value == knn_entropy(E, half, tree).value);
  }
}

namespace {
// G specimens of clustered rows: each specimen draws `centres` N(0, 1) points and `per` rows
// around each (sd `jitter`): rows of one specimen are dependent (near each other), specimens
// independent; the distribution of a row is N(0, 1 + jitter^2) per axis
Samples clustered(std::size_t G, std::size_t centres, std::size_t per, double jitter, int d, std::uint64_t seed,
                  std::vector<std::uint32_t>& groups) {
  Rng r(seed);
  Samples X(Eigen::Index(G * centres * per), d);
  groups.clear();
  Eigen::Index i = 0;
  for (std::size_t g = 0; g < G; ++g)
    for (std::size_t c = 0; c < centres; ++c) {
      Eigen::VectorXd m(d);
      for (int j = 0; j < d; ++j) m(j) = r.normal();
      for (std::size_t k = 0; k < per; ++k, ++i) {
        for (int j = 0; j < d; ++j) X(i, j) = m(j) + jitter * r.normal();
        groups.push_back(std::uint32_t(g));
      }
    }
  return X;
}
}  // namespace

TEST_CASE("kNN leave-specimen-out: unbiased on dependent rows where the pooled estimators are not", "[knn]") {
  // 8 specimens x 100 centres x 4 rows (jitter 0.005 in 1-D, 0.05 in 2-D); p and q independent
  // draws of the same law: KL = 0, h = 0.5 d ln(2 pi e (1 + jitter^2))
  for (int d : {1, 2}) {
    const double jit = d == 1 ? 0.005 : 0.05;
    std::vector<std::uint32_t> gp, gq;
    const Samples P = clustered(8, 100, 4, jit, d, 11 + d, gp), Q = clustered(8, 200, 4, jit, d, 21 + d, gq);
    const Box b = Box::open(std::size_t(d));
    const double h = 0.5 * d * std::log(2 * M_PI * M_E * (1 + jit * jit));
    const double kl_pooled = wkv_kl(P, Q, b).value, kl_loso = wkv_kl(P, Q, b, {}, gp, gq).value;
    const double h_pooled = knn_entropy(P, b).value, h_loso = knn_entropy(P, b, {}, gp).value;
    INFO("d = " << d << ": KL pooled " << kl_pooled << ", leave-specimen-out " << kl_loso << "; h pooled "
                << h_pooled << ", leave-specimen-out " << h_loso << ", truth " << h);
    // measured (these seeds): KL pooled 0.23 / 0.35, leave-specimen-out 0.026 / -0.006; h pooled
    // -0.16 / -0.29 from the truth, leave-specimen-out +0.046 / +0.068 (d = 1 / 2; the residual:
    // the other specimens' rows are clustered too, so their k nearest are not k independent draws)
    CHECK(kl_pooled > 0.15);             // the k-NN ball of a p row holds its own cluster
    CHECK(std::abs(kl_loso) < 0.04);
    CHECK(h_pooled < h - 0.12);
    CHECK(h_loso == Approx(h).margin(0.08));
  }
  // independent rows: the two agree with each other and with the truth
  std::vector<std::uint32_t> g(4000);
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = std::uint32_t(i % 8);
  const Samples P = normal(4000, 2, 31), Q = normal(4000, 2, 32, 1.5);
  const double kl = std::log(1.5 * 1.5) + 1 / (1.5 * 1.5) - 1;  // KL(N(0,I) || N(0, 2.25 I)), d = 2
  CHECK(wkv_kl(P, Q, Box::open(2), {}, g, g).value == Approx(kl).margin(0.04));
  CHECK(knn_entropy(P, Box::open(2), {}, g).value == Approx(std::log(2 * M_PI * M_E)).margin(0.04));
  // a p row that is a q row (p pooled into q^cs) leaves with its specimen: KL ~ 0, not the bias
  const Samples Pq = Q.topRows(2000);
  std::vector<std::uint32_t> gpq(g.begin(), g.begin() + 2000);
  CHECK(std::abs(wkv_kl(Pq, Q, Box::open(2), {}, gpq, g).value) < 0.03);
  // periodic axis (orientation-like), one group: refused with the reason
  std::vector<std::uint32_t> one(4000, 0);
  CHECK_THROWS_WITH(knn_entropy(P, Box::open(2), {}, one), Catch::Contains("at least 2 groups"));
}

TEST_CASE("kNN rho cache: wkv_kl takes knn_entropy's rho_k, the same bytes as its own search", "[knn]") {
  Box periodic = Box::open(2);
  periodic.axes[1] = {0, 1, Axis::Kind::periodic};
  const std::vector<std::pair<Samples, Box>> cases{{normal(700, 1, 51), Box::open(1)},    // sorted 1-D search
                                                   {normal(700, 3, 52), Box::open(3)},    // kd-tree
                                                   {uniform(700, 2, 53), periodic}};      // images
  for (const auto& [p, box] : cases) {
    const Samples q = p.array() * 0.9 + 0.05;
    std::vector<std::uint32_t> gp(std::size_t(p.rows())), gq(std::size_t(q.rows()));
    for (std::size_t i = 0; i < gp.size(); ++i) gp[i] = std::uint32_t(i % 3);
    for (std::size_t i = 0; i < gq.size(); ++i) gq[i] = std::uint32_t(i % 3);
    KnnRhoCache cache(4);
    KnnOptions o;
    o.rho_cache = &cache;
    knn_entropy(p, box, o);
    knn_entropy(p, box, o, gp);  // leave-specimen-out: another entry
    CHECK(cache.size() == 2);
    const KnnResult fresh = wkv_kl(p, q, box, {}), kept = wkv_kl(p, q, box, o);
    const KnnResult fresh_g = wkv_kl(p, q, box, {}, gp, gq), kept_g = wkv_kl(p, q, box, o, gp, gq);
    CHECK(cache.hits() == 2);
    CHECK(kept.value == fresh.value);  // bit for bit
    CHECK(kept.coincident == fresh.coincident);
    CHECK(kept_g.value == fresh_g.value);
    // other labels, another k or another sample are not the cached rho
    std::vector<std::uint32_t> g2(gp);
    g2[0] = (g2[0] + 1) % 3;
    wkv_kl(p, q, box, o, g2, gq);
    KnnOptions o5 = o;
    o5.k = 5;
    wkv_kl(p, q, box, o5);
    Samples p2 = p;
    p2(0, 0) *= 0.5;
    wkv_kl(p2, q, box, o);
    CHECK(cache.hits() == 2);
  }
}

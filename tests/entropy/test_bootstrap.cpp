#include <catch2/catch.hpp>

#include "entropy/bootstrap.hpp"
#include "entropy/knn.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

TEST_CASE("bootstrap CI of a mean: deterministic and of the right width", "[bootstrap]") {
  const Samples X = normal(400, 1, 3);
  auto mean = [](const Samples& S) { return S.col(0).mean(); };
  const auto a = confidence_interval(X, mean, mean(X), 400, 11, Resampling::bootstrap);
  const auto b = confidence_interval(X, mean, mean(X), 400, 11, Resampling::bootstrap);
  CHECK(a.lo == b.lo);
  CHECK(a.hi == b.hi);
  CHECK(a.se == Approx(1 / std::sqrt(400.0)).epsilon(0.15));
  CHECK(a.lo < mean(X));
  CHECK(a.hi > mean(X));
  const auto s = confidence_interval(X, mean, mean(X), 400, 11, Resampling::subsampling);
  CHECK(s.se == Approx(1 / std::sqrt(400.0)).epsilon(0.2));
}

TEST_CASE("subsampling CI of kNN entropy covers the truth", "[bootstrap][knn]") {
  const Samples X = normal(2000, 1, 4);
  auto f = [](const Samples& S) { return knn_entropy(S, Box::open(1)).value; };
  const double est = f(X);
  const auto ci = confidence_interval(X, f, est, 60, 5, Resampling::subsampling);
  const double H0 = 0.5 * std::log(2 * M_PI * M_E);
  CHECK(ci.lo < H0);
  CHECK(ci.hi > H0);
  CHECK(ci.hi - ci.lo < 0.2);
  CHECK(ci.failed == 0);
  // with-replacement bootstrap creates ties, which kNN refuses: reported as an error, not NaN
  CHECK_THROWS_AS(confidence_interval(X, f, est, 20, 5, Resampling::bootstrap), EntropyError);
}

TEST_CASE("normal (t) CI: formula, and it holds its level with 20 replicates where quantiles do not", "[bootstrap]") {
  auto mean = [](const Samples& S) { return S.col(0).mean(); };
  const double t19 = 2.0930240544083;  // Student t, 19 df, 0.975 quantile
  const Samples X = normal(400, 1, 3);
  const double est = mean(X);
  for (Resampling m : {Resampling::bootstrap, Resampling::subsampling}) {
    const auto n = confidence_interval(X, mean, est, 20, 11, m, 0.95, CiKind::normal);
    const auto q = confidence_interval(X, mean, est, 20, 11, m, 0.95, CiKind::quantile);
    CHECK(n.se == q.se);                                     // the same replicates
    CHECK((n.hi - n.lo) / 2 == Approx(t19 * n.se).epsilon(1e-12));
    CHECK((n.hi + n.lo) / 2 == Approx(est).epsilon(1e-12));  // centred on the (bias-corrected) estimate
  }
  // coverage of the true mean 0 over 400 seeded samples of N = 200, R = 20 subsampling replicates
  int cover_n = 0, cover_q = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    const Samples Y = normal(200, 1, 1000 + std::uint64_t(k));
    const double e = mean(Y);
    const auto n = confidence_interval(Y, mean, e, 20, 7 + std::uint64_t(k), Resampling::subsampling, 0.95, CiKind::normal);
    const auto q = confidence_interval(Y, mean, e, 20, 7 + std::uint64_t(k), Resampling::subsampling, 0.95, CiKind::quantile);
    cover_n += n.lo <= 0 && 0 <= n.hi;
    cover_q += q.lo <= 0 && 0 <= q.hi;
  }
  const double cn = double(cover_n) / trials, cq = double(cover_q) / trials;
  WARN("coverage at 95 %, R = 20: normal (t) " << cn << ", quantile " << cq);
  CHECK(cn >= 0.92);
  CHECK(cn <= 0.98);
  CHECK(cq < cn);
}

// Rows of G specimens sharing a specimen offset u_g ~ N(0, tau^2) (x) and u_g + w_g (y): rows of
// one specimen are dependent, the specimens independent (the study's structure).
struct ClusteredSample {
  Samples X, Y;
  Clusters c;
};
ClusteredSample clustered(std::size_t G, std::size_t n, double tau, double w, std::uint64_t seed) {
  Rng r(seed);
  ClusteredSample s;
  s.X.resize(Eigen::Index(G * n), 1);
  s.Y.resize(Eigen::Index(G * n), 1);
  s.c.count = G;
  for (std::size_t g = 0; g < G; ++g) {
    const double u = tau * r.normal(), v = u + w * r.normal();
    for (std::size_t i = 0; i < n; ++i) {
      s.X(Eigen::Index(g * n + i), 0) = u + r.normal();
      s.Y(Eigen::Index(g * n + i), 0) = v + r.normal();
      s.c.x.push_back(std::uint32_t(g));
      s.c.y.push_back(std::uint32_t(g));
    }
  }
  return s;
}

TEST_CASE("specimen (cluster) resampling holds its level on dependent rows where row resampling does not",
          "[bootstrap]") {
  auto mean = [](const Samples& S) { return S.col(0).mean(); };
  auto diff = [](const Samples& P, const Samples& Q) { return P.col(0).mean() - Q.col(0).mean(); };
  // G = 8 specimens of 200 rows, tau = 0.2: sd of the pooled mean sqrt(tau^2/8 + 1/1600) = 0.075,
  // row resampling sees 0.025 -> expected coverage P(|Z| < 2.09 x 0.025/0.075) ~ 0.52
  const int trials = 300;
  int cover[2][2] = {{0, 0}, {0, 0}}, cover_diff = 0, cover_diff_rows = 0;
  for (int k = 0; k < trials; ++k) {
    const auto s = clustered(8, 200, 0.2, 0.2, 500 + std::uint64_t(k));
    int m = 0;
    for (Resampling method : {Resampling::bootstrap, Resampling::subsampling}) {
      const auto rows = confidence_interval(s.X, mean, mean(s.X), 20, 9 + std::uint64_t(k), method);
      const auto spec = confidence_interval(s.X, mean, mean(s.X), 20, 9 + std::uint64_t(k), method, 0.95,
                                            CiKind::normal, &s.c);
      cover[m][0] += rows.lo <= 0 && 0 <= rows.hi;
      cover[m][1] += spec.lo <= 0 && 0 <= spec.hi;
      if (k == 0) {
        CHECK(spec.clusters == 8);
        CHECK(spec.df == 7);  // t with G - 1 degrees of freedom
        CHECK_FALSE(spec.fallback);
        CHECK(rows.clusters == 0);
      }
      ++m;
    }
    // paired two-sample statistic: the specimen offset u_g cancels, only w_g and the rows remain
    // (sd sqrt(0.04/8 + 2/1600) = 0.079, rows see 0.035); drawing p's and q's specimens independently
    // would keep u_g (sd 0.11: coverage ~0.995), so the upper bound checks the pairing
    const double d0 = diff(s.X, s.Y);
    const auto pd = confidence_interval(s.X, s.Y, diff, d0, 20, 9 + std::uint64_t(k), Resampling::subsampling,
                                        0.95, CiKind::normal, &s.c);
    const auto pr = confidence_interval(s.X, s.Y, diff, d0, 20, 9 + std::uint64_t(k), Resampling::subsampling);
    cover_diff += pd.lo <= 0 && 0 <= pd.hi;
    cover_diff_rows += pr.lo <= 0 && 0 <= pr.hi;
  }
  const double f = 1.0 / trials;
  WARN("coverage at 95 %, 8 specimens: bootstrap rows " << cover[0][0] * f << " specimens " << cover[0][1] * f
       << "; subsampling rows " << cover[1][0] * f << " specimens " << cover[1][1] * f
       << "; paired difference rows " << cover_diff_rows * f << " specimens " << cover_diff * f);
  for (int m = 0; m < 2; ++m) {
    CHECK(cover[m][0] * f < 0.7);
    CHECK(cover[m][1] * f >= 0.91);
    CHECK(cover[m][1] * f <= 0.99);
  }
  CHECK(cover_diff * f >= 0.91);
  CHECK(cover_diff * f <= 0.99);
  CHECK(cover_diff_rows * f < 0.75);
}

TEST_CASE("specimen resampling: fewer than kMinClusters specimens fall back to rows, flagged", "[bootstrap]") {
  auto mean = [](const Samples& S) { return S.col(0).mean(); };
  const auto s = clustered(kMinClusters - 1, 50, 0.2, 0.1, 3);
  const auto rows = confidence_interval(s.X, mean, mean(s.X), 20, 4, Resampling::bootstrap);
  const auto fb = confidence_interval(s.X, mean, mean(s.X), 20, 4, Resampling::bootstrap, 0.95, CiKind::normal, &s.c);
  CHECK(fb.fallback);
  CHECK(fb.clusters == 0);
  CHECK(fb.lo == rows.lo);
  CHECK(fb.hi == rows.hi);
  // labels must match the rows
  Clusters bad = s.c;
  bad.count = 8;
  bad.x.pop_back();
  CHECK_THROWS_AS(confidence_interval(s.X, mean, mean(s.X), 20, 4, Resampling::bootstrap, 0.95, CiKind::normal, &bad),
                  EntropyError);
}

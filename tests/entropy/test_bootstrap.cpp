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

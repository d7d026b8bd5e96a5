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

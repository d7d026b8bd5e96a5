// The hard cases of issue #7: each ends in a correct result or a clear error, never NaN/-inf.
#include <catch2/catch.hpp>

#include "entropy/binning.hpp"
#include "entropy/discrete.hpp"
#include "entropy/kde.hpp"
#include "entropy/knn.hpp"
#include "entropy/spacing.hpp"
#include "entropy/voronoi.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

static const double H_N01 = 0.5 * std::log(2 * M_PI * M_E);

TEST_CASE("ties: zero velocities of stuck particles are refused with the reason", "[hard]") {
  Samples v = normal(1000, 1, 1);
  for (int i = 0; i < 200; ++i) v(i, 0) = 0.0;  // 20 % stuck
  const Box b = Box::open(1);
  CHECK_THROWS_WITH(knn_entropy(v, b), Catch::Contains("200 of 1000 observations are tied"));
  CHECK_THROWS_WITH(m_spacing_entropy(v), Catch::Contains("atom"));
  CHECK_THROWS_WITH(kde_entropy(v, b), Catch::Contains("tied"));
  CHECK_THROWS_WITH(voronoi_entropy(v, b), Catch::Contains("tied"));
  // binning too (its histogram is finite, the differential entropy of an atom is not); the
  // message gives the mixed-entropy route, not "--discrete" (which refuses non-integer data)
  CHECK_THROWS_WITH(binned_entropy(v, b), Catch::Contains("tied") && Catch::Contains("w_c h_c"));
  BinningOptions resample;
  resample.refuse_degenerate = false;  // bootstrap resamples of a checked sample
  CHECK(std::isfinite(binned_entropy(v, b, resample).value));
}

TEST_CASE("tie report and p-in-q row matching: 1-D fast path and d-dim path agree with counting", "[hard]") {
  // 1-D: values 0, 1, 1, 2, 2, 2, -0 (equal to 0): tied rows 2 + 2 + 3 = 7, largest group three 2s
  Samples x(7, 1);
  x << 0.0, 1.0, 1.0, 2.0, 2.0, 2.0, -0.0;
  TieReport t = find_ties(x);
  CHECK(t.n_tied_rows == 7);
  CHECK(t.largest_group == 3);
  CHECK(t.most_common_value == 2.0);
  // the same as rows of a 2-D sample with a constant second column
  Samples x2(7, 2);
  x2.col(0) = x.col(0);
  x2.col(1).setConstant(5.0);
  t = find_ties(x2);
  CHECK(t.n_tied_rows == 7);
  CHECK(t.largest_group == 3);
  // matching: a row of X equal to a row of Y (bitwise -0 and +0 count as equal, as ==)
  Samples y(3, 2), p(4, 2);
  y << 1, 2, -0.0, 3, 7, 7;
  p << 7, 7, 0.0, 3, 1, 2.5, 1, 2;
  const std::vector<Eigen::Index> m = match_rows(p, y);
  REQUIRE(m.size() == 4);
  CHECK(m[0] == 2);
  CHECK(m[1] == 1);
  CHECK(m[2] == -1);
  CHECK(m[3] == 0);
}

TEST_CASE("integer data to a continuous estimator: refused, or dequantised explicitly", "[hard]") {
  Rng rng(3);
  Samples z(5000, 1);
  for (int i = 0; i < 5000; ++i) z(i, 0) = double(3 + rng.below(4));  // coordination-like, 3..6
  const Box b = Box::open(1);
  CHECK_THROWS_WITH(knn_entropy(z, b), Catch::Contains("integers"));
  CHECK_THROWS_WITH(kde_entropy(z, b), Catch::Contains("--discrete"));
  CHECK_THROWS_WITH(binned_entropy(z, b), Catch::Contains("integers"));
  // dequantised with w = 1: h = H_discrete + ln 1 = ln 4 exactly in expectation
  const Samples y = dequantise(z, {1.0}, 11);
  const double H = discrete_entropy(count_states(z)).plugin;
  CHECK(m_spacing_entropy(y).value == Approx(H).margin(0.03));
  CHECK(knn_entropy(y, b).value == Approx(H).margin(0.05));
}

TEST_CASE("heavy tails: Cauchy, h = ln(4 pi)", "[hard]") {
  const Samples x = cauchy(10000, 5);
  const Box b = Box::open(1);
  CHECK(m_spacing_entropy(x).value == Approx(std::log(4 * M_PI)).margin(0.05));
  CHECK(knn_entropy(x, b).value == Approx(std::log(4 * M_PI)).margin(0.05));
  const auto v = voronoi_entropy(x, b);
  CHECK(v.map.find("Cauchy") != std::string::npos);  // |z| >= 8: the heavy-tail map
  CHECK(v.value == Approx(std::log(4 * M_PI)).margin(0.05));
  const double k = kde_entropy(x, b).value;
  CHECK(std::isfinite(k));
  CHECK(k == Approx(std::log(4 * M_PI)).margin(0.15));
}

TEST_CASE("bounded support: uniform on [0, 1], every family", "[hard]") {
  const Samples x = uniform(10000, 1, 6);
  Box b = Box::open(1);
  b.axes[0] = {0, 1, Axis::Kind::bounded};
  CHECK(m_spacing_entropy(x).value == Approx(0).margin(0.01));
  CHECK(knn_entropy(x, b).value == Approx(0).margin(0.02));
  CHECK(kde_entropy(x, b).value == Approx(0).margin(0.02));
  CHECK(voronoi_entropy(x, b).value == Approx(0).margin(0.01));
  CHECK(binned_entropy(x, b).value == Approx(0).margin(0.01));
  // H^u on that box is ~0 too (most disordered)
  CHECK(voronoi_entropy(x, b).value - b.log_volume() == Approx(0).margin(0.01));
}

TEST_CASE("axes whose scales differ by 1e4: estimates shift by exactly ln 1e4", "[hard]") {
  const Eigen::MatrixXd S = equicorrelated(2, 0.5);
  const Samples X = correlated(5000, S, 7);
  Samples Y = X;
  Y.col(1) *= 1e4;
  const Box b = Box::open(2);
  const double l = std::log(1e4);
  CHECK(knn_entropy(Y, b).value == Approx(knn_entropy(X, b).value + l).margin(1e-9));
  CHECK(kde_entropy(Y, b).value == Approx(kde_entropy(X, b).value + l).margin(1e-6));
  CHECK(voronoi_entropy(Y, b).value == Approx(voronoi_entropy(X, b).value + l).margin(1e-6));
  CHECK(binned_entropy(Y, b).value == Approx(binned_entropy(X, b).value + l).margin(1e-9));
  CHECK(kde_entropy(Y, b).value == Approx(h_normal(S) + l).margin(0.06));
}

TEST_CASE("collinear joint samples: clear error, the density does not exist", "[hard]") {
  Samples X = normal(1000, 2, 8);
  X.col(1) = 2 * X.col(0).array() + 1;
  const Box b = Box::open(2);
  CHECK_THROWS_WITH(knn_entropy(X, b), Catch::Contains("collinear"));
  CHECK_THROWS_WITH(kde_entropy(X, b), Catch::Contains("collinear"));
  CHECK_THROWS_WITH(voronoi_entropy(X, b), Catch::Contains("collinear"));
  Samples C = normal(1000, 2, 9);
  C.col(1).setConstant(3.0);
  CHECK_THROWS_WITH(knn_entropy(C, b), Catch::Contains("constant"));
}

TEST_CASE("rows_distinct (CI replicates) skips only the tie check: the same values, the column checks kept", "[hard]") {
  const Samples X = normal(400, 2, 21), Y = normal(600, 2, 22);
  const Box b = Box::open(2);
  KnnOptions kn, knd;
  knd.rows_distinct = true;
  KdeOptions kd, kdd;
  kdd.rows_distinct = true;
  CHECK(knn_entropy(X, b, knd).value == knn_entropy(X, b, kn).value);
  CHECK(wkv_kl(X, Y, b, knd).value == wkv_kl(X, Y, b, kn).value);
  CHECK(kde_entropy(X, b, kdd).value == kde_entropy(X, b, kd).value);
  CHECK(kde_kl(X, Y, b, kdd).value == kde_kl(X, Y, b, kd).value);
  CHECK(voronoi_entropy(X, b, true).value == voronoi_entropy(X, b).value);
  CHECK(voronoi_kl(X, Y, b, true).value == voronoi_kl(X, Y, b).value);
  // a tied sample is refused without the flag (the flag is the caller's promise that it has none)
  Samples T = X;
  T.row(1) = T.row(0);
  CHECK_THROWS_WITH(knn_entropy(T, b), Catch::Contains("tied"));
  // a constant column is refused with it too
  Samples C = X;
  C.col(1).setConstant(3.0);
  CHECK_THROWS_WITH(knn_entropy(C, b, knd), Catch::Contains("constant"));
  CHECK_THROWS_WITH(kde_entropy(C, b, kdd), Catch::Contains("constant"));
  CHECK_THROWS_WITH(voronoi_entropy(C, b, true), Catch::Contains("constant"));
}

TEST_CASE("N < 10: results where defined, clear errors below the minimum", "[hard]") {
  const Samples x = normal(8, 1, 10);
  const Box b = Box::open(1);
  CHECK(std::isfinite(knn_entropy(x, b).value));       // k = 4 needs N >= 6
  CHECK(std::isfinite(m_spacing_entropy(x).value));    // m = 2, 2m < N
  CHECK(std::isfinite(kde_entropy(x, b).value));
  CHECK(std::isfinite(voronoi_entropy(x, b).value));
  const Samples t = normal(3, 1, 11);
  CHECK_THROWS_WITH(knn_entropy(t, b), Catch::Contains("at least 6"));
  CHECK_THROWS_WITH(m_spacing_entropy(t), Catch::Contains("at least 4"));
  CHECK_THROWS_AS(discrete_entropy(Histogram{}), EntropyError);
}

TEST_CASE("p with mass where q^cs has none", "[hard]") {
  // discrete: flagged +inf (see test_discrete); continuous kNN/KDE/Voronoi stay finite and large
  const Samples p = uniform(2000, 1, 12, 0, 2), q = uniform(2000, 1, 13, 0, 1);
  const Box b = Box::open(1);
  const double kl_knn = wkv_kl(p, q, b).value;
  CHECK(std::isfinite(kl_knn));
  CHECK(kl_knn > 0.5);
  const auto kb = binned_kl(p, q, b);
  CHECK_FALSE(kb.finite);
  CHECK(kb.p_mass_unsupported == Approx(0.5).margin(0.05));
  CHECK(std::isfinite(kde_kl(p, q, b).value));
}

TEST_CASE("NaN in the input: clear error naming the row", "[hard]") {
  Samples x = normal(100, 2, 14);
  x(17, 1) = NAN;
  const Box b = Box::open(2);
  CHECK_THROWS_WITH(knn_entropy(x, b), Catch::Contains("row 17"));
  CHECK_THROWS_WITH(kde_entropy(x, b), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(voronoi_entropy(x, b), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(binned_entropy(x, b), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(count_states(x), Catch::Contains("non-finite"));
  Samples y = normal(100, 1, 15);
  y(3, 0) = INFINITY;
  CHECK_THROWS_WITH(m_spacing_entropy(y), Catch::Contains("non-finite"));
}

#include <catch2/catch.hpp>

#include "entropy/spacing.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

TEST_CASE("m-spacing: exactly unbiased for uniforms (mean over replicates)", "[spacing]") {
  double mean = 0;
  const int R = 200;
  for (int r = 0; r < R; ++r) mean += m_spacing_entropy(uniform(100, 1, 100 + r, 0, 2)).value / R;
  CHECK(mean == Approx(std::log(2.0)).margin(0.01));  // sd of the mean ~ 0.004
}

TEST_CASE("m-spacing on analytic cases", "[spacing]") {
  CHECK(m_spacing_entropy(normal(20000, 1, 1)).value == Approx(0.5 * std::log(2 * M_PI * M_E)).margin(0.015));
  CHECK(m_spacing_entropy(exponential(20000, 3, 0.5)).value == Approx(1 + std::log(2.0)).margin(0.015));
  CHECK(m_spacing_entropy(cauchy(20000, 4)).value == Approx(std::log(4 * M_PI)).margin(0.04));
}

TEST_CASE("m-spacing periodic axis", "[spacing]") {
  Axis a{0, M_PI, Axis::Kind::periodic};
  CHECK(m_spacing_entropy(uniform(5000, 1, 8, 0, M_PI), a).value == Approx(std::log(M_PI)).margin(0.01));
  Samples X = normal(5000, 1, 9, 0.3);
  for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, 0) = std::fmod(X(i, 0) + 2 * M_PI, M_PI);
  CHECK(m_spacing_entropy(X, a).value == Approx(0.5 * std::log(2 * M_PI * M_E * 0.09)).margin(0.03));
}

// The window rule m = max(2, round(N^(1/3)/2)) against the efficiency floor sd(ln f(X))/sqrt(N)
// (the sd of an efficient estimator) on the bench's bimodal mixture 0.5 N(-2,1) + 0.5 N(2,1) at
// N = 1e4 (the cell where 3 bench replicates had suggested a miss), and against m = sqrt(N)
// (scipy's default, Grzegorzewski & Wieczorkowski 1999).
TEST_CASE("m-spacing window rule: RMSE at the efficiency floor on the bimodal mixture", "[spacing]") {
  auto f = [](double x) { return 0.5 * (std::exp(-0.5 * (x + 2) * (x + 2)) + std::exp(-0.5 * (x - 2) * (x - 2))) / std::sqrt(2 * M_PI); };
  double m1 = 0, m2 = 0;  // E ln f, E (ln f)^2 by the midpoint rule
  const int Q = 200000;
  for (int i = 0; i < Q; ++i) {
    const double x = -15 + 30 * (i + 0.5) / Q, fx = f(x), w = 30.0 / Q;
    if (fx > 0) { m1 += w * fx * std::log(fx); m2 += w * fx * std::log(fx) * std::log(fx); }
  }
  const double H = -m1, sd1 = std::sqrt(m2 - m1 * m1);
  const std::size_t N = 10000;
  const int R = 40;
  double se_rule = 0, se_sqrt = 0;
  for (int r = 0; r < R; ++r) {
    Samples X = normal(N, 1, 500 + r);
    Rng side(900 + r);
    for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, 0) += side.uniform() < 0.5 ? -2 : 2;
    const auto a = m_spacing_entropy(X);
    CHECK(a.m == 11);
    se_rule += std::pow(a.value - H, 2) / R;
    se_sqrt += std::pow(m_spacing_entropy(X, {}, 100).value - H, 2) / R;
  }
  const double floor = sd1 / std::sqrt(double(N));
  INFO("floor " << floor << " rmse(rule) " << std::sqrt(se_rule) << " rmse(sqrt N) " << std::sqrt(se_sqrt));
  CHECK(std::sqrt(se_rule) < 1.25 * floor);
  CHECK(std::sqrt(se_rule) < 0.7 * std::sqrt(se_sqrt));
}

TEST_CASE("m-spacing ties: refused on the line and modulo the period", "[spacing][hard]") {
  Samples X = uniform(200, 1, 31, 0, 1);
  X(7, 0) = X(3, 0);
  CHECK_THROWS_WITH(m_spacing_entropy(X), Catch::Contains("2 of 200 observations are tied"));
  Samples Y = uniform(200, 1, 32, 0, 1);
  Y(5, 0) = Y(9, 0) + 1;  // the same point on a circle of period 1, not a tie on the line
  CHECK_THROWS_WITH(m_spacing_entropy(Y, Axis{0, 1, Axis::Kind::periodic}), Catch::Contains("modulo the period"));
  CHECK_NOTHROW(m_spacing_entropy(Y));
}

TEST_CASE("radix_sort / radix_order: std::sort's values, a stable ascending order", "[spacing]") {
  Rng r(31);
  std::vector<double> v;
  for (int i = 0; i < 3000; ++i) v.push_back((r.uniform() - 0.3) * std::pow(10.0, int(r.below(12)) - 6));
  v.push_back(0.0); v.push_back(-0.0); v.push_back(v[5]); v.push_back(-1e300); v.push_back(1e-310);
  std::vector<double> a = v, b = v;
  std::sort(a.begin(), a.end());
  radix_sort(b);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i] == b[i]);
  std::vector<std::size_t> idx(v.size());
  radix_order(v.data(), idx);
  for (std::size_t i = 1; i < idx.size(); ++i) {
    CHECK(v[idx[i - 1]] <= v[idx[i]]);
    if (v[idx[i - 1]] == v[idx[i]] && std::signbit(v[idx[i - 1]]) == std::signbit(v[idx[i]])) CHECK(idx[i - 1] < idx[i]);
  }
}

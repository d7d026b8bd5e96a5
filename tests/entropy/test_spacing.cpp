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

#include <catch2/catch.hpp>

#include "entropy/binning.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

TEST_CASE("binning: hand-computed Jacobian term", "[binning]") {
  // 8 points in [0, 4): FD width 2 IQR N^{-1/3} ... use Scott on a symmetric sample and check
  // h = H_bins + ln w against a direct count.
  Samples X(8, 1);
  X << 0.1, 0.2, 1.1, 1.2, 2.1, 2.2, 3.1, 3.9;
  Box b = Box::open(1);
  b.axes[0] = {0, 4, Axis::Kind::bounded};
  BinningOptions o;
  o.miller_madow = false;
  const auto r = binned_entropy(X, b, o);
  // bins tile [0, 4] exactly: w = 4 / ceil(4 / w_FD)
  const double w = r.width[0];
  REQUIRE(std::fabs(4 / w - std::round(4 / w)) < 1e-12);
  const auto g = make_grid(X, b, o.rule);
  const auto h = bin_counts(X, g);
  double H = 0;
  for (const auto& kv : h.counts) H -= kv.second / 8 * std::log(kv.second / 8);
  CHECK(r.value == Approx(H + std::log(w)).epsilon(1e-14));
}

TEST_CASE("binning on analytic cases (Miller-Madow on)", "[binning]") {
  const Box o1 = Box::open(1);
  CHECK(binned_entropy(normal(50000, 1, 1), o1).value == Approx(0.5 * std::log(2 * M_PI * M_E)).margin(0.02));
  Box u = Box::open(1);
  u.axes[0] = {0, 3, Axis::Kind::bounded};
  CHECK(binned_entropy(uniform(50000, 1, 2, 0, 3), u).value == Approx(std::log(3.0)).margin(0.01));
  Box e = Box::open(1);
  e.axes[0] = {0, 1e9, Axis::Kind::open};
  CHECK(binned_entropy(exponential(50000, 3), o1).value == Approx(1.0).margin(0.03));
  const Eigen::MatrixXd S = equicorrelated(2, 0.5);
  CHECK(binned_entropy(correlated(50000, S, 4), Box::open(2)).value == Approx(h_normal(S)).margin(0.06));
}

TEST_CASE("binning KL between Gaussians, and flagged +inf on empty q bins", "[binning][hard]") {
  Eigen::MatrixXd S0 = Eigen::MatrixXd::Identity(1, 1), S1 = S0 * 4;
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(1), m1 = m0;
  const double kl = kl_normal(m0, S0, m1, S1);
  const auto r = binned_kl(normal(50000, 1, 5), normal(50000, 1, 6, 2.0), Box::open(1));
  REQUIRE(r.finite);
  CHECK(r.kl_bias_corrected == Approx(kl).margin(0.02));
  // q narrower than p: empty q bins under p -> +inf, flagged
  const auto bad = binned_kl(normal(2000, 1, 7, 2.0), normal(2000, 1, 8, 0.5), Box::open(1));
  CHECK_FALSE(bad.finite);
  CHECK(bad.kl == std::numeric_limits<double>::infinity());
  CHECK(bad.p_mass_unsupported > 0.1);
}

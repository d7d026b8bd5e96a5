#include <catch2/catch.hpp>

#include "entropy/kde.hpp"
#include "samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

static const double H_N01 = 0.5 * std::log(2 * M_PI * M_E);

TEST_CASE("dpik reproduces KernSmooth::dpik / ks::hpi", "[kde]") {
  // R: u <- ((1:1000)*0.6180339887498949) %% 1; x <- log(u/(1-u)); hpi(x)  -> 0.443467633195
  Eigen::VectorXd x(1000);
  for (int i = 1; i <= 1000; ++i) {
    const double u = std::fmod(i * 0.6180339887498949, 1.0);
    x(i - 1) = std::log(u / (1 - u));
  }
  CHECK(dpik(x) == Approx(0.443467633195).epsilon(1e-9));
}

TEST_CASE("KDE entropy on analytic cases", "[kde]") {
  CHECK(kde_entropy(normal(20000, 1, 1), Box::open(1)).value == Approx(H_N01).margin(0.015));
  // bounded support: uniform(0, 2) with reflection at both ends
  Box u = Box::open(1);
  u.axes[0] = {0, 2, Axis::Kind::bounded};
  const auto ru = kde_entropy(uniform(20000, 1, 2, 0, 2), u);
  CHECK(ru.value == Approx(std::log(2.0)).margin(0.02));
  // without the reflection the boundary loss is large
  const double open_err = kde_entropy(uniform(20000, 1, 2, 0, 2), Box::open(1)).value - std::log(2.0);
  CHECK(open_err > 0.01);
  CHECK(std::fabs(ru.value - std::log(2.0)) < 0.3 * open_err);
  // exponential: bounded below at 0 (void-ratio-like), h = 1
  Box e = Box::open(1);
  e.axes[0] = {0, INFINITY, Axis::Kind::bounded};
  CHECK(kde_entropy(exponential(20000, 3), e).value == Approx(1.0).margin(0.03));
  e.axes[0].hi = 1000;  // a far upper end of Omega (study default style) changes nothing
  CHECK(kde_entropy(exponential(20000, 3), e).value == Approx(1.0).margin(0.03));
  for (int d = 2; d <= 4; ++d) {
    DYNAMIC_SECTION("correlated Gaussian d = " << d) {
      const Eigen::MatrixXd S = equicorrelated(d, 0.6) * 3.0;
      const auto r = kde_entropy(correlated(6000, S, 30 + d), Box::open(d));
      CHECK(r.value == Approx(h_normal(S)).margin(0.04 * d));
      CHECK(r.H.rows() == d);
    }
  }
}

TEST_CASE("KDE binned evaluation agrees with the exact kd-tree sum", "[kde]") {
  for (int d = 1; d <= 2; ++d) {
    const Samples X = correlated(3000, equicorrelated(d, 0.5), 40 + d);
    KdeOptions b, x;
    b.eval = KdeOptions::Eval::binned;
    x.eval = KdeOptions::Eval::exact;
    const auto rb = kde_entropy(X, Box::open(d), b), rx = kde_entropy(X, Box::open(d), x);
    CHECK(rb.binned);
    CHECK_FALSE(rx.binned);
    CHECK(rb.h == rx.h);
    CHECK(rb.value == Approx(rx.value).margin(2e-3));
  }
  // periodic and reflected axes, both paths
  Box b2 = Box::open(2);
  b2.axes[0] = {0, M_PI, Axis::Kind::periodic};
  b2.axes[1] = {0, INFINITY, Axis::Kind::bounded};
  Samples X(3000, 2);
  X.col(0) = uniform(3000, 1, 50, 0, M_PI).col(0);
  X.col(1) = exponential(3000, 51).col(0);
  KdeOptions b, x;
  b.eval = KdeOptions::Eval::binned;
  x.eval = KdeOptions::Eval::exact;
  const double vb = kde_entropy(X, b2, b).value, vx = kde_entropy(X, b2, x).value;
  CHECK(vb == Approx(vx).margin(3e-3));
  CHECK(vb == Approx(std::log(M_PI) + 1.0).margin(0.05));
}

TEST_CASE("KDE wrapped kernel on a periodic axis (orientation mod pi)", "[kde]") {
  Box b = Box::open(1);
  b.axes[0] = {0, M_PI, Axis::Kind::periodic};
  CHECK(kde_entropy(uniform(10000, 1, 8, 0, M_PI), b).value == Approx(std::log(M_PI)).margin(0.01));
  Samples X = normal(10000, 1, 9, 0.3);
  for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, 0) = std::fmod(X(i, 0) + 2 * M_PI, M_PI);
  CHECK(kde_entropy(X, b).value == Approx(0.5 * std::log(2 * M_PI * M_E * 0.09)).margin(0.03));
}

TEST_CASE("KDE KL between known Gaussians", "[kde]") {
  Eigen::MatrixXd S0 = Eigen::MatrixXd::Identity(1, 1), S1 = S0 * 4;
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(1), m1 = Eigen::VectorXd::Constant(1, 1.0);
  const double kl = kl_normal(m0, S0, m1, S1);
  CHECK(kde_kl(correlated(10000, S0, 60, &m0), correlated(10000, S1, 61, &m1), Box::open(1)).value ==
        Approx(kl).margin(0.02));
  const int d = 2;
  Eigen::MatrixXd T0 = equicorrelated(d, 0.5), T1 = Eigen::MatrixXd::Identity(d, d) * 2;
  Eigen::VectorXd n0 = Eigen::VectorXd::Zero(d), n1 = Eigen::VectorXd::Constant(d, 0.5);
  CHECK(kde_kl(correlated(8000, T0, 62, &n0), correlated(8000, T1, 63, &n1), Box::open(d)).value ==
        Approx(kl_normal(n0, T0, n1, T1)).margin(0.04));
}

TEST_CASE("KDE: Cauchy heavy tails give a finite entropy (fixed-h KDE is biased up here)", "[kde][hard]") {
  const auto r = kde_entropy(cauchy(20000, 4), Box::open(1));
  CHECK(std::isfinite(r.value));
  CHECK(r.isolated_points > 0);  // the 1-NN guard was needed
  // measured +0.085 at N = 20000 (a single global bandwidth oversmooths the tails' gaps);
  // documented in ESTIMATORS.md: prefer spacings / kNN for heavy tails.
  CHECK(r.value == Approx(std::log(4 * M_PI)).margin(0.12));
}

TEST_CASE("KDE on near-uniform orientations: plug-in falls back to the normal-scale rule, never throws", "[kde][hard]") {
  Box b = Box::open(1);
  b.axes[0] = {0, M_PI, Axis::Kind::periodic};
  int fallbacks = 0;
  for (int s = 0; s < 12; ++s) {
    const auto r = kde_entropy(uniform(300, 1, 200 + s, 0, M_PI), b);
    fallbacks += r.selector.find("normal-scale") != std::string::npos;
    CHECK(r.value == Approx(std::log(M_PI)).margin(0.06));
  }
  CHECK(fallbacks > 0);  // the wrong-sign functional does occur on a flat density
}

TEST_CASE("KDE KL with p pooled into q^cs: ~0 (q left-one-out at the shared points)", "[kde][hard]") {
  for (int d = 1; d <= 2; ++d) {
    const Samples X = normal(3000, std::size_t(d), 60 + d), Z = normal(6000, std::size_t(d), 70 + d);
    Samples Y(9000, d);
    Y << X, Z;
    const auto r = kde_kl(X, Y, Box::open(std::size_t(d)));
    CHECK(r.coincident == 3000);
    CHECK(std::fabs(r.value) < 0.03);
  }
}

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

TEST_CASE("KDE sparse points of a binned estimate: direct scan and sorted images agree with the exact path", "[kde][hard]") {
  // outliers far in the tails: their binned LOO value is their own spike, so they get exact sums
  // (and the 1-NN guard); 3 outliers take the direct scan, 40 the sorted images + kd-tree
  for (int n_out : {3, 40}) {
    Samples X = normal(3000, 1, 77);
    for (int k = 0; k < n_out; ++k) X(k, 0) = (k % 2 ? -1.0 : 1.0) * (9.0 + 3.0 * k);
    KdeOptions b, x;
    x.eval = KdeOptions::Eval::exact;
    const auto rb = kde_entropy(X, Box::open(1), b), rx = kde_entropy(X, Box::open(1), x);
    REQUIRE(rb.binned);
    CHECK(rb.fallback_points >= std::size_t(n_out));  // plus a natural tail point or two
    CHECK(rb.isolated_points == std::size_t(n_out));
    CHECK(rx.isolated_points == std::size_t(n_out));
    CHECK(rb.value == Approx(rx.value).margin(2e-4));
  }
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
  // exact minimum-image pair sums: the wrong-sign functional does occur on a flat density
  KdeOptions x;
  x.functionals = KdeOptions::Functionals::exact;
  int fallbacks = 0;
  for (int s = 0; s < 12; ++s) {
    const auto r = kde_entropy(uniform(300, 1, 200 + s, 0, M_PI), b, x);
    fallbacks += r.selector.find("normal-scale") != std::string::npos;
    CHECK(r.value == Approx(std::log(M_PI)).margin(0.06));
  }
  CHECK(fallbacks > 0);
  // binned with the wrapped kernel: psi_6 = sum_k |c_k|^2 (-k^6) e^{-g^2 k^2 / 2} (Fourier) is never
  // positive and psi_4 never negative, so the plug-in is defined; a flat density gets a large h
  for (int s = 0; s < 12; ++s) {
    const auto r = kde_entropy(uniform(300, 1, 200 + s, 0, M_PI), b);
    CHECK(std::isfinite(r.h));
    CHECK(r.value == Approx(std::log(M_PI)).margin(0.06));
  }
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

// D^r phi_s(0) for the 1-D N(0, s^2) density, r even: (-1)^{r/2} (r-1)!! / (s^{r+1} sqrt(2 pi)).
static double dphi0(int r, double s) {
  double of = 1;
  for (int k = r - 1; k > 1; k -= 2) of *= k;
  return ((r / 2) % 2 ? -1.0 : 1.0) * of / (std::pow(s, r + 1) * std::sqrt(2 * M_PI));
}
// psi_r(g) of N(0, sigma^2 I) smoothed by phi_g: int D^r phi_g(x - y) f(x) f(y) = D^r phi_{2 sigma^2 + g^2}(0),
// a product over the axes (g -> 0: psi_4 = 3/(8 sqrt(pi) sigma^5), psi_6 = -15/(16 sqrt(pi) sigma^7)).
static double psi_normal(const std::vector<int>& r, double sigma, double g) {
  double a = 1;
  for (int v : r) a *= dphi0(v, std::sqrt(2 * sigma * sigma + g * g));
  return a;
}
// A noise-free "sample" of N(0, 1): the n midpoint quantiles Phi^-1((i - 1/2)/n) (bisection on
// erfc); its double sums are midpoint rules of the integrals above (error O((n g)^-2)).
static std::vector<double> normal_quantiles(int n) {
  std::vector<double> q(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const double p = (i + 0.5) / n;
    double lo = -10, hi = 10;
    for (int it = 0; it < 80; ++it) {
      const double m = 0.5 * (lo + hi);
      (0.5 * std::erfc(-m / std::sqrt(2.0)) < p ? lo : hi) = m;
    }
    q[std::size_t(i)] = 0.5 * (lo + hi);
  }
  return q;
}

TEST_CASE("binned density-derivative functionals: exact pair sums and the normal's analytic psi_r", "[kde]") {
  CHECK(psi_normal({4}, 1.5, 0) == Approx(3 / (8 * std::sqrt(M_PI) * std::pow(1.5, 5))).epsilon(1e-12));
  CHECK(psi_normal({6}, 1.0, 0) == Approx(-15 / (16 * std::sqrt(M_PI))).epsilon(1e-12));
  struct Case { std::vector<int> r; double g; };
  // d = 1: random N(0, 1.5^2), binned vs exact pair sums (default grid g/8)
  const Samples X1 = normal(2000, 1, 900, 1.5);
  for (const Case& c : {Case{{4}, 0.3}, Case{{4}, 0.8}, Case{{6}, 0.5}, Case{{6}, 1.0}})
    CHECK(psi_functional(X1, c.r, c.g, true) == Approx(psi_functional(X1, c.r, c.g, false)).epsilon(5e-3));
  // ... and against the analytic value on the quantile sample (N = 20000, scaled to sd 1.5)
  const std::vector<double> q1 = normal_quantiles(20000);
  Samples Q1(20000, 1);
  for (int i = 0; i < 20000; ++i) Q1(i, 0) = 1.5 * q1[std::size_t(i)];
  for (const Case& c : {Case{{4}, 0.3}, Case{{4}, 0.8}, Case{{6}, 0.5}, Case{{6}, 1.0}})
    CHECK(psi_functional(Q1, c.r, c.g, true) == Approx(psi_normal(c.r, 1.5, c.g)).epsilon(3e-3));
  // d = 2: mixed derivatives; random sample vs exact, 800 x 800 quantile lattice vs analytic (grid
  // g/5; the lattice's own midpoint-rule error is 0.3 % at g = 0.3, 1.1 % with 400 x 400)
  const Samples X2 = normal(2000, 2, 910);
  const std::vector<double> q2 = normal_quantiles(800);
  Samples Q2(800 * 800, 2);
  for (int i = 0; i < 800; ++i)
    for (int j = 0; j < 800; ++j) { Q2(800 * i + j, 0) = q2[std::size_t(i)]; Q2(800 * i + j, 1) = q2[std::size_t(j)]; }
  for (const Case& c : {Case{{4, 0}, 0.4}, Case{{2, 2}, 0.4}, Case{{4, 2}, 0.6}, Case{{2, 4}, 0.3}}) {
    CHECK(psi_functional(X2, c.r, c.g, true) == Approx(psi_functional(X2, c.r, c.g, false)).epsilon(5e-3));
    CHECK(psi_functional(Q2, c.r, c.g, true) == Approx(psi_normal(c.r, 1, c.g)).epsilon(5e-3));
  }
  // d = 3 (grid g/3)
  const Samples X3 = normal(1500, 3, 920);
  for (const Case& c : {Case{{2, 2, 0}, 0.5}, Case{{2, 2, 2}, 0.6}, Case{{4, 0, 2}, 0.6}})
    CHECK(psi_functional(X3, c.r, c.g, true) == Approx(psi_functional(X3, c.r, c.g, false)).epsilon(1e-2));
  CHECK_THROWS_AS(psi_functional(X2, {3, 0}, 0.5, true), EntropyError);  // odd order: vanishes
}

TEST_CASE("KDE selector: binned and exact functionals give the same bandwidth", "[kde]") {
  KdeOptions b, x;
  b.functionals = KdeOptions::Functionals::binned;
  x.functionals = KdeOptions::Functionals::exact;
  for (int d = 2; d <= 3; ++d) {
    const Samples X = correlated(2000, equicorrelated(d, 0.4), 930 + d);
    const auto rb = kde_entropy(X, Box::open(d), b), rx = kde_entropy(X, Box::open(d), x);
    CHECK(rb.selector.find("binned functionals") != std::string::npos);
    CHECK(rx.selector.find("exact functionals") != std::string::npos);
    CHECK(rb.h == Approx(rx.h).epsilon(2e-3));
  }
  // periodic x half-bounded (mirrored) axes: wrapped grid kernel vs minimum-image pair sums
  Box b2 = Box::open(2);
  b2.axes[0] = {0, M_PI, Axis::Kind::periodic};
  b2.axes[1] = {0, INFINITY, Axis::Kind::bounded};
  Samples X(1000, 2);
  X.col(0) = normal(1000, 1, 940, 0.4).col(0).array() + 1.5;
  X.col(1) = exponential(1000, 941).col(0);
  const auto rb = kde_entropy(X, b2, b), rx = kde_entropy(X, b2, x);
  CHECK(rb.h == Approx(rx.h).epsilon(3e-3));
  // 1-D periodic (contact orientations): N(1.5, 0.4^2) wrapped on [0, pi)
  Box b1 = Box::open(1);
  b1.axes[0] = {0, M_PI, Axis::Kind::periodic};
  const Samples O = Samples(X.col(0));
  CHECK(kde_entropy(O, b1, b).h == Approx(kde_entropy(O, b1, x).h).epsilon(2e-3));
}

TEST_CASE("KDE exact path (sorted slab, polynomial exp) equals the plain double sum with std::exp", "[kde]") {
  // 3-D, given h, no boundaries: h = -(1/N) sum_i ln[(1/(N-1)) sum_{j != i} phi_H(x_i - x_j)], H = h^2 S
  const Samples X = correlated(400, equicorrelated(3, 0.5), 950);
  KdeOptions o;
  o.eval = KdeOptions::Eval::exact;
  o.h_whitened = 0.45;
  const auto r = kde_entropy(X, Box::open(3), o);
  const Eigen::MatrixXd Hinv = r.H.inverse();
  const double lognorm = -1.5 * std::log(2 * M_PI) - 0.5 * std::log(r.H.determinant());
  double s = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    double f = 0;
    for (Eigen::Index j = 0; j < X.rows(); ++j) {
      if (j == i) continue;
      const Eigen::VectorXd u = (X.row(i) - X.row(j)).transpose();
      const double q = u.dot(Hinv * u);
      if (q <= 49) f += std::exp(-0.5 * q);  // the 7h truncation of the estimator
    }
    s += lognorm + std::log(f / double(X.rows() - 1));
  }
  CHECK(r.value == Approx(-s / double(X.rows())).epsilon(1e-12));
  CHECK_FALSE(r.binned);
}

#include "entropy/estimate.hpp"

TEST_CASE("KDE CIs: replicates with the rescaled full-sample bandwidth vs re-selected", "[kde]") {
  // 2-D correlated Gaussian, N = 1500: both intervals contain the estimate and have similar widths
  const Eigen::MatrixXd S = equicorrelated(2, 0.5);
  const Samples X = correlated(1500, S, 960), Y = correlated(3000, S, 961);
  EstimateSpec spec;
  spec.estimators = {"kde"};
  spec.bootstrap = 20;
  const auto fixed = estimate_all(X, &Y, Box::open(2), spec);
  spec.kde_ci_reselect = true;
  const auto resel = estimate_all(X, &Y, Box::open(2), spec);
  REQUIRE(fixed.size() == 1);
  REQUIRE(resel.size() == 1);
  const auto &a = fixed[0], &b = resel[0];
  CHECK(a.H.v == b.H.v);  // the point estimate is the same
  CHECK(a.Hcs.v == b.Hcs.v);
  CHECK(a.note.find("(b/N)^(-1/(d+4))") != std::string::npos);
  CHECK(b.note.find("re-selected") != std::string::npos);
  for (const auto* r : {&a, &b}) {
    CHECK(r->ci_lo < r->H.v);
    CHECK(r->H.v < r->ci_hi);
    CHECK(r->cs_ci_lo < r->cs_ci_hi);
  }
  const double wa = a.ci_hi - a.ci_lo, wb = b.ci_hi - b.ci_lo;
  CHECK(wa == Approx(wb).epsilon(0.35));
  CHECK(std::fabs(a.H.v - h_normal(S)) < 0.1);  // sd of the estimate ~0.03 at N = 1500 (this sample: +0.055)
}

// Measurement behind the CI choice of ESTIMATORS.md (hidden; run: test_entropy "[.kde-ci]"):
// R samples of a known Gaussian; per sample the H CI (20 subsampling replicates, b = N/2) with the
// rescaled full-sample bandwidth and with the bandwidth re-selected per replicate.  Printed: mean
// CI width of each, the Monte Carlo sd of the estimate (2 x 1.96 sd = the width a CI should have),
// and how often each CI covers the Monte Carlo mean of the estimates (its own target: the KDE's
// smoothing bias is not what a CI of the sampling error can cover).
TEST_CASE("KDE CI bandwidth choice: measured widths and coverage", "[.kde-ci]") {
  const int R = 100;
  for (int d = 1; d <= 3; ++d) {
    const Eigen::MatrixXd S = equicorrelated(d, 0.5);
    std::vector<double> est, wf, wr;
    std::vector<std::pair<double, double>> cf, cr;
    EstimateSpec spec;
    spec.estimators = {"kde"};
    spec.bootstrap = 20;
    for (int rep = 0; rep < R; ++rep) {
      const Samples X = correlated(1000, S, 7000 + std::uint64_t(100 * d + rep));
      spec.seed = std::uint64_t(rep + 1);
      spec.kde_ci_reselect = false;
      const auto a = estimate_all(X, nullptr, Box::open(std::size_t(d)), spec)[0];
      spec.kde_ci_reselect = true;
      const auto b = estimate_all(X, nullptr, Box::open(std::size_t(d)), spec)[0];
      est.push_back(a.H.v);
      cf.push_back({a.ci_lo, a.ci_hi});
      cr.push_back({b.ci_lo, b.ci_hi});
      wf.push_back(a.ci_hi - a.ci_lo);
      wr.push_back(b.ci_hi - b.ci_lo);
    }
    auto mean = [](const std::vector<double>& v) { double s = 0; for (double x : v) s += x; return s / double(v.size()); };
    const double m = mean(est);
    double ss = 0;
    for (double x : est) ss += (x - m) * (x - m);
    const double sd = std::sqrt(ss / (R - 1));
    int kf = 0, kr = 0;
    for (int i = 0; i < R; ++i) {
      kf += cf[std::size_t(i)].first <= m && m <= cf[std::size_t(i)].second;
      kr += cr[std::size_t(i)].first <= m && m <= cr[std::size_t(i)].second;
    }
    WARN("d = " << d << ", N = 1000, R = " << R << ": bias " << m - h_normal(S) << ", MC sd " << sd
                << " (2 x 1.96 sd = " << 3.92 * sd << "); mean CI width rescaled-h " << mean(wf) << " (covers "
                << kf << "%), re-selected " << mean(wr) << " (covers " << kr << "%)");
  }
}

TEST_CASE("KDE unconstrained plug-in Hpi reproduces ks::Hpi", "[kde]") {
  // Deterministic Kronecker-logistic sample (as the dpik test), mixed by a fixed matrix; in R:
  //   kr <- function(n, a) { u <- ((1:n) * a) %% 1; log(u / (1 - u)) }
  //   x3 <- cbind(kr(600, 0.6180339887498949), kr(600, 0.4142135623730950),
  //               kr(600, 0.7320508075688772)) %*% t(A3);  Hpi(x3, binned = FALSE)
  const int n = 600;
  const double a[3] = {0.6180339887498949, 0.4142135623730950, 0.7320508075688772};
  Eigen::Matrix3d A3;
  A3 << 1, 0.4, 0.1, 0, 1, 0.3, 0, 0, 0.7;
  Samples U(n, 3);
  for (int i = 1; i <= n; ++i)
    for (int j = 0; j < 3; ++j) {
      const double u = std::fmod(i * a[j], 1.0);
      U(i - 1, j) = std::log(u / (1 - u));
    }
  const Samples X3 = U * A3.transpose();
  KdeOptions o;
  o.selector = KdeOptions::Selector::hpi;
  o.functionals = KdeOptions::Functionals::exact;
  // d = 3: ks' dscalar pilot, reproduced
  const double ks3[9] = {0.12159537566000, 0.03201183869295, -0.04882185148394, 0.03201183869295, 0.31052078241564,
                         0.00552359506024, -0.04882185148394, 0.00552359506024, 0.15666527756840};
  const auto r3 = kde_entropy(X3, Box::open(3), o);
  CHECK(r3.selector.find("Hpi") != std::string::npos);
  // (ks minimises with optim/BFGS, reltol 1e-8 on PI: H to ~1e-4 relative)
  for (int k = 0; k < 9; ++k) CHECK(r3.H(k % 3, k / 3) == Approx(ks3[k]).epsilon(5e-4).margin(2e-5));
  // d = 2: SAMSE pilot.  ks 1.14 gsamse() reads the second-stage psi_{r + 2e_j} by the row of r in
  // the unique-index table from the d^6-vector (psi_{5,1} for psi_{4,2}); with that read by the
  // multi-index itself (R code in ESTIMATORS.md) ks gives the first matrix, as-is the second.
  const Samples X2 = X3.leftCols(2);
  const double fixed2[4] = {0.2852027054377, 0.0694308360952, 0.0694308360952, 0.3722215754951};
  const double ks2[4] = {0.287133381383, 0.070426211000, 0.070426211000, 0.372897908798};
  const auto r2 = kde_entropy(X2, Box::open(2), o);
  for (int k = 0; k < 4; ++k) {
    CHECK(r2.H(k % 2, k / 2) == Approx(fixed2[k]).epsilon(5e-4));
    CHECK(r2.H(k % 2, k / 2) == Approx(ks2[k]).epsilon(0.015));
  }
  // binned functionals: the same matrix within the binning error
  o.functionals = KdeOptions::Functionals::binned;
  const auto b2 = kde_entropy(X2, Box::open(2), o);
  CHECK((b2.H - r2.H).norm() < 5e-3 * r2.H.norm());
  CHECK(b2.value == Approx(r2.value).margin(1e-3));
  // a bounded axis keeps the axis-aligned sphered selector
  Box bx = Box::open(2);
  bx.axes[0] = {-50, 50, Axis::Kind::bounded};
  const auto rb = kde_entropy(X2, bx, o);
  CHECK(rb.selector.find("sphered") != std::string::npos);
  CHECK(rb.H(0, 1) == 0);
}

TEST_CASE("KDE q^cs bandwidth cache: owned by the caller, the same values as a fresh selection", "[kde]") {
  const Samples q = normal(1500, 2, 31), p1 = normal(1000, 2, 32), p2 = normal(1000, 2, 33);
  KdeQCache cache(4);
  for (const Samples* p : {&p1, &p2}) {
    const KdeResult fresh = kde_kl(*p, q, Box::open(2));
    const KdeResult kept = kde_kl(*p, q, Box::open(2), {}, &cache);
    CHECK(kept.value == fresh.value);  // bit for bit
    CHECK((kept.Hq.array() == fresh.Hq.array()).all());
    CHECK(kept.selector_q == fresh.selector_q);
  }
  CHECK(cache.size() == 1);  // selected once for q, found for the second p
  // another selector option is another entry
  KdeOptions o;
  o.bandwidth_scale = 1.5;
  const KdeResult wider = kde_kl(p1, q, Box::open(2), o, &cache);
  CHECK(cache.size() == 2);
  CHECK(wider.hq > kde_kl(p1, q, Box::open(2), {}, &cache).hq);
}

TEST_CASE("KDE leave-one-out cache: kde_kl takes kde_entropy's p term, the same bytes as its own sum", "[kde]") {
  // open 2-D (binned), bounded 1-D (reflected, binned) and heavy-tailed 1-D (exact sums, 1-NN guard)
  Box bounded = Box::open(1);
  bounded.axes[0] = {0, 1, Axis::Kind::bounded};
  const std::vector<std::pair<Samples, Box>> cases{{normal(800, 2, 41), Box::open(2)},
                                                   {uniform(600, 1, 42), bounded},
                                                   {cauchy(400, 43), Box::open(1)}};
  for (const auto& [p, box] : cases) {
    const Samples q = p.array() * 0.9 + 0.05;  // inside the bounded case's [0, 1] too
    KdeLooCache cache(4);
    KdeOptions o;
    o.loo_cache = &cache;
    const KdeResult h = kde_entropy(p, box, o);
    CHECK(cache.size() == 1);
    KdeOptions given;
    given.H = h.H;
    const KdeResult fresh = kde_kl(p, q, box, given);
    given.loo_cache = &cache;
    const KdeResult kept = kde_kl(p, q, box, given);
    CHECK(cache.hits() == 1);
    CHECK(kept.value == fresh.value);  // bit for bit
    CHECK(kept.binned == fresh.binned);
    CHECK(kept.fallback_points == fresh.fallback_points);
    CHECK(kept.isolated_points == fresh.isolated_points);
    // another bandwidth or another sample is not the cached term
    given.H = h.H * 1.21;
    CHECK(kde_kl(p, q, box, given).value != kept.value);
    Samples p2 = p;
    p2(0, 0) *= 0.5;
    given.H = h.H;
    kde_kl(p2, q, box, given);
    CHECK(cache.hits() == 1);
  }
}

// Binned core + exact tails (density.cpp, choose_core): heavy-tailed samples (3-D, one 4-D) whose
// bounding-box grid exceeds the cell cap (forced here with a small cap) against the exact sums.
TEST_CASE("KDE binned core + exact tails agrees with the exact path on heavy tails", "[kde][hard]") {
  KdeOptions c, x;
  c.eval = KdeOptions::Eval::binned;  // the core whenever one fits (no cost rule)
  c.max_cells = 100000;
  x.eval = KdeOptions::Eval::exact;
  // each case: p, and a second draw pooled with p into q (p's rows left out of qhat at themselves)
  auto mixture = [](std::uint64_t seed) {
    Samples X = correlated(3000, equicorrelated(3, 0.4), seed);
    for (Eigen::Index i = 0; i < 30; ++i) X.row(i) *= 40.0;  // 1 % far outliers
    return X;
  };
  auto constrained = [](std::uint64_t seed) {  // periodic, bounded at 0, t3
    Samples X = student_t(3000, 3, 3, seed);
    X.col(0) = uniform(3000, 1, seed + 1, 0, M_PI).col(0);
    X.col(1) = exponential(3000, seed + 2).col(0);
    return X;
  };
  Box bp = Box::open(3);
  bp.axes[0] = {0, M_PI, Axis::Kind::periodic};
  bp.axes[1] = {0, INFINITY, Axis::Kind::bounded};
  struct Case { const char* name; Samples X, other; Box box; };
  const std::vector<Case> cases{{"t2", student_t(3000, 3, 2, 92), student_t(3000, 3, 2, 93), Box::open(3)},
                                {"t3", student_t(3000, 3, 3, 94), student_t(3000, 3, 3, 95), Box::open(3)},
                                {"mixture", mixture(96), mixture(97), Box::open(3)},
                                {"periodic+bounded", constrained(98), constrained(101), bp},
                                {"t3 in 4-D", student_t(3000, 4, 3, 104), student_t(3000, 4, 3, 105), Box::open(4)}};
  for (const Case& k : cases) {
    INFO(k.name);
    const auto rc = kde_entropy(k.X, k.box, c), rx = kde_entropy(k.X, k.box, x);
    REQUIRE(rc.binned);
    CHECK(rc.tail_points > 0);
    CHECK(rc.tail_points < std::size_t(k.X.rows()) / (k.X.cols() == 3 ? 2 : 1));  // 3-D: the core holds most rows
    CHECK_FALSE(rx.binned);
    CHECK(rc.h == rx.h);
    CHECK(std::isfinite(rc.value));
    CHECK(rc.value == Approx(rx.value).margin(5e-4));
    Samples Y(2 * k.X.rows(), k.X.cols());
    Y << k.X, k.other;
    KdeOptions cq = c, xq = x;
    cq.H = xq.H = rx.H;
    const auto kc = kde_kl(k.X, Y, k.box, cq), kx = kde_kl(k.X, Y, k.box, xq);
    CHECK(kc.coincident == std::size_t(k.X.rows()));
    CHECK(std::isfinite(kc.value));
    CHECK(kc.value == Approx(kx.value).margin(5e-4));
  }
}

TEST_CASE("KDE core + tails: no core grid ends in the exact path or a clear error, never NaN", "[kde][hard]") {
  const Samples X = student_t(1500, 3, 2, 99);
  KdeOptions a, f, x;
  x.eval = KdeOptions::Eval::exact;
  a.max_cells = f.max_cells = 8;  // not even the central 80 % box fits 8 cells
  f.eval = KdeOptions::Eval::binned;
  const auto rx = kde_entropy(X, Box::open(3), x), ra = kde_entropy(X, Box::open(3), a);
  CHECK_FALSE(ra.binned);
  CHECK(ra.value == rx.value);  // the same exact sums, the same bytes
  CHECK_THROWS_WITH(kde_entropy(X, Box::open(3), f), Catch::Contains("binned grid would be too large"));
  // automatic with the default cap at N = 300: the cost rule keeps the exact path (the grid's
  // convolutions would cost more than the exact pairs), the same bytes
  const Samples X3 = student_t(300, 3, 2, 99);
  const auto rd = kde_entropy(X3, Box::open(3)), rd3 = kde_entropy(X3, Box::open(3), x);
  CHECK_FALSE(rd.binned);
  CHECK(rd.value == rd3.value);
  // all of p in q's tail: p (N = 200) far from a heavy-tailed q (N = 6000); no core box that fits
  // holds a p row, so even forced the cross term takes the exact path: KL + H (p's leave-one-out
  // sum cancels) is the exact path's, finite
  Samples P = normal(200, 3, 100);
  P.array() += 1e4;
  const Samples Qf = student_t(6000, 3, 2, 102);
  KdeOptions fk = f, xk = x;
  fk.max_cells = 40000;
  fk.H = xk.H = kde_entropy(P, Box::open(3)).H;
  fk.Hq = xk.Hq = kde_entropy(Qf, Box::open(3)).H;
  const double kf = kde_kl(P, Qf, Box::open(3), fk).value + kde_entropy(P, Box::open(3), fk).value;
  const double kx = kde_kl(P, Qf, Box::open(3), xk).value + kde_entropy(P, Box::open(3), xk).value;
  CHECK(std::isfinite(kf));
  CHECK(kf == Approx(kx).margin(1e-9));
}

TEST_CASE("KDE record note names the evaluation path: binned core + tails, or exact (--kde-exact)", "[kde]") {
  // 3-D Student t (2 dof), N = 6000: the grid over its bounding box exceeds the cap and the exact
  // sums would cost over the cost rule's 20 ms, so the default takes the core
  const Samples X = student_t(6000, 3, 2, 103);
  EstimateSpec spec;
  spec.estimators = {"kde"};
  const auto core = estimate_all(X, nullptr, Box::open(3), spec);
  spec.kde_exact = true;
  const auto exact = estimate_all(X, nullptr, Box::open(3), spec);
  REQUIRE(core.size() == 1);
  REQUIRE(exact.size() == 1);
  INFO(core[0].note);
  CHECK(core[0].note.find("; binned core, ") != std::string::npos);
  CHECK(core[0].note.find(" %, exact)") != std::string::npos);
  CHECK(exact[0].note.find("; exact; isolated") != std::string::npos);
  CHECK(core[0].H.v == Approx(exact[0].H.v).margin(5e-4));
}

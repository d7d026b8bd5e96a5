#include <catch2/catch.hpp>

#include "entropy/voronoi.hpp"
#include "samplers.hpp"

#include <numeric>

using namespace gran::entropy;
using namespace gran::entropy::test;

static Box unit_box(int d, Axis::Kind k = Axis::Kind::bounded, double hi = 1) {
  Box b = Box::open(std::size_t(d));
  for (auto& a : b.axes) a = {0, hi, k};
  return b;
}

TEST_CASE("Voronoi cells are clipped, not dropped: volumes tile the box exactly", "[voronoi]") {
  for (int d = 1; d <= 4; ++d) {
    DYNAMIC_SECTION("d = " << d) {
      const int n = d == 4 ? 300 : 1000;
      const Samples X = uniform(std::size_t(n), std::size_t(d), 70 + d, 0.0, 2.0);
      const auto v = voronoi_volumes(X, unit_box(d, Axis::Kind::bounded, 2.0));
      REQUIRE(v.size() == std::size_t(n));
      CHECK(std::accumulate(v.begin(), v.end(), 0.0) == Approx(std::pow(2.0, d)).epsilon(1e-9));
      CHECK(*std::min_element(v.begin(), v.end()) > 0);
    }
  }
  SECTION("periodic axis (orientation mod pi) x bounded axis") {
    Box b = Box::open(2);
    b.axes[0] = {0, M_PI, Axis::Kind::periodic};
    b.axes[1] = {0, 1, Axis::Kind::bounded};
    Samples X = uniform(1000, 2, 80);
    X.col(0) *= M_PI;
    const auto v = voronoi_volumes(X, b);
    CHECK(std::accumulate(v.begin(), v.end(), 0.0) == Approx(M_PI).epsilon(1e-9));
  }
}

TEST_CASE("Voronoi constants: d = 1 exact, d >= 2 from the Monte Carlo", "[voronoi]") {
  CHECK(voronoi_constants(1).C == Approx(0.270363).margin(1e-6));
  CHECK(voronoi_constants(1).B == Approx(0.229637).margin(1e-6));
  // Gamma approximation of the 2D cell area (shape 3.575, Tanemura 2003): C ~ 0.146
  CHECK(voronoi_constants(2).C == Approx(0.146).margin(0.005));
  for (int d = 2; d <= 4; ++d) {
    CHECK(voronoi_constants(d).C > 0);
    CHECK(voronoi_constants(d).B > 0);
    CHECK(voronoi_constants(d).C < voronoi_constants(d - 1).C);  // cells more regular in higher d
  }
  CHECK_THROWS_AS(voronoi_constants(5), EntropyError);
}

TEST_CASE("Voronoi entropy on analytic cases", "[voronoi]") {
  SECTION("uniform on its box, d = 1..3: bias corrected to ~0") {
    for (int d = 1; d <= 3; ++d) {
      const int n = d == 3 ? 3000 : 10000;
      const double h = voronoi_entropy(uniform(std::size_t(n), std::size_t(d), 90 + d, 0, 3), unit_box(d, Axis::Kind::bounded, 3)).value;
      CHECK(h == Approx(d * std::log(3.0)).margin(0.03));
    }
  }
  SECTION("correlated 3D Gaussian (open axes mapped to the cube)") {
    const Eigen::MatrixXd S = equicorrelated(3, 0.5);
    CHECK(voronoi_entropy(correlated(3000, S, 3), Box::open(3)).value == Approx(h_normal(S)).margin(0.06));
  }
  SECTION("Gaussian 1D, correlated 2D") {
    CHECK(voronoi_entropy(normal(20000, 1, 1), Box::open(1)).value == Approx(0.5 * std::log(2 * M_PI * M_E)).margin(0.03));
    const Eigen::MatrixXd S = equicorrelated(2, 0.5) * 2.0;
    CHECK(voronoi_entropy(correlated(20000, S, 2), Box::open(2)).value == Approx(h_normal(S)).margin(0.06));
  }
  SECTION("exponential 1D on [0, inf)") {
    Box b = Box::open(1);
    b.axes[0] = {0, INFINITY, Axis::Kind::bounded};
    CHECK(voronoi_entropy(exponential(20000, 3), b).value == Approx(1.0).margin(0.03));
    // a far upper end of Omega (study default [0, 20] style) is not clipped at: same answer
    b.axes[0].hi = 1000;
    CHECK(voronoi_entropy(exponential(20000, 3), b).value == Approx(1.0).margin(0.03));
  }
}

TEST_CASE("Voronoi KL between known distributions", "[voronoi]") {
  // uniform(0,1)^2 vs density 2x on x (q = 2 x): KL(p||q) = -E ln(2x) = 1 - ln 2
  Samples X = uniform(20000, 2, 95), Y = uniform(20000, 2, 96);
  for (Eigen::Index i = 0; i < Y.rows(); ++i) Y(i, 0) = std::sqrt(Y(i, 0));
  CHECK(voronoi_kl(X, Y, unit_box(2)).value == Approx(1 - std::log(2.0)).margin(0.04));
  CHECK(std::fabs(voronoi_kl(X, uniform(20000, 2, 97), unit_box(2)).value) < 0.03);
  Eigen::MatrixXd S0 = Eigen::MatrixXd::Identity(1, 1), S1 = S0 * 4;
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(1), m1 = Eigen::VectorXd::Constant(1, 1.0);
  CHECK(voronoi_kl(correlated(20000, S0, 98, &m0), correlated(20000, S1, 99, &m1), Box::open(1)).value ==
        Approx(kl_normal(m0, S0, m1, S1)).margin(0.04));
}

TEST_CASE("Voronoi KL with p pooled into q^cs: ~0, not +B+C", "[voronoi][hard]") {
  for (int d = 1; d <= 2; ++d) {
    const Samples X = normal(3000, std::size_t(d), 40 + d), Z = normal(6000, std::size_t(d), 50 + d);
    Samples Y(9000, d);
    Y << X, Z;
    const auto r = voronoi_kl(X, Y, Box::open(std::size_t(d)));
    CHECK(r.coincident == 3000);
    CHECK(std::fabs(r.value) < 0.05);
  }
  Box b = Box::open(1);
  b.axes[0] = {0, M_PI, Axis::Kind::periodic};
  const Samples X = uniform(2000, 1, 80, 0, M_PI), Z = uniform(4000, 1, 81, 0, M_PI);
  Samples Y(6000, 1);
  Y << X, Z;
  const auto r = voronoi_kl(X, Y, b);
  CHECK(r.coincident == 2000);
  CHECK(std::fabs(r.value) < 0.05);
}

TEST_CASE("Voronoi refuses points outside or on the box", "[voronoi][hard]") {
  Samples X = uniform(100, 2, 5);
  X(3, 1) = 1.5;
  CHECK_THROWS_WITH(voronoi_entropy(X, unit_box(2)), Catch::Contains("outside the box"));
  X(3, 1) = 1.0;
  CHECK_THROWS_WITH(voronoi_entropy(X, unit_box(2)), Catch::Contains("on the face"));
}

TEST_CASE("Voronoi KL against a prepared q^cs reference (its own map) matches the analytic KL", "[voronoi]") {
  // 3-D Gaussians: p = N(0, I), q = N(m, 2 I); KL(p||q) analytic; the prepared reference maps with
  // q's whitening and CDF, the plain call with p's: both estimate the same KL
  const int d = 3;
  Eigen::MatrixXd S0 = Eigen::MatrixXd::Identity(d, d), S1 = 2 * S0;
  Eigen::VectorXd m0 = Eigen::VectorXd::Zero(d), m1 = Eigen::VectorXd::Constant(d, 0.5);
  const Samples Y = correlated(4000, S1, 71, &m1);
  const auto ref = voronoi_reference(Y, Box::open(d));
  const double truth = kl_normal(m0, S0, m1, S1);
  double sum_ref = 0, sum_plain = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const Samples X = correlated(1500, S0, 72 + rep, &m0);
    const VoronoiResult a = voronoi_kl(X, Y, *ref), b = voronoi_kl(X, Y, Box::open(d));
    CHECK(a.map.find("of q^cs") != std::string::npos);
    CHECK(a.value == Approx(truth).margin(0.12));
    sum_ref += a.value;
    sum_plain += b.value;
  }
  CHECK(sum_ref / 3 == Approx(sum_plain / 3).margin(0.06));
  // p beyond where q's normal-CDF map was built for (|z| >= 8): falls back to p's own map, exactly
  Samples X = correlated(1500, S0, 80, &m0);
  X(0, 0) = 40;
  const VoronoiResult a = voronoi_kl(X, Y, *ref), b = voronoi_kl(X, Y, Box::open(d));
  CHECK(a.value == b.value);
  CHECK(a.map.find("of q^cs") == std::string::npos);
}

TEST_CASE("Voronoi 2-D/3-D/4-D: adding only the clipping mirror images gives the cells of all images", "[voronoi]") {
  for (int d = 2; d <= 4; ++d) {
    DYNAMIC_SECTION("d = " << d) {
      // a Gaussian blob mapped into the box (crowded centre, sparse faces) plus points within
      // 1e-6 of faces and corners: cells that cross faces far from their point
      Samples X = normal(d == 4 ? 400 : d == 3 ? 1200 : 3000, std::size_t(d), 90 + d, 0.15);
      X.array() += 0.5;
      X = X.cwiseMax(0.001).cwiseMin(0.999);
      X.row(0).setConstant(1e-6);
      X(1, 0) = 1 - 1e-6;
      Box b = unit_box(d);
      const std::vector<double> v = voronoi_volumes(X, b), w = detail::voronoi_volumes_all_images(X, b);
      REQUIRE(v.size() == w.size());
      double worst = 0;
      for (std::size_t i = 0; i < v.size(); ++i) worst = std::max(worst, std::abs(v[i] - w[i]) / w[i]);
      CHECK(worst < 1e-9);
      CHECK(std::accumulate(v.begin(), v.end(), 0.0) == Approx(1.0).epsilon(1e-9));
    }
  }
}

// 4-D values against analytic ones (issue 16: no 4-D Voronoi value was checked).  Tolerances from
// the spread over seeds, `test_entropy "[.voronoi-4d-seeds]"` (see ESTIMATORS.md).
static double voronoi_4d_uniform(std::uint64_t seed, std::size_t n) {
  // uniform on [0, 2] x [0, 1] x [0, 3] x [0, 1] (bounded): h = ln 6
  Box b = Box::open(4);
  const double L[4] = {2, 1, 3, 1};
  Samples X = uniform(n, 4, seed);
  for (int j = 0; j < 4; ++j) { X.col(j) *= L[j]; b.axes[std::size_t(j)] = {0, L[j], Axis::Kind::bounded}; }
  return voronoi_entropy(X, b).value;
}
static double voronoi_4d_gauss(std::uint64_t seed, std::size_t n) {
  return voronoi_entropy(correlated(n, equicorrelated(4, 0.5), seed), Box::open(4)).value;
}

TEST_CASE("Voronoi 4-D entropy: uniform box and correlated Gaussian", "[voronoi]") {
  // error over 10 seeds (N = 600, "[.voronoi-4d-seeds]"): uniform mean -0.031, sd 0.0085 ->
  // margin 0.06 (3.4 sd around the mean); Gaussian mean -0.043, sd 0.063 -> margin 0.2 (2.5 sd)
  CHECK(voronoi_4d_uniform(401, 600) == Approx(std::log(6.0)).margin(0.06));
  CHECK(voronoi_4d_gauss(402, 600) == Approx(h_normal(equicorrelated(4, 0.5))).margin(0.2));
}

TEST_CASE("Voronoi 4-D: spread over seeds (measurement, not run by default)", "[.voronoi-4d-seeds]") {
  for (int which = 0; which < 2; ++which) {
    double s = 0, ss = 0;
    const int R = 10;
    for (int r = 0; r < R; ++r) {
      const double e = which == 0 ? voronoi_4d_uniform(1000 + r, 600) - std::log(6.0)
                                  : voronoi_4d_gauss(2000 + r, 600) - h_normal(equicorrelated(4, 0.5));
      s += e; ss += e * e;
    }
    const double m = s / R;
    WARN((which == 0 ? "uniform" : "gauss") << " 4-D N = 600: mean error " << m << ", sd " << std::sqrt((ss - R * m * m) / (R - 1)));
  }
}

// The 3-D/4-D Voronoi kernel (voronoi_kernel.hpp): the floating-point filter answers only where the
// double determinant certifies the sign, and then it is Epick_d's exact sign; on degenerate input
// (cospherical, mirror-symmetric, coplanar) it defers, so the triangulation is Epick_d's own.
#include "entropy/voronoi_kernel.hpp"

TEST_CASE("Voronoi kernel filter: certified signs, deferred on zero determinants", "[voronoi]") {
  using gran::entropy::detail::certified_sign;
  // det = 2 * 3 * 4 (triangular) and its row swap (-24); a singular matrix (row 3 = row 1 + row 2)
  const double a[3][3] = {{2, 1, 5}, {0, 3, 7}, {0, 0, 4}};
  const double b[3][3] = {{0, 3, 7}, {2, 1, 5}, {0, 0, 4}};
  const double z[3][3] = {{1, 2, 3}, {4, 5, 6}, {5, 7, 9}};
  auto abs_of = [](const double (&m)[3][3], double (&o)[3][3]) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) o[i][j] = std::fabs(m[i][j]);
  };
  double aa[3][3], ab[3][3], az[3][3];
  abs_of(a, aa); abs_of(b, ab); abs_of(z, az);
  CHECK(certified_sign<3>(a, aa) == 1);
  CHECK(certified_sign<3>(b, ab) == -1);
  CHECK(certified_sign<3>(z, az) == 0);  // exactly singular: left to the exact predicate
  // det 1, permanent 1, but row sums 1e15 x 1: beyond the loose bound (product of the row sums of
  // |a|), so the permanent decides, and certifies
  const double t[2][2] = {{1, 1e15}, {0, 1}}, ts[2][2] = {{0, 1}, {1, 1e15}};
  CHECK(certified_sign<2>(t, t) == 1);
  CHECK(certified_sign<2>(ts, ts) == -1);
}

template <int D>
static void same_signs_as_epick(std::uint64_t seed) {
  using F = gran::entropy::detail::FilteredEpick<D>;
  using E = CGAL::Epick_d<CGAL::Dimension_tag<D>>;
  using P = typename E::Point_d;
  const F f;
  const E e(D);
  const auto fo = f.orientation_d_object();
  const auto eo = e.orientation_d_object();
  const auto fs = f.side_of_oriented_sphere_d_object();
  const auto es = e.side_of_oriented_sphere_d_object();
  Rng r(seed);
  // points of the unit sphere with exact coordinates (+-1 on one axis, +-1/2 on all four in 4-D),
  // their mirror images across x_0 = 0, and random points of [0, 1]^D
  std::vector<P> pool;
  for (int j = 0; j < D; ++j)
    for (double s : {-1.0, 1.0}) {
      double c[D] = {};
      c[j] = s;
      pool.emplace_back(c, c + D);
    }
  // and their images across x_1 = 1 (2 - x: exact for about half of them, as the clipping's are)
  for (int i = 0; i < 40; ++i) {
    double c[D];
    for (int j = 0; j < D; ++j) c[j] = r.uniform();
    pool.emplace_back(c, c + D);
    c[0] = -c[0];
    pool.emplace_back(c, c + D);
    if (i % 2) continue;
    c[0] = -c[0];
    c[1] = 2 - c[1];
    pool.emplace_back(c, c + D);
  }
  int agree = 0, degenerate = 0;
  for (int t = 0; t < 4000; ++t) {
    std::array<P, D + 1> s;
    for (auto& p : s) p = pool[r.below(pool.size())];
    const P q = pool[r.below(pool.size())];
    const auto eo_v = eo(s.begin(), s.end());
    const auto es_v = es(s.begin(), s.end(), q);
    agree += fo(s.begin(), s.end()) == eo_v && fs(s.begin(), s.end(), q) == es_v;
    degenerate += eo_v == CGAL::ZERO || es_v == CGAL::ON_ORIENTED_BOUNDARY;
  }
  CHECK(agree == 4000);
  CHECK(degenerate > 100);  // the degenerate cases were exercised
}

TEST_CASE("Voronoi kernel: exact zeros proved by two parallel pairs (mirror images)", "[voronoi]") {
  using gran::entropy::detail::parallel_pairs;
  // pairs differing in x_0 alone: a, b (images across x_0 = 0) and c, d (not images: sum 1.4)
  const double a[3] = {0.3, 0.2, 0.1}, b[3] = {-0.3, 0.2, 0.1}, c[3] = {0.5, 0.6, 0.7}, d[3] = {0.9, 0.6, 0.7};
  const double e[3] = {0.4, 0.8, 0.25}, f[3] = {0.4, -0.8, 0.25};  // a pair on x_1 instead
  const double g[3] = {0.1, 0.6, 0.7}, h[3] = {-0.1, 0.6, 0.7};    // another image pair across x_0 = 0
  const double* abcd[4] = {a, b, c, d};
  const double* abef[4] = {a, b, e, f};
  const double* abgh[5] = {a, b, g, h, c};
  CHECK(parallel_pairs<3, 4>(abcd, false));   // b - a and d - c both along e_0: coplanar
  CHECK(!parallel_pairs<3, 4>(abcd, true));   // lifted: sums 0 and 1.4 differ
  CHECK(!parallel_pairs<3, 4>(abef, false));  // along e_0 and e_1: no proof
  CHECK(parallel_pairs<3, 5>(abgh, true));    // two pairs across x_0 = 0: cospherical
  // across x_0 = 1: 2 - 0.75 and 2 - 0.625 are exact (sum 2); 2 - 0.1 rounds, so 0.1 + fl(2 - 0.1)
  // is not 2 although its floating-point sum is: only the exact sum (TwoSum) may decide
  const double p[3] = {0.75, 0.3, 0.3}, pi[3] = {2 - 0.75, 0.3, 0.3}, q[3] = {0.625, 0.9, 0.1}, qi[3] = {2 - 0.625, 0.9, 0.1};
  const double s[3] = {0.1, 0.5, 0.5}, si[3] = {2 - 0.1, 0.5, 0.5};
  const double* pq[5] = {p, pi, q, qi, a};
  const double* ps[5] = {p, pi, s, si, a};
  CHECK(parallel_pairs<3, 5>(pq, true));
  CHECK(0.1 + (2 - 0.1) == 2.0);
  CHECK(!parallel_pairs<3, 5>(ps, true));
  // every proof is the exact predicate's zero (Epick_d, exact)
  using E = CGAL::Epick_d<CGAL::Dimension_tag<3>>;
  using P = E::Point_d;
  const E k(3);
  auto pt = [](const double* x) { return P(x, x + 3); };
  const std::array<P, 4> tet{pt(a), pt(b), pt(g), pt(c)};
  CHECK(k.side_of_oriented_sphere_d_object()(tet.begin(), tet.end(), pt(h)) == CGAL::ON_ORIENTED_BOUNDARY);
  const std::array<P, 4> flat{pt(a), pt(b), pt(c), pt(d)};
  CHECK(k.orientation_d_object()(flat.begin(), flat.end()) == CGAL::ZERO);
  const std::array<P, 4> tet2{pt(p), pt(pi), pt(q), pt(a)};
  CHECK(k.side_of_oriented_sphere_d_object()(tet2.begin(), tet2.end(), pt(qi)) == CGAL::ON_ORIENTED_BOUNDARY);
}

TEST_CASE("Voronoi kernel filter: the same orientation and in-sphere signs as Epick_d", "[voronoi]") {
  same_signs_as_epick<3>(11);
  same_signs_as_epick<4>(12);
}

TEST_CASE("Voronoi 1-D cells: hand-computed midpoints, negative and positive values (the radix order)", "[voronoi]") {
  Samples X(4, 1);
  X << -1.5, 2.0, -0.25, 0.5;  // sorted: -1.5, -0.25, 0.5, 2.0 in the box [-2, 3]
  Box b = Box::open(1);
  b.axes[0] = {-2, 3, Axis::Kind::bounded};
  const std::vector<double> v = voronoi_volumes(X, b);
  REQUIRE(v.size() == 4);
  CHECK(v[0] == 1.125);  // [-2, -0.875]
  CHECK(v[2] == 1.0);    // [-0.875, 0.125]
  CHECK(v[3] == 1.125);  // [0.125, 1.25]
  CHECK(v[1] == 1.75);   // [1.25, 3]
}

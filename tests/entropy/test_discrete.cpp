#include <catch2/catch.hpp>

#include "entropy/discrete.hpp"

#include <cmath>

using namespace gran::entropy;

static Samples column(const std::vector<double>& v) {
  Samples X(Eigen::Index(v.size()), 1);
  for (std::size_t i = 0; i < v.size(); ++i) X(Eigen::Index(i), 0) = v[i];
  return X;
}
static Box integers_1_10() {
  Box b = Box::open(1);
  b.axes[0].lo = 1; b.axes[0].hi = 10; b.axes[0].kind = Axis::Kind::bounded;
  return b;
}

TEST_CASE("worked checks of study.md s.5: H^u on integers 1..10", "[discrete]") {
  const Box omega = integers_1_10();
  REQUIRE(log_lattice_size(omega) == Approx(std::log(10.0)).epsilon(1e-15));
  const double all7 = discrete_entropy(count_states(column(std::vector<double>(100, 7)))).plugin - log_lattice_size(omega);
  CHECK(all7 == Approx(-2.302585).margin(5e-7));
  std::vector<double> v(50, 6.0);
  v.resize(100, 8.0);
  const double half = discrete_entropy(count_states(column(v))).plugin - log_lattice_size(omega);
  CHECK(half == Approx(-1.609438).margin(5e-7));
  std::vector<double> u;
  for (int r = 0; r < 7; ++r)
    for (int k = 1; k <= 10; ++k) u.push_back(k);
  const double uni = discrete_entropy(count_states(column(u))).plugin - log_lattice_size(omega);
  CHECK(std::fabs(uni) < 1e-15);
  CHECK(mass_outside(count_states(column(u)), omega) == 0);
  CHECK(mass_outside(count_states(column({0, 1, 2, 11})), omega) == Approx(0.5));
}

TEST_CASE("Miller-Madow and Chao-Shen corrections, hand-computed", "[discrete]") {
  // counts {1: 3, 2: 1}: N = 4, p = (3/4, 1/4), f1 = 1
  const auto e = discrete_entropy(count_states(column({1, 1, 1, 2})));
  const double H = -(0.75 * std::log(0.75) + 0.25 * std::log(0.25));
  CHECK(e.plugin == Approx(H).epsilon(1e-14));
  CHECK(e.miller_madow == Approx(H + 1.0 / 8).epsilon(1e-14));
  const double C = 1 - 1.0 / 4;
  auto term = [&](double p) { const double pa = C * p; return -pa * std::log(pa) / (1 - std::pow(1 - pa, 4)); };
  CHECK(e.coverage == Approx(C));
  CHECK(e.chao_shen == Approx(term(0.75) + term(0.25)).epsilon(1e-14));
  CHECK(e.k_observed == 2);
  CHECK(e.singletons == 1);
}

TEST_CASE("bias corrections beat the plug-in on an undersampled uniform", "[discrete]") {
  // 50 states, N = 60 draws, 200 replicates: true H = ln 50.
  Rng rng(7);
  double b_pl = 0, b_mm = 0, b_cs = 0;
  const int R = 200;
  for (int r = 0; r < R; ++r) {
    Samples X(60, 1);
    for (int i = 0; i < 60; ++i) X(i, 0) = double(rng.below(50));
    const auto e = discrete_entropy(count_states(X));
    b_pl += (e.plugin - std::log(50.0)) / R;
    b_mm += (e.miller_madow - std::log(50.0)) / R;
    b_cs += (e.chao_shen - std::log(50.0)) / R;
  }
  CHECK(b_pl < -0.3);                    // plug-in: strongly negative bias
  CHECK(std::fabs(b_mm) < std::fabs(b_pl));
  CHECK(std::fabs(b_cs) < 0.1);          // coverage-adjusted: nearly unbiased here
}

TEST_CASE("joint states: a 2-column sample counts tuples", "[discrete]") {
  Samples X(4, 2);
  X << 1, 1, 1, 2, 1, 1, 2, 2;
  const auto h = count_states(X);
  CHECK(h.counts.size() == 3);
  CHECK(discrete_entropy(h).plugin == Approx(-(0.5 * std::log(0.5) + 0.5 * std::log(0.25))));
  Box b = Box::open(2);
  for (auto& a : b.axes) { a.lo = 0; a.hi = 12; }
  CHECK(log_lattice_size(b) == Approx(2 * std::log(13.0)));
}

TEST_CASE("KL(p||q^cs): exact value, and +inf flagged when q has no mass", "[discrete][hard]") {
  const auto p = count_states(column({1, 1, 2, 2}));
  const auto q = count_states(column({1, 2, 2, 2}));
  const auto r = discrete_kl(p, q);
  REQUIRE(r.finite);
  CHECK(r.kl == Approx(0.5 * std::log(0.5 / 0.25) + 0.5 * std::log(0.5 / 0.75)).epsilon(1e-14));
  CHECK(discrete_kl(p, p).kl == 0);

  const auto p3 = count_states(column({1, 2, 3, 3}));
  const auto bad = discrete_kl(p3, q);
  CHECK_FALSE(bad.finite);
  CHECK(std::isinf(bad.kl));
  CHECK(bad.kl > 0);                       // +inf, never NaN
  CHECK(bad.p_mass_unsupported == Approx(0.5));
  CHECK(bad.states_unsupported == 1);
  CHECK(bad.note.find("q has none") != std::string::npos);

  // stated pseudo-count alpha = 0.5 over the K = 3 states of the union
  const auto sm = discrete_kl(p3, q, 0.5);
  REQUIRE(sm.finite);
  const double q1 = 1.5 / 5.5, q2 = 3.5 / 5.5, q3 = 0.5 / 5.5;
  CHECK(sm.kl == Approx(0.25 * std::log(0.25 / q1) + 0.25 * std::log(0.25 / q2) + 0.5 * std::log(0.5 / q3)));
  CHECK(sm.p_mass_unsupported == Approx(0.5));
}

TEST_CASE("discrete refuses non-integer and NaN input", "[discrete][hard]") {
  CHECK_THROWS_WITH(count_states(column({1, 2.5})), Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(count_states(column({1, NAN})), Catch::Contains("non-finite"));
}

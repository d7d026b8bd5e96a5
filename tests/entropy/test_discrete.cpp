#include <catch2/catch.hpp>

#include "entropy/discrete.hpp"

#include <algorithm>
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

TEST_CASE("KL bias correction pinned to the hand-computed value", "[discrete]") {
  // p = (1/2, 1/2) from N = 4, q = (1/4, 3/4) from M = 4:
  // KL = 1/2 ln 2 + 1/2 ln(2/3) = 0.1438410362; bias = (K_p - 1)/(2N) + sum p (1 - q)/(2 M q)
  //    = 1/8 + (1/2)(3/4)/(8/4) + (1/2)(1/4)/(8 * 3/4) = 0.125 + 0.1875 + 0.0208333333 = 0.3333333333
  const auto r = discrete_kl(count_states(column({1, 1, 2, 2})), count_states(column({1, 2, 2, 2})));
  CHECK(r.kl == Approx(0.1438410362).epsilon(1e-9));
  CHECK(r.kl - r.kl_bias_corrected == Approx(1.0 / 3).epsilon(1e-12));
  CHECK(r.kl_bias_corrected == Approx(0.1438410362 - 1.0 / 3).epsilon(1e-9));
}

TEST_CASE("KL with states unseen in q: common support, mass outside reported, excess flagged", "[discrete][hard]") {
  // p: 1 x3, 2 x1, 3 x2 (N = 6); q: 1 x2, 2 x2, 4 x4 (M = 8).  S = {1, 2}, N_S = 4:
  // p~ = (3/4, 1/4) against q = (1/4, 1/4) (not renormalised): KL_S = 3/4 ln 3 = 0.8239592165
  // bias = 1/(2*4) + (3/4)(3/4)/(2*8/4) + (1/4)(3/4)/(2*8/4) = 0.3125
  const auto p = count_states(column({1, 1, 1, 2, 3, 3})), q = count_states(column({1, 1, 2, 2, 4, 4, 4, 4}));
  const auto r = discrete_kl(p, q, 0, nullptr, UnseenStates::common_support);
  REQUIRE(r.finite);
  CHECK(r.kl == Approx(0.8239592165).epsilon(1e-9));
  CHECK(r.kl_bias_corrected == Approx(0.8239592165 - 0.3125).epsilon(1e-9));
  CHECK(r.p_mass_unsupported == Approx(1.0 / 3).epsilon(1e-12));
  CHECK(r.states_unsupported == 1);
  // Good-Turing missing mass of q: no singleton, (0 + 1)/(8 + 1); P(Poisson(6/9) >= 2) = 0.144
  CHECK(r.q_missing_mass == Approx(1.0 / 9).epsilon(1e-12));
  CHECK_FALSE(r.excess_unsupported);
  // q's mass off p's states counts (not renormalised away): p all 4s against q = 1..4 equally
  const auto all4 = discrete_kl(count_states(column({4, 4, 4, 4})), count_states(column({1, 2, 3, 4})), 0, nullptr,
                                UnseenStates::common_support);
  CHECK(all4.kl == Approx(std::log(4.0)).epsilon(1e-12));
  // with no unseen state it is the plain plug-in KL
  const auto same = discrete_kl(count_states(column({1, 1, 2, 2})), count_states(column({1, 2, 2, 2})), 0, nullptr,
                                UnseenStates::common_support);
  CHECK(same.kl == Approx(0.1438410362).epsilon(1e-9));
  CHECK(same.p_mass_unsupported == 0);
  // a real divergence: half of p on a state q never saw in 100 draws (lambda = 51/101)
  std::vector<double> pv(51, 3.0), qv(100, 1.0);
  pv[0] = 1;
  const auto ex = discrete_kl(count_states(column(pv)), count_states(column(qv)), 0, nullptr, UnseenStates::common_support);
  CHECK(ex.excess_unsupported);
  CHECK_THAT(ex.note, Catch::Contains("more than sampling q explains"));
  // nothing in common: +inf, flagged
  const auto none = discrete_kl(count_states(column({5, 5})), count_states(column({1, 2})), 0, nullptr,
                                UnseenStates::common_support);
  CHECK_FALSE(none.finite);
  CHECK(std::isinf(none.kl));
}

TEST_CASE("discrete refuses non-integer and NaN input", "[discrete][hard]") {
  CHECK_THROWS_WITH(count_states(column({1, 2.5})), Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(count_states(column({1, NAN})), Catch::Contains("non-finite"));
}

// ---------------------------------------------------------------------------------------------
// NSB (Nemenman, Shafee & Bialek 2002)

static Histogram hist(const std::vector<double>& counts) {
  Histogram h;
  h.dim = 1;
  long long s = 0;
  for (double c : counts) { h.counts[{s++}] = c; h.n += c; }
  return h;
}

// Independent NSB quadrature: uniform grid in xi (the NSB prior is uniform in xi on [0, ln K]),
// a(xi) by bisection, midpoint rule, evidence from exact log-sums ln Gamma(a+n)/Gamma(a) =
// sum_{j<n} ln(a+j) (integer counts).  The library integrates in ln a with Gauss-Legendre panels.
static double nsb_by_xi_grid(const std::vector<double>& counts, double K, int M, double* sd = nullptr) {
  double N = 0, kobs = 0;
  for (double c : counts) { N += c; kobs += c > 0; }
  auto lgd = [](double x, double n) { double s = 0; for (int j = 0; j < int(n); ++j) s += std::log(x + j); return s; };
  auto a_of_xi = [&](double xi) {
    double lo = -80, hi = 60;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (nsb_xi(std::exp(mid), K) < xi ? lo : hi) = mid;
    }
    return std::exp(0.5 * (lo + hi));
  };
  std::vector<double> la(M), e1(M), e2(M);
  double lmax = -1e300;
  for (int i = 0; i < M; ++i) {
    const double a = a_of_xi((i + 0.5) / M * std::log(K)), A = K * a, Ap = N + A;
    double l = -lgd(A, N), h1 = 0, su = 0, su2 = 0, sal2 = 0, dg = 0;
    for (double c : counts) l += lgd(a, c);
    std::vector<std::pair<double, double>> al;  // (alpha, multiplicity)
    for (double c : counts) al.push_back({c + a, 1});
    al.push_back({a, K - kobs});
    const double p2 = digamma(Ap + 2), t2 = trigamma(Ap + 2);
    for (auto [x, m] : al) {
      h1 += m * x / Ap * (digamma(Ap + 1) - digamma(x + 1));
      const double u = x * (digamma(x + 1) - p2);
      su += m * u; su2 += m * u * u; sal2 += m * x * x;
      dg += m * x * (x + 1) * (std::pow(digamma(x + 2) - p2, 2) + trigamma(x + 2) - t2);
    }
    la[i] = l; e1[i] = h1;
    e2[i] = ((su * su - su2) - t2 * (Ap * Ap - sal2) + dg) / (Ap * (Ap + 1));
    lmax = std::max(lmax, l);
  }
  double Z = 0, S = 0, S2 = 0;
  for (int i = 0; i < M; ++i) { const double w = std::exp(la[i] - lmax); Z += w; S += w * e1[i]; S2 += w * e2[i]; }
  if (sd) *sd = std::sqrt(S2 / Z - (S / Z) * (S / Z));
  return S / Z;
}

TEST_CASE("trigamma and the NSB prior mean xi(a)", "[discrete][nsb]") {
  CHECK(trigamma(1) == Approx(M_PI * M_PI / 6).epsilon(1e-14));
  CHECK(trigamma(0.5) == Approx(M_PI * M_PI / 2).epsilon(1e-14));
  CHECK(trigamma(3.7) == Approx(0.31003785767003833).epsilon(1e-14));  // scipy.special.polygamma(1, 3.7)
  CHECK(trigamma(1e8) == Approx(1e-8 + 5e-17).epsilon(1e-14));
  // small a: xi = (K-1) psi1(1) a + (K^2-1) psi2(1) a^2 / 2 + O(K^3 a^3), psi2(1) = -2 zeta(3)
  CHECK(nsb_xi(1e-4, 10) == Approx(9 * M_PI * M_PI / 6 * 1e-4 - 99 * 1.2020569031595942 * 1e-8).margin(3e-9));
  CHECK(nsb_xi(1, 2) == Approx(digamma(3) - digamma(2)).epsilon(1e-14));      // = 1/2
  CHECK(nsb_xi(1e9, 10) == Approx(std::log(10.0)).epsilon(1e-9));
}

TEST_CASE("NSB agrees with independent quadratures", "[discrete][nsb]") {
  // (1) a different parametrisation and grid, in this test (uniform xi grid, M = 20000)
  const std::vector<std::pair<std::vector<double>, double>> cases = {
      {{3, 1}, 2}, {{3, 1}, 10}, {{5, 3, 2, 1, 1}, 10}, {{100}, 10}, {{2, 2, 1, 1, 1, 1}, 20},
      {{40, 30, 20, 5, 3, 1, 1}, 12}};
  for (const auto& [c, K] : cases) {
    double sd_ref = 0;
    const double ref = nsb_by_xi_grid(c, K, 20000, &sd_ref);
    const NsbResult r = nsb_entropy(hist(c), K);
    INFO("counts of size " << c.size() << ", K " << K);
    CHECK(r.value == Approx(ref).margin(2e-7));
    CHECK(r.sd == Approx(sd_ref).margin(2e-6));
    CHECK(r.K == K);
  }
  // (2) scipy.integrate.quad in ln a with exact log-sum evidence (nsb_reference in
  // tests/bench/entropy_bench.py; values printed by `entropy_bench.py --nsb-check`)
  CHECK(nsb_entropy(hist({3, 1}), 2).value == Approx(0.5634701860661103).margin(1e-10));
  CHECK(nsb_entropy(hist({5, 3, 2, 1, 1}), 10).value == Approx(1.7146385213622988).margin(1e-10));
  CHECK(nsb_entropy(hist(std::vector<double>(10, 10)), 10).value == Approx(2.2929765675598692).margin(1e-10));
  CHECK(nsb_entropy(hist({40, 30, 20, 5, 3, 1, 1}), 12).value == Approx(1.437042108573641).margin(1e-10));
  // (3) exact: with one observation the posterior over a is the prior (p(n|a) = 1/K for every a)
  // and, by symmetry of the K possible outcomes, E[H|n] = the prior mean of H = (1/ln K) int xi
  // dxi = ln K / 2.
  for (double K : {2.0, 10.0, 1e9}) CHECK(nsb_entropy(hist({1}), K).value == Approx(0.5 * std::log(K)).epsilon(1e-10));
}

TEST_CASE("NSB -> the true entropy on a uniform K = 10 sample as N grows", "[discrete][nsb]") {
  Rng rng(11);
  double prev_sd = 1e9;
  for (int N : {30, 300, 3000, 30000, 300000}) {
    Samples X(N, 1);
    for (int i = 0; i < N; ++i) X(i, 0) = double(rng.below(10));
    const Histogram h = count_states(X);
    const NsbResult r = nsb_entropy(h, 10);
    const DiscreteEntropy de = discrete_entropy(h);
    INFO("N = " << N << ": nsb " << r.value << " sd " << r.sd << " plugin " << de.plugin);
    CHECK(std::isfinite(r.value));
    CHECK(std::fabs(r.value - std::log(10.0)) < 3 * r.sd);  // within its own posterior sd
    CHECK(r.sd < prev_sd);
    prev_sd = r.sd;
    // the prior's pull vanishes like 1/N: NSB - plug-in within the Miller-Madow term (K-1)/(2N)
    if (N >= 300) CHECK(std::fabs(r.value - de.plugin) < 9.0 / (2 * N));
  }
  CHECK(prev_sd < 2e-5);
}

TEST_CASE("NSB on undersampled data: less biased than plug-in and Miller-Madow", "[discrete][nsb]") {
  // K = 50 states, N = 60 draws, 200 replicates; uniform and Zipf p_s ~ 1/s
  for (bool zipf : {false, true}) {
    std::vector<double> cdf(50);
    double z = 0, H = 0;
    for (int s = 0; s < 50; ++s) { z += zipf ? 1.0 / (s + 1) : 1.0; cdf[s] = z; }
    for (int s = 0; s < 50; ++s) { const double p = (zipf ? 1.0 / (s + 1) : 1.0) / z; H -= p * std::log(p); }
    Rng rng(7);
    double b_pl = 0, b_mm = 0, b_nsb = 0;
    const int R = 200;
    for (int r = 0; r < R; ++r) {
      Samples X(60, 1);
      for (int i = 0; i < 60; ++i)
        X(i, 0) = double(std::lower_bound(cdf.begin(), cdf.end(), rng.uniform() * z) - cdf.begin());
      const Histogram h = count_states(X);
      const auto e = discrete_entropy(h);
      b_pl += (e.plugin - H) / R;
      b_mm += (e.miller_madow - H) / R;
      b_nsb += (nsb_entropy(h, 50).value - H) / R;
    }
    INFO((zipf ? "zipf" : "uniform") << ": bias plugin " << b_pl << " mm " << b_mm << " nsb " << b_nsb);
    CHECK(std::fabs(b_nsb) < std::fabs(b_mm));
    CHECK(std::fabs(b_nsb) < 0.5 * std::fabs(b_pl));
    if (zipf) CHECK(std::fabs(b_nsb) < 0.5 * std::fabs(b_mm));  // measured -0.065 vs -0.219
  }
}

TEST_CASE("NSB degenerate cases: a clear value or a clear error, never NaN", "[discrete][nsb][hard]") {
  // K = 1: one possible state, H = 0 exactly
  const NsbResult one = nsb_entropy(hist({100}), 1);
  CHECK(one.value == 0);
  CHECK(one.sd == 0);
  // all counts in one of K states: small positive posterior mean, finite sd
  for (double K : {2.0, 10.0, 1e9}) {
    const NsbResult r = nsb_entropy(hist({100}), K);
    CHECK(std::isfinite(r.value));
    CHECK(r.value > 0);
    CHECK(r.value < 0.02);
    CHECK(std::isfinite(r.sd));
  }
  CHECK(nsb_entropy(hist({100}), 10).value == Approx(0.010243727912051004).margin(1e-10));  // scipy quad
  // N = 1 (see the exact ln K / 2 above), N = 2 in K = 2
  CHECK(std::isfinite(nsb_entropy(hist({1, 1}), 2).value));
  // errors
  CHECK_THROWS_WITH(nsb_entropy(hist({1, 2, 3}), 2), Catch::Contains("alphabet size K = 2"));
  CHECK_THROWS_WITH(nsb_entropy(hist({1, 2}), NAN), Catch::Contains("finite"));
  CHECK_THROWS_WITH(nsb_entropy(hist({1, 2}), 0.5), Catch::Contains(">= 1"));
  CHECK_THROWS_WITH(nsb_entropy(Histogram{}, 10), Catch::Contains("empty"));
  // huge counts and alphabets stay finite (stable lgamma differences)
  const NsbResult big = nsb_entropy(hist({1e7, 2e7, 3e7}), 3);
  CHECK(big.value == Approx(-(std::log(1.0 / 6) / 6 + std::log(1.0 / 3) / 3 + std::log(0.5) / 2)).margin(1e-6));
}

TEST_CASE("NSB alphabet: |Omega| when every state is inside, else the observed range", "[discrete][nsb]") {
  const Histogram h = count_states(column({2, 3, 3, 5}));
  const Box omega = integers_1_10();
  const Alphabet a = nsb_alphabet(h, &omega);
  CHECK(a.K == 10);
  CHECK(a.source == "Omega");
  const Alphabet b = nsb_alphabet(h, nullptr);
  CHECK(b.K == 4);  // 2..5
  CHECK(b.source == "observed range");
  const Histogram out = count_states(column({0, 3, 12}));
  CHECK(nsb_alphabet(out, &omega).K == 13);  // a state outside Omega: observed range 0..12
  Samples J(3, 2);
  J << 0, 1, 2, 1, 1, 4;
  CHECK(nsb_alphabet(count_states(J), nullptr).K == 3 * 4);
}

TEST_CASE("count_states: the lattice-array and the map paths give the same ordered histogram", "[discrete]") {
  // 2-D states with negatives; the same states shifted far apart force the map path
  Samples a(6, 2), b(6, 2);
  a << 3, -1, 2, 5, 3, -1, 2, 5, 2, 4, 3, -1;
  b = a;
  b.col(1) *= 1e9;  // range 6e9 per column: no flat array
  const Histogram ha = count_states(a), hb = count_states(b);
  REQUIRE(ha.counts.size() == 3);
  REQUIRE(hb.counts.size() == 3);
  auto ia = ha.counts.begin(), ib = hb.counts.begin();
  const std::vector<State> want{{2, 4}, {2, 5}, {3, -1}};
  const std::vector<double> count{1, 2, 3};
  for (std::size_t k = 0; k < 3; ++k, ++ia, ++ib) {
    CHECK(ia->first == want[k]);
    CHECK(ia->second == count[k]);
    CHECK(ib->first == State{want[k][0], want[k][1] * 1000000000LL});
    CHECK(ib->second == count[k]);
  }
  CHECK(ha.n == 6);
}

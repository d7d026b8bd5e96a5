#include <catch2/catch.hpp>

#include "dem/pair_force.hpp"
#include "numeric/rng.hpp"
#include "dem/system.hpp"
#include "geometry/periodic.hpp"
#include "helpers.hpp"

using namespace gran;
using dem::DemParams;
using dem::DemSystem;

static DemParams params(double kn, double mu, double frac) {
  DemParams p;
  p.law.kn = kn;
  p.law.kt = kn;
  p.law.mu = mu;
  p.dt_fraction = frac;
  return p;
}

// random non-overlapping gas (rejection sampling), radii r and 1.5 r, velocities of rms ~ v0
static Assembly random_gas(double L, int n, double r, double v0, std::uint64_t seed) {
  numeric::Rng rng(seed);
  std::vector<Vec2> x;
  std::vector<double> rad;
  while (static_cast<int>(x.size()) < n) {
    const double rr = (x.size() % 2) ? r : 1.5 * r;
    Vec2 p(L * rng.uniform(), L * rng.uniform());
    bool ok = true;
    Cell c;
    c.H = diag(L, L);
    for (std::size_t k = 0; k < x.size() && ok; ++k)
      ok = geometry::min_image(c, x[k], p).norm() > rr + rad[k] + 0.01;
    if (ok) { x.push_back(p); rad.push_back(rr); }
  }
  Assembly a = make_assembly(diag(L, L), x, rad);
  for (auto& v : a.velocity) v = Vec2(v0 * rng.normal(), v0 * rng.normal());
  for (auto& w : a.angular_velocity) w = v0 * rng.normal();
  return a;
}

static std::size_t brute_force_contacts(const Assembly& a) {
  std::size_t m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = i + 1; j < a.size(); ++j)
      if (geometry::min_image(a.cell, a.position[i], a.position[j]).norm() < a.radius[i] + a.radius[j]) ++m;
  return m;
}

TEST_CASE("two-disk head-on collision matches the harmonic solution") {
  // equal disks r = 0.5 (m = pi/4), relative speed 1: omega = sqrt(kn / m_red), m_red = m/2;
  // max overlap v/omega, contact duration pi/omega, elastic rebound.
  const double kn = 1e4;
  Assembly a = make_assembly(diag(10, 10), {Vec2(4.4, 5), Vec2(5.6, 5)}, {0.5, 0.5});
  a.velocity = {Vec2(0.5, 0), Vec2(-0.5, 0)};
  DemSystem s(a, params(kn, 0.5, 0.02));
  const double m_red = 0.5 * M_PI * 0.25;
  const double omega = std::sqrt(kn / m_red);
  double max_overlap = 0, t_in = -1, t_out = -1;
  for (int k = 0; k < 20000 && t_out < 0; ++k) {
    s.step();
    const auto cs = s.contacts();
    if (!cs.empty()) {
      if (t_in < 0) t_in = s.time();
      max_overlap = std::max(max_overlap, cs[0].overlap);
      CHECK(cs[0].fn == Approx(kn * cs[0].overlap).epsilon(1e-9));
      CHECK(cs[0].ft == Approx(0.0).margin(1e-12));
    } else if (t_in > 0) {
      t_out = s.time();
    }
  }
  REQUIRE(t_out > 0);
  CHECK(max_overlap == Approx(1.0 / omega).epsilon(2e-3));
  CHECK(t_out - t_in == Approx(M_PI / omega).margin(2.5 * s.dt()));
  const Assembly b = s.assembly();
  CHECK(b.velocity[0][0] == Approx(-0.5).epsilon(1e-3));  // elastic: velocities reversed
  CHECK(b.velocity[1][0] == Approx(0.5).epsilon(1e-3));
}

TEST_CASE("tangential spring in the engine: ft = -kt * (slip over the step), Coulomb cap") {
  // two disks overlapping by 0.01 along x; j moves up at 0.1 (no spin): vt = dv.t = 0.1
  const double kn = 1e4;
  Assembly a = make_assembly(diag(10, 10), {Vec2(4.5, 5), Vec2(5.49, 5)}, {0.5, 0.5});
  a.velocity = {Vec2(0, 0), Vec2(0, 0.1)};
  DemParams p = params(kn, 0.5, 0.02);
  p.dt = 1e-4;
  DemSystem s(a, p);
  s.step();
  auto cs = s.contacts();
  REQUIRE(cs.size() == 1);
  // after one step the slip is vt_half * dt with vt_half ~ 0.1 (force still tiny)
  CHECK(cs[0].ut == Approx(0.1 * 1e-4).epsilon(1e-3));
  CHECK(cs[0].ft == Approx(-kn * cs[0].ut));
}

TEST_CASE("Coulomb cap in the engine: |ft| = -kt ut below mu fn, sliding at |ft| = mu fn") {
  // Two disks r = 0.5 overlapping by 0.01 along x, j moving up at 0.1 without spin; masses and
  // inertias 1e12 so the contact forces leave the motion unchanged (steady driving, no
  // separation). With kn = kt = 1e4, mu = 0.5, dt = 1e-4: fn = kn delta ~ 100, cap mu fn ~ 50;
  // the spring grows by vt dt ~ 1e-5 per step (vt = dv.t = 0.1 * 0.99/|l|), so
  // ft ~ -0.1 * k (k steps) until |ft| reaches the cap after about 500 steps (|l| barely
  // changes: the y offset is 1e-5 k, delta = 1 - sqrt(0.99^2 + (1e-5 k)^2)). From then on the
  // contact slides with ft = -mu fn exactly. Both kernels of the pair pass.
  for (const bool scalar : {true, false}) {
    INFO("scalar pair pass: " << scalar);
    dem::set_scalar_pair_pass(scalar);
    const double kn = 1e4, mu = 0.5, dt = 1e-4;
    Assembly a = make_assembly(diag(10, 10), {Vec2(4.5, 5), Vec2(5.49, 5)}, {0.5, 0.5});
    a.mass = {1e12, 1e12};
    a.inertia = {1e12, 1e12};
    a.velocity = {Vec2(0, 0), Vec2(0, 0.1)};
    DemParams p = params(kn, mu, 0.02);
    p.dt = dt;
    DemSystem s(a, p);
    auto expected_delta = [&]() { return 1.0 - std::hypot(0.99, 0.1 * s.time()); };
    for (int k = 1; k <= 1000; ++k) {
      s.step();
      const auto cs = s.contacts();
      REQUIRE(cs.size() == 1);
      const Contact& c = cs[0];
      CHECK(c.fn == Approx(kn * expected_delta()).epsilon(1e-6));
      if (k <= 480) {  // below the cap: elastic spring, ft = -0.1 k within 1e-4
        CHECK_FALSE(c.sliding);
        CHECK(c.ft == Approx(-0.1 * k).epsilon(1e-4));
        CHECK(std::abs(c.ft) < mu * c.fn);
      } else if (k >= 520) {  // cap reached: sliding at the Coulomb limit
        CHECK(c.sliding);
        CHECK(c.ft == Approx(-mu * c.fn).epsilon(1e-12));
        CHECK(c.ut == Approx(mu * c.fn / kn).epsilon(1e-12));  // spring reset to the cap
      }
    }
    dem::set_scalar_pair_pass(false);
  }
}

TEST_CASE("energy is conserved without damping and friction (frictionless gas, 1e-3)") {
  Assembly a = random_gas(8, 40, 0.3, 1.0, 7);
  DemSystem s(a, params(1e4, 0.0, 0.05));
  const double e0 = s.kinetic_energy() + s.elastic_energy();
  double worst = 0;
  long contacts_seen = 0;
  for (int k = 0; k < 20000; ++k) {
    s.step();
    contacts_seen += static_cast<long>(s.contact_count());
    worst = std::max(worst, std::abs(s.kinetic_energy() + s.elastic_energy() - e0) / e0);
  }
  CHECK(contacts_seen > 1000);  // the gas really collides
  CHECK(worst < 1e-3);
}

TEST_CASE("a superimposed rigid rotation leaves fn and ft unchanged (objectivity)") {
  // reference: disks in contact along x, tangential history, slow relative slip
  auto build = [](double phi, double Omega) {
    const Vec2 c(5, 5);
    Mat2 R;
    R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
    const Vec2 x0 = c + R * Vec2(-0.495, 0), x1 = c + R * Vec2(0.495, 0);
    Assembly a = make_assembly(diag(10, 10), {x0, x1}, {0.5, 0.5});
    const Vec2 v_rel = R * Vec2(0, 0.01);          // relative tangential motion
    auto spin = [&](const Vec2& x) { return Vec2(-Omega * (x - c)[1], Omega * (x - c)[0]); };
    a.velocity = {spin(x0), Vec2(spin(x1) + v_rel)};
    a.angular_velocity = {Omega, Omega};
    std::vector<Contact> h(1);
    h[0].i = 0; h[0].j = 1; h[0].ut = 1e-4;        // ft = -1 initially
    DemParams p = params(1e4, 0.5, 0.02);
    p.dt = 1e-4;
    return DemSystem(a, p, Mat2::Zero(), h);
  };
  DemSystem ref = build(0.0, 0.0), rot = build(0.7, 1.0);
  const auto c0 = ref.contacts(), c1 = rot.contacts();
  REQUIRE(c0.size() == 1);
  REQUIRE(c1.size() == 1);
  CHECK(c1[0].fn == Approx(c0[0].fn).epsilon(1e-9));
  ref.step();
  rot.step();
  const auto d0 = ref.contacts(), d1 = rot.contacts();
  // a non-objective slip (r_i + r_j instead of the contact-point arms) would shift ft by
  // kt * Omega * delta * dt = 1e-2 here. The scheme is objective up to the O(dt) lag of the
  // end-of-step normal: |d vt| <= 2 Omega vn dt, vn ~ 1.3e-2 from the half kick of fn = 100,
  // i.e. |d ft| <= kt dt * 2.6e-6 = 2.6e-6 (relative 2.6e-6); we allow 1e-5.
  CHECK(d1[0].fn == Approx(d0[0].fn).epsilon(1e-6));
  CHECK(d1[0].ft == Approx(d0[0].ft).epsilon(1e-5));
  CHECK(d0[0].ft == Approx(-1.0 - 1e4 * 0.01 * 1e-4).epsilon(1e-3));
}

TEST_CASE("contact-free gas under an imposed velocity gradient stays affine") {
  std::vector<Vec2> x;
  std::vector<double> r;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) { x.emplace_back(1 + 2.0 * i, 1 + 2.0 * j); r.push_back(0.2); }
  Mat2 L;
  L << -0.02, 0.05, 0.01, 0.03;  // compression, extension and shear
  Assembly a = make_assembly(diag(10, 10), x, r);
  for (std::size_t k = 0; k < x.size(); ++k) a.velocity[k] = L * x[k];  // affine total velocity
  DemParams p = params(1e4, 0.5, 0.1);
  p.damping = 0.5;
  DemSystem s(a, p, L);
  const Mat2 H0 = s.H();
  s.run(5000);
  const Mat2 F = s.H() * H0.inverse();
  const Assembly b = s.assembly();
  double worst_u = 0, worst_x = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    worst_u = std::max(worst_u, (b.velocity[k] - L * b.position[k]).norm());
    worst_x = std::max(worst_x, (s.unwrapped_position(k) - F * x[k]).norm());
  }
  CHECK(s.contact_count() == 0);
  // fluctuations stay zero: only the rounding of u = v - L x at start (~1e-17) remains
  CHECK(s.kinetic_energy() < 1e-28);
  CHECK(worst_u < 1e-14);
  CHECK(worst_x < 1e-12);          // positions follow the cell exactly
  // H(t) = (I + L dt)^n H0
  Mat2 Fn = Mat2::Identity();
  for (int k = 0; k < 5000; ++k) Fn = (Mat2::Identity() + s.dt() * L) * Fn;
  CHECK((F - Fn).norm() < 1e-12);
}

TEST_CASE("contacts across each boundary and a corner (cell list and all-pairs paths)") {
  const double kn = 1e4;
  SECTION("6 x 4 cell: cell list") {
    Assembly a = make_assembly(diag(6, 4),
                               {Vec2(0.2, 2.0), Vec2(5.3, 2.0),      // left/right, overlap 0.1
                                Vec2(3.0, 0.3), Vec2(3.0, 3.35),     // bottom/top, overlap 0.05
                                Vec2(5.8, 3.8), Vec2(0.25, 0.2)},    // corner
                               {0.5, 0.5, 0.5, 0.5, 0.35, 0.35});
    DemSystem s(a, params(kn, 0.5, 0.1));
    auto cs = s.contacts();
    REQUIRE(cs.size() == 3);
    CHECK(cs[0].i == 0); CHECK(cs[0].j == 1); CHECK(cs[0].shift == Image{-1, 0});
    CHECK(cs[0].overlap == Approx(0.1));
    CHECK(cs[0].fn == Approx(kn * 0.1));
    CHECK(cs[1].i == 2); CHECK(cs[1].j == 3); CHECK(cs[1].shift == Image{0, -1});
    CHECK(cs[1].overlap == Approx(0.05));
    CHECK(cs[2].i == 4); CHECK(cs[2].j == 5); CHECK(cs[2].shift == Image{1, 1});
    CHECK(cs[2].overlap == Approx(0.7 - std::hypot(0.45, 0.4)));
    // branch of (0,1) points left: the force on 1 pushes it left (towards -x through the wall)
    const Mat2 sig = s.stress();
    CHECK(sig(0, 0) == Approx((0.9 * kn * 0.1 + 0) / 24 +
                              (std::hypot(0.45, 0.4) * kn * cs[2].overlap * 0.45 * 0.45 /
                               (0.45 * 0.45 + 0.4 * 0.4)) / 24));
    CHECK(sig(1, 1) > 0);
  }
  SECTION("2.5 x 2.5 cell: all-pairs path") {
    Assembly a = make_assembly(diag(2.5, 2.5), {Vec2(2.4, 2.4), Vec2(0.3, 0.3)}, {0.3, 0.3});
    DemSystem s(a, params(kn, 0.5, 0.1));
    auto cs = s.contacts();
    REQUIRE(cs.size() == 1);
    CHECK(cs[0].shift == Image{1, 1});
    CHECK(cs[0].overlap == Approx(0.6 - std::hypot(0.4, 0.4)));
  }
}

TEST_CASE("neighbour list stays complete while the cell deforms (vs all-pairs count)") {
  Assembly a = random_gas(20, 250, 0.35, 1.0, 11);
  Mat2 L;
  L << -0.3, 0.2, 0.0, 0.25;
  DemParams p = params(1e4, 0.5, 0.1);
  DemSystem s(a, p, L);
  std::size_t mismatches = 0, total = 0;
  for (int k = 0; k < 3000; ++k) {
    s.step();
    if (k % 10 == 0) {
      const std::size_t m = s.contact_count();
      total += m;
      if (m != brute_force_contacts(s.assembly())) ++mismatches;
    }
  }
  CHECK(total > 100);
  CHECK(mismatches == 0);
  CHECK(s.rebuilds() > 1);
}

TEST_CASE("serialized state resumes to identical bytes") {
  Assembly a = random_gas(10, 60, 0.3, 1.0, 3);
  Mat2 L;
  L << -0.1, 0, 0, 0.05;
  DemParams p = params(1e4, 0.5, 0.1);
  p.damping = 0.1;
  DemSystem s(a, p, L);
  s.run(500);
  std::vector<char> mid;
  s.serialize(mid);
  s.run(500);
  DemSystem t;
  std::size_t off = 0;
  t.deserialize(mid, off);
  CHECK(off == mid.size());
  t.run(500);
  std::vector<char> b1, b2;
  s.serialize(b1);
  t.serialize(b2);
  CHECK(b1 == b2);
  std::vector<char> bad(mid.begin(), mid.begin() + 100);
  off = 0;
  DemSystem u;
  CHECK_THROWS(u.deserialize(bad, off));
}

// The contact law and the pair evaluation are one template (pair_force-inl.h) over the lane type:
// the scalar pass (double) and the SIMD pass on every Highway target this CPU runs (AVX3, AVX2,
// SSE4, SSSE3, the one-lane fallback) must give the same bits. A sheared, compressed frictional
// gas with many sliding contacts, run 200 steps from one state with each kernel: the whole engine
// state (positions, velocities, forces, springs, flags, stress sums: the checkpoint block) is
// byte-identical.
TEST_CASE("scalar pass and every SIMD target give byte-identical trajectories") {
  Assembly a = random_gas(20, 299, 0.35, 0.5, 21);  // area fraction 0.47
  Mat2 L;
  L << -0.2, 0.3, 0.0, -0.1;  // area x 0.55 over the 4000 steps below: about 0.85
  DemParams p = params(1e4, 0.3, 0.1);
  p.damping = 0.05;
  DemSystem s(a, p, L);
  s.run(4000);  // compressed until contacts carry load
  std::vector<char> mid;
  s.serialize(mid);
  auto run_with = [&](const std::string& target) {  // "" = the scalar pass
    dem::set_scalar_pair_pass(target.empty());
    if (!target.empty()) dem::set_simd_target(target);
    INFO("kernel: " << dem::pair_pass_kernel());
    DemSystem t;
    std::size_t off = 0;
    t.deserialize(mid, off);
    t.run(200);
    dem::set_scalar_pair_pass(false);
    dem::set_simd_target("");
    return t;
  };
  const DemSystem ref = run_with("");
  std::vector<char> ref_bytes;
  ref.serialize(ref_bytes);
  const std::vector<Contact> cr = ref.contacts();
  REQUIRE(cr.size() > 300);
  std::size_t sliding = 0;
  for (const Contact& c : cr) sliding += c.sliding;
  CHECK(sliding > 10);
  CHECK(ref.pair_count() % 8 != 0);  // the SIMD passes' scalar tail is exercised too
  const std::vector<std::string> targets = dem::available_simd_targets();
  REQUIRE(!targets.empty());
  for (const std::string& target : targets) {
    INFO("SIMD target " << target);
    const DemSystem t = run_with(target);
    std::vector<char> bytes;
    t.serialize(bytes);
    CHECK(bytes == ref_bytes);
    const std::vector<Contact> ct = t.contacts();
    REQUIRE(ct.size() == cr.size());
    for (std::size_t k = 0; k < ct.size(); ++k) {
      CHECK(ct[k].fn == cr[k].fn);  // exactly
      CHECK(ct[k].ft == cr[k].ft);
      CHECK(ct[k].sliding == cr[k].sliding);
    }
    CHECK(t.stress() == ref.stress());
  }
  // the dispatch can be restricted to one target and restored; an unknown name is refused
  dem::set_simd_target(targets.back());
  CHECK(dem::simd_target() == targets.back());
  dem::set_simd_target("");
  CHECK(dem::simd_target() == targets.front());
  CHECK_THROWS_AS(dem::set_simd_target("NEON"), std::invalid_argument);
}

TEST_CASE("overlap census: count, deepest ratio and pair, closest centres (hand-computed)") {
  // disks 0,1 (r 0.5 and 0.5) at distance 0.6: delta 0.4 = 0.8 of the smaller radius;
  // disks 2,3 (r 0.5 and 1.0) at distance 1.4: delta 0.1 = 0.2 of the smaller radius;
  // disk 4 alone
  const Assembly a = make_assembly(diag(20, 20),
                                   {Vec2(2, 2), Vec2(2.6, 2), Vec2(10, 10), Vec2(11.4, 10), Vec2(5, 15)},
                                   {0.5, 0.5, 0.5, 1.0, 0.5});
  DemSystem s(a, params(1e3, 0.5, 0.1));
  const auto c = s.overlaps_above(0.25);
  CHECK(c.count == 1);
  CHECK(c.worst == Approx(0.8));
  CHECK(std::min(c.i, c.j) == 0);
  CHECK(std::max(c.i, c.j) == 1);
  CHECK(c.closest == Approx(0.6));
  CHECK(s.overlaps_above(0.1).count == 2);
  CHECK(s.overlaps_above(0.9).count == 0);
  CHECK(s.max_overlap_ratio() == Approx(0.8));
  // a small disk inside a large one: ratio >= 2
  const Assembly b = make_assembly(diag(20, 20), {Vec2(5, 5), Vec2(5.2, 5)}, {1.0, 0.5});
  CHECK(DemSystem(b, params(1e3, 0.5, 0.1)).overlaps_above(0.25).worst == Approx((1.5 - 0.2) / 0.5));
}

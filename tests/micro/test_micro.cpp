// Micro quantities with known answers (study.md section 4).
#include <catch2/catch.hpp>

#include <cmath>

#include "../topology/fixtures.hpp"
#include "geometry/bulk.hpp"
#include "micro/micro.hpp"
#include "topology/topology.hpp"

using namespace gran;
using micro::contact_movement;
using micro::extract_micro;

namespace {

Mat2 mat(double a, double b, double c, double d) {
  Mat2 m;
  m << a, b, c, d;
  return m;
}

}  // namespace

TEST_CASE("affine motion: every void rate equals the imposed L", "[micro]") {
  // Shifted so that voids cross the periodic boundary (image velocities C * shift matter).
  Snapshot s = fixtures::snapshot(fixtures::triangular(6, 4, 0.5, Vec2(-0.3, -0.2)), {});
  s.contacts = fixtures::find_contacts(s.assembly);
  const Mat2 L = mat(-1.0, 0.3, -0.2, 0.6);
  fixtures::affine_movements(s, L);
  const auto topo = topology::build_topology(s, "affine");
  const micro::Micro m = extract_micro(s, topo, "affine");
  REQUIRE(m.has_movements);
  REQUIRE(m.voids.face.size() == 48);
  for (std::size_t v = 0; v < m.voids.face.size(); ++v) {
    CHECK(m.voids.dilation[v] == Approx(L(0, 0) + L(1, 1)).margin(1e-12));
    CHECK(m.voids.compression[v] == Approx(L(0, 0) - L(1, 1)).margin(1e-12));
    CHECK(m.voids.shear[v] == Approx(L(0, 1) + L(1, 0)).margin(1e-12));
    CHECK(m.voids.rotation[v] == Approx(L(0, 1) - L(1, 0)).margin(1e-12));
  }
  CHECK(m.identities.void_velocity_gradient < 1e-12);
  // No fluctuation anywhere: particle velocities vanish.
  for (std::size_t p = 0; p < m.particles.id.size(); ++p) {
    CHECK(m.particles.velocity_x[p] == Approx(0).margin(1e-12));
    CHECK(m.particles.velocity_y[p] == Approx(0).margin(1e-12));
  }
  // (the contact rates of this field are pinned in test_contact_rates.cpp)
  CHECK(m.bulk.velocity_gradient.isApprox(L, 1e-12));
}

TEST_CASE("affine motion with a finite cluster in a void: identity over voids + outer faces", "[micro]") {
  Assembly a = fixtures::square(4, 4);
  const double sd = 0.1, h = sd * std::sqrt(3.0) / 2;
  fixtures::add_particle(a, Vec2(0.5 - sd / 2, 0.5 - h / 3), 0.05);
  fixtures::add_particle(a, Vec2(0.5 + sd / 2, 0.5 - h / 3), 0.05);
  fixtures::add_particle(a, Vec2(0.5, 0.5 + 2 * h / 3), 0.05);
  Snapshot s = fixtures::snapshot(a, fixtures::find_contacts(a));
  const Mat2 L = mat(-1.0, 0.4, 0.0, 0.7);
  fixtures::affine_movements(s, L);
  // add a non-affine wiggle: the identity is topological and must still hold
  for (std::size_t p = 0; p < a.size(); ++p) s.displacement_rate[p] += 0.05 * Vec2(std::sin(3.0 * p), std::cos(p));
  const auto topo = topology::build_topology(s, "cluster");
  REQUIRE(topo.inv.tiled);
  const micro::Micro m = extract_micro(s, topo, "cluster");
  CHECK(m.voids.face.size() == 17);
  CHECK(m.identities.void_velocity_gradient < 1e-12);
}

TEST_CASE("Green's theorem on a polygon is exact for affine fields", "[micro]") {
  const std::vector<Vec2> X = {{0, 0}, {2, 0}, {2.5, 1}, {1, 2}, {-0.5, 1}};
  const Mat2 L = mat(0.4, -1.2, 0.7, 0.1);
  const Vec2 c(3, -4);
  std::vector<Vec2> V;
  for (const Vec2& x : X) V.push_back(L * x + c);
  double area = 0;
  const Mat2 G = micro::polygon_velocity_gradient(X, V, &area);
  CHECK(G.isApprox(L, 1e-13));
  CHECK(area == Approx(0.5 * (0 + 2 * 1 + (2.5 * 2 - 1 * 1) + (1 * 1 + 0.5 * 2) + 0)));
}

TEST_CASE("contact movements: rigid pair motion, pure rolling, superimposed spin", "[micro]") {
  const double ap = 0.5, aq = 0.75;
  const Vec2 l(1.0, 1.25);  // |l| = 1.6008 != ap + aq would break objectivity; use a consistent one
  const Vec2 lc = l.normalized() * (ap + aq);
  SECTION("rigid translation + rotation of the pair: zero slip and rolling") {
    const double W = 0.37;
    const Vec2 dv = W * Vec2(-lc.y(), lc.x());  // dv = W k x l
    const auto m = contact_movement(dv, lc, ap, aq, W, W);
    CHECK(m.slip == Approx(0).margin(1e-15));
    CHECK(m.rolling == Approx(0).margin(1e-15));
    CHECK(m.rigid_rotation == Approx(W));
    CHECK(m.normal == Approx(0).margin(1e-15));
  }
  SECTION("pure rolling of q on a fixed p: zero slip, rolling = -a_q w_q ... known value") {
    // q rolls without slip on fixed p: contact point of q at rest, q's centre moves with
    // dv = w_q a_q t (k x (a_q n) = a_q w_q t).
    const double wq = 1.3;
    const Vec2 n = lc.normalized(), t(-n.y(), n.x());
    const auto m = contact_movement(wq * aq * t, lc, ap, aq, 0.0, wq);
    CHECK(m.slip == Approx(0).margin(1e-15));
    const double wrig = wq * aq / (ap + aq);
    CHECK(m.rigid_rotation == Approx(wrig));
    CHECK(m.rolling == Approx(0.5 * ((ap - aq) * wrig + aq * wq)));
    CHECK(m.rolling != Approx(0));
  }
  SECTION("pure sliding: slip = dv.t, no rolling when a_p = a_q and no spins... ") {
    const Vec2 n = lc.normalized(), t(-n.y(), n.x());
    const auto m = contact_movement(0.2 * t + 0.05 * n, lc, ap, ap, 0, 0);
    CHECK(m.slip == Approx(0.2));
    CHECK(m.normal == Approx(0.05));
    CHECK(m.rolling == Approx(0).margin(1e-15));
  }
  SECTION("objectivity: a superimposed rigid spin changes neither slip nor rolling") {
    const Vec2 dv(0.3, -0.1);
    const auto m0 = contact_movement(dv, lc, ap, aq, 0.2, -0.4);
    const double W = 2.5;
    const auto m1 = contact_movement(dv + W * Vec2(-lc.y(), lc.x()), lc, ap, aq, 0.2 + W, -0.4 + W);
    CHECK(m1.slip == Approx(m0.slip).margin(1e-14));
    CHECK(m1.rolling == Approx(m0.rolling).margin(1e-14));
    CHECK(m1.rigid_rotation == Approx(m0.rigid_rotation + W));
  }
}

TEST_CASE("hand-made particle stress (Bagi 1996, contact at mid-overlap)", "[micro]") {
  // Two disks r = 0.5 overlapping by 0.1 along x in a large cell, fn = 2, ft = 0.5.
  Assembly a;
  a.cell.H << 10, 0, 0, 10;
  fixtures::add_particle(a, Vec2(2, 2), 0.5);
  fixtures::add_particle(a, Vec2(2.9, 2), 0.5);
  Contact c;
  c.i = 0, c.j = 1, c.fn = 2, c.ft = 0.5, c.overlap = 0.1;
  const auto s = micro::particle_stresses(a, {c});
  // n = (1,0), f = (2, 0.5), a_p = 0.5 - 0.05 = 0.45; sigma = a_p n (x) f / (pi r^2).
  const double k = 0.45 / (M_PI * 0.25);
  CHECK(s[0](0, 0) == Approx(2 * k));
  CHECK(s[0](0, 1) == Approx(0.5 * k));
  CHECK(s[0](1, 0) == Approx(0).margin(1e-15));
  CHECK(s[0](1, 1) == Approx(0).margin(1e-15));
  CHECK(s[1].isApprox(s[0]));
  // sum A_p sigma_p = l (x) f = A sigma_bulk
  const Mat2 sum = M_PI * 0.25 * (s[0] + s[1]);
  CHECK(sum.isApprox(a.cell.area() * geometry::bulk_stress(a, {c}), 1e-14));
  CHECK(sum(0, 0) == Approx(0.9 * 2));
}

TEST_CASE("triangular packing under isotropic load: particle pressure, identities, journal", "[micro]") {
  Snapshot s = fixtures::snapshot(fixtures::triangular(6, 4, 0.5), {});
  s.contacts = fixtures::find_contacts(s.assembly);
  for (auto& c : s.contacts) c.fn = 1.0, c.ft = 0.0;
  // Random-looking but deterministic movements, non-affine: identities must still hold.
  s.movement_increment = 1e-4;
  const std::size_t n = s.assembly.size();
  for (std::size_t p = 0; p < n; ++p) {
    s.displacement_rate.push_back(Vec2(std::sin(1.7 * p), std::cos(2.3 * p)) * 0.1 +
                                  mat(-1, 0, 0, 0.5) * s.assembly.position[p]);
    s.rotation_rate.push_back(0.3 * std::sin(0.9 * p));
  }
  s.cell_rate = mat(-1, 0, 0, 0.5) * s.assembly.cell.H;
  s.stress = geometry::bulk_stress(s.assembly, s.contacts);
  const auto topo = topology::build_topology(s, "tri");
  const micro::Micro m = extract_micro(s, topo, "tri");
  // Bulk: 6 contacts of force 1 at distance 1 per particle, 3 per particle:
  // sigma = (1/A) * 3N * (n (x) n averaged) = isotropic with p = 3N/(2A) * 1.
  const double A = s.assembly.cell.area();
  CHECK(m.bulk.p == Approx(3.0 * n / (2 * A)));
  CHECK(m.bulk.q == Approx(0).margin(1e-12));
  CHECK(m.bulk.coordination == Approx(6));
  CHECK(m.bulk.coordination_rattler_free == Approx(6));
  CHECK(m.bulk.fabric.isApprox(0.5 * Mat2::Identity(), 1e-12));
  CHECK(m.bulk.rattler_fraction == 0);
  CHECK(m.bulk.d_mean == Approx(1.0));
  // Particle stress: 6 contacts, a_p = 0.5, f = 1: sigma = 6 * 0.5 * (I/2) / (pi/4) -> p_p.
  const double pp = 6 * 0.5 * 0.5 / (M_PI * 0.25);
  for (std::size_t q = 0; q < m.particles.id.size(); ++q) {
    CHECK(m.particles.coordination[q] == 6);
    CHECK(m.particles.stress_pressure[q] == Approx(pp / m.bulk.p));
    CHECK(m.particles.stress_deviator[q] == Approx(0).margin(1e-12));
  }
  // Force normalisation by p d_mean.
  CHECK(m.contacts.normal_force[0] == Approx(1.0 / m.bulk.p));
  CHECK(m.identities.particle_stress < 1e-13);
  CHECK(m.identities.void_velocity_gradient < 1e-12);
  CHECK(m.identities.spin_slip < 1e-12);
  CHECK(m.identities.spin_rolling < 1e-12);
  CHECK(m.identities.recorded_stress < 1e-14);
  // Mean fluctuation removed.
  double mx = 0;
  for (double v : m.particles.velocity_x) mx += v;
  CHECK(mx == Approx(0).margin(1e-12));
  for (const auto& j : m.contacts.journal) CHECK((j[0] == 3 && j[1] == 3));
  for (double th : m.contacts.orientation) {
    CHECK(th >= 0);
    CHECK(th < M_PI);
    const double k = th / (M_PI / 3);
    CHECK(std::abs(k - std::round(k)) < 1e-12);
  }
}

TEST_CASE("bad input: NaN forces, empty contacts, missing movements", "[micro]") {
  Snapshot s = fixtures::snapshot(fixtures::square(4, 4), {});
  s.contacts = fixtures::find_contacts(s.assembly);
  const auto topo = topology::build_topology(s, "sq");
  SECTION("missing movements are an error by default") {
    CHECK_THROWS_WITH(extract_micro(s, topo, "frame 3"),
                      Catch::StartsWith("frame 3:") && Catch::Contains("no movements"));
  }
  SECTION("documented skip: NaN movements, flag false") {
    micro::Options o;
    o.movements = micro::MovementSource::kSkip;
    for (auto& c : s.contacts) c.fn = 1.0;
    const auto m = extract_micro(s, topo, "frame 3", o);
    CHECK_FALSE(m.has_movements);
    CHECK(std::isnan(m.particles.velocity_x[0]));
    CHECK(std::isnan(m.identities.void_velocity_gradient));
    // Uniform square lattice: p = 1 (N contacts per axis, A = N), p_p = 0.5 * 2 / (pi/4) = 4/pi.
    CHECK(m.bulk.p == Approx(1.0));
    CHECK(m.particles.stress_pressure[0] == Approx(4 / M_PI));
  }
  SECTION("velocity fallback divides by |d eps11/dt|") {
    micro::Options o;
    o.movements = micro::MovementSource::kVelocity;
    s.velocity_gradient = mat(-0.01, 0, 0, 0.005);
    for (std::size_t p = 0; p < s.assembly.size(); ++p)
      s.assembly.velocity[p] = s.velocity_gradient * s.assembly.position[p];
    const auto m = extract_micro(s, topo, "frame 4", o);
    REQUIRE(m.has_movements);
    CHECK(m.voids.dilation[0] == Approx(-0.5));
    CHECK(m.voids.compression[0] == Approx(-1.5));
    s.velocity_gradient.setZero();
    CHECK_THROWS_WITH(extract_micro(s, topo, "frame 5", o), Catch::Contains("zero loading rate"));
  }
  SECTION("NaN force") {
    s.contacts[5].fn = std::nan("");
    fixtures::affine_movements(s, Mat2::Zero());
    CHECK_THROWS_WITH(extract_micro(s, topo, "frame 6"),
                      Catch::StartsWith("frame 6:") && Catch::Contains("non-finite force"));
  }
  SECTION("empty contact list") {
    Snapshot e = s;
    e.contacts.clear();
    const auto te = topology::build_topology(e, "e");
    CHECK_THROWS_WITH(extract_micro(e, te, "frame 7"), Catch::Contains("empty contact list"));
  }
  SECTION("topology of another snapshot") {
    Snapshot o = fixtures::snapshot(fixtures::square(4, 5), {});
    o.contacts = fixtures::find_contacts(o.assembly);
    CHECK_THROWS_AS(extract_micro(o, topo, "frame 8"), micro::MicroError);
  }
}

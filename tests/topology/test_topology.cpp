// Topology on hand-made configurations with known answers (study.md section 3).
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "fixtures.hpp"
#include "topology/topology.hpp"

using namespace gran;
using topology::build_topology;
using topology::Topology;

namespace {

void add(Assembly& a, Vec2 x, double r) { fixtures::add_particle(a, x, r); }

int count_nonzero_shifts(const Topology& t) {
  int k = 0;
  for (const Image& s : t.link_shift) k += (s[0] != 0 || s[1] != 0);
  return k;
}

}  // namespace

TEST_CASE("triangular packing: every void valence 3, e_v = (sqrt3 - pi/2)/(pi/2)", "[topology]") {
  const Assembly a = fixtures::triangular(6, 4);
  const auto cs = fixtures::find_contacts(a);
  REQUIRE(cs.size() == 72);  // 3 links per particle
  const Topology t = build_topology(a, cs, "triangular");
  CHECK(t.inv.n_nodes == 24);
  CHECK(t.inv.n_links == 72);
  CHECK(t.inv.n_faces == 48);
  CHECK(t.inv.n_wrapping == 0);
  CHECK(t.inv.euler == 0);
  CHECK(t.inv.valence_sum == 144);
  CHECK(t.inv.void_area_sum == Approx(a.cell.area()).epsilon(1e-12));
  const double ev = (std::sqrt(3.0) - M_PI / 2) / (M_PI / 2);
  for (int f = 0; f < t.n_faces(); ++f) {
    CHECK(t.valence[f] == 3);
    CHECK(t.flag[f] == topology::kVoid);
    CHECK(t.area[f] == Approx(std::sqrt(3.0) / 4).epsilon(1e-12));
    CHECK(t.void_ratio[f] == Approx(ev).epsilon(1e-12));
  }
  for (const auto& j : t.journal) CHECK((j[0] == 3 && j[1] == 3));
  // Rotation system is counter-clockwise: angles increase around every node.
  for (std::size_t p = 0; p < a.size(); ++p) {
    REQUIRE(t.degree[p] == 6);
    double prev = -1;
    for (int r = t.rotation_start[p]; r < t.rotation_start[p + 1]; ++r) {
      const int h = t.rotation[r];
      const Vec2 l = a.position[t.target(h)] + a.cell.image_offset(t.shift(h)) - a.position[p];
      double ang = std::atan2(l.y(), l.x());
      if (ang < 0) ang += 2 * M_PI;
      CHECK(ang > prev);
      prev = ang;
    }
  }
}

TEST_CASE("square lattice: valence 4, e_v = (1 - pi/4)/(pi/4)", "[topology]") {
  const Assembly a = fixtures::square(4, 5);
  const Topology t = build_topology(a, fixtures::find_contacts(a), "square");
  CHECK(t.inv.n_links == 40);
  CHECK(t.inv.n_voids == 20);
  CHECK(t.inv.euler == 0);
  for (int f = 0; f < t.n_faces(); ++f) {
    CHECK(t.valence[f] == 4);
    CHECK(t.area[f] == Approx(1.0).epsilon(1e-12));
    CHECK(t.void_ratio[f] == Approx((1 - M_PI / 4) / (M_PI / 4)).epsilon(1e-12));
  }
  for (const auto& j : t.journal) CHECK((j[0] == 4 && j[1] == 4));
}

TEST_CASE("voids crossing the periodic boundary are unwrapped along the walk", "[topology]") {
  const Assembly a = fixtures::triangular(6, 4, 0.5, Vec2(-0.3, -0.2));
  const Topology t = build_topology(a, fixtures::find_contacts(a), "shifted triangular");
  CHECK(count_nonzero_shifts(t) > 0);
  CHECK(t.inv.n_voids == 48);
  CHECK(t.inv.n_wrapping == 0);
  int crossing = 0;
  for (int f = 0; f < t.n_faces(); ++f) {
    CHECK(t.area[f] == Approx(std::sqrt(3.0) / 4).epsilon(1e-12));
    bool any = false;
    for (int r = t.face_start[f]; r < t.face_start[f + 1]; ++r) {
      const Image s = t.shift(t.boundary[r]);
      any = any || s[0] != 0 || s[1] != 0;
    }
    crossing += any;
  }
  CHECK(crossing > 0);
}

TEST_CASE("rattlers are removed iteratively and count as void", "[topology]") {
  Assembly a = fixtures::square(4, 4);
  // In the void with corners (0,0),(1,0),(1,1),(0,1): P touches the corner (0,0) and Q, Q touches
  // only P. Q (1 contact) goes first, then P (left with 1 contact).
  const Vec2 diag = Vec2(1, 1).normalized();
  add(a, 0.6 * diag, 0.1);          // P, id 16
  add(a, 0.75 * diag, 0.05);        // Q, id 17
  const auto cs = fixtures::find_contacts(a);
  REQUIRE(cs.size() == 32 + 2);
  const Topology t = build_topology(a, cs, "rattlers");
  CHECK(t.rattler[16] == 1);
  CHECK(t.rattler[17] == 1);
  CHECK(t.inv.n_nodes == 16);
  CHECK(t.inv.n_links == 32);
  CHECK(t.inv.n_voids == 16);
  for (int f = 0; f < t.n_faces(); ++f)
    CHECK(t.void_ratio[f] == Approx((1 - M_PI / 4) / (M_PI / 4)).epsilon(1e-12));
  // find_rattlers alone: a triangle is kept, a pendant chain is peeled away.
  std::vector<Contact> g(5);
  g[0].i = 0, g[0].j = 1;
  g[1].i = 1, g[1].j = 2;
  g[2].i = 0, g[2].j = 2;
  g[3].i = 2, g[3].j = 3;
  g[4].i = 3, g[4].j = 4;
  const auto r = topology::find_rattlers(6, g);
  CHECK(r == std::vector<char>{0, 0, 0, 1, 1, 1});
}

TEST_CASE("chain of degree-2 particles across a void splits it", "[topology]") {
  Assembly a = fixtures::square(4, 4);
  // Two disks of radius rc on the diagonal of the void (0,0)-(1,1), touching both corners and
  // each other: 0.5 + 2 rc + 2 rc + 0.5 = sqrt 2 -> rc = (sqrt2 - 1)/4.
  const double rc = (std::sqrt(2.0) - 1) / 4;
  const Vec2 diag = Vec2(1, 1).normalized();
  add(a, (0.5 + rc) * diag, rc);
  add(a, (0.5 + 3 * rc) * diag, rc);
  const Topology t = build_topology(a, fixtures::find_contacts(a), "chain");
  CHECK(t.degree[16] == 2);
  CHECK(t.degree[17] == 2);
  CHECK(t.inv.n_nodes == 18);
  CHECK(t.inv.n_links == 35);
  CHECK(t.inv.n_faces == 17);
  CHECK(t.inv.euler == 0);
  std::multiset<int> m(t.valence.begin(), t.valence.end());
  CHECK(m.count(4) == 15);
  CHECK(m.count(5) == 2);  // two sides + three chain links
  CHECK(t.inv.void_area_sum == Approx(16.0).epsilon(1e-12));
  for (int f = 0; f < t.n_faces(); ++f)
    if (t.valence[f] == 5) CHECK(t.area[f] == Approx(0.5).epsilon(1e-12));
  // Journal: chain links separate the two 5-voids, the split square's sides a 4- and a 5-void.
  int j55 = 0, j45 = 0, j44 = 0;
  for (const auto& j : t.journal) {
    j55 += j[0] == 5 && j[1] == 5;
    j45 += j[0] == 4 && j[1] == 5;
    j44 += j[0] == 4 && j[1] == 4;
  }
  CHECK(j55 == 3);
  CHECK(j45 == 4);
  CHECK(j44 == 28);
}

TEST_CASE("bridge: a ring hung on a chain gives a face walking the chain twice", "[topology]") {
  Assembly a = fixtures::square(4, 4);
  const Vec2 d = Vec2(1, 1).normalized();
  const double rs = 0.05;
  auto rot = [](Vec2 v, double ang) {
    return Vec2(std::cos(ang) * v.x() - std::sin(ang) * v.y(), std::sin(ang) * v.x() + std::cos(ang) * v.y());
  };
  const Vec2 B = (0.5 + rs) * d, A = (0.5 + 3 * rs) * d;
  add(a, B, rs);                                  // 16: chain (corner 0 - B - A)
  add(a, A, rs);                                  // 17: ring vertex on the chain
  add(a, A + 2 * rs * rot(d, M_PI / 6), rs);      // 18
  add(a, A + 2 * rs * rot(d, -M_PI / 6), rs);     // 19
  const Topology t = build_topology(a, fixtures::find_contacts(a, 1e-9), "bridge");
  CHECK(t.inv.n_nodes == 20);
  CHECK(t.inv.n_links == 37);
  CHECK(t.inv.n_faces == 17);
  CHECK(t.inv.euler == 0);
  std::multiset<int> m(t.valence.begin(), t.valence.end());
  CHECK(m.count(4) == 15);
  CHECK(m.count(3) == 1);
  CHECK(m.count(11) == 1);  // 4 square sides + chain out and back (4) + ring outside (3)
  CHECK(t.inv.void_area_sum == Approx(16.0).epsilon(1e-12));
  int bridge_links = 0;
  for (std::size_t k = 0; k < t.link_face.size(); ++k)
    if (t.link_face[k][0] == t.link_face[k][1]) {
      ++bridge_links;
      CHECK((t.journal[k][0] == 11 && t.journal[k][1] == 11));
    }
  CHECK(bridge_links == 2);
}

TEST_CASE("a loose graph whose faces wrap the torus: flagged, excluded, counted", "[topology]") {
  // One horizontal row of 6 touching disks in a tall cell: a cycle around the torus.
  Assembly a;
  a.cell.H << 6, 0, 0, 10;
  for (int x = 0; x < 6; ++x) add(a, Vec2(x + 0.5, 5), 0.5);
  const Topology t = build_topology(a, fixtures::find_contacts(a), "row");
  CHECK(t.inv.n_nodes == 6);
  CHECK(t.inv.n_links == 6);
  CHECK(t.inv.n_faces == 2);
  CHECK(t.inv.n_wrapping == 2);
  CHECK(t.inv.n_voids == 0);
  CHECK(t.inv.euler == 2);  // reported, not enforced: not a cellular embedding
  CHECK(t.inv.wrapping_area == Approx(60.0));
  for (int f = 0; f < 2; ++f) {
    CHECK((t.flag[f] & topology::kWinding) != 0);
    CHECK(std::abs(t.winding[f][0]) == 1);
    CHECK(t.winding[f][1] == 0);
  }
  for (const auto& j : t.journal) CHECK((j[0] == 0 && j[1] == 0));
}

TEST_CASE("an isolated cluster: inner void kept, outer face flagged", "[topology]") {
  Assembly a;
  a.cell.H << 10, 0, 0, 10;
  add(a, Vec2(5, 5), 0.5);
  add(a, Vec2(6, 5), 0.5);
  add(a, Vec2(5.5, 5 + std::sqrt(3.0) / 2), 0.5);
  const Topology t = build_topology(a, fixtures::find_contacts(a), "cluster");
  CHECK(t.inv.n_faces == 2);
  CHECK(t.inv.n_voids == 1);
  CHECK(t.inv.n_wrapping == 1);
  int outer = t.flag[0] ? 0 : 1;
  CHECK(t.flag[outer] == topology::kOuter);
  CHECK(t.area[outer] == Approx(-std::sqrt(3.0) / 4));
  CHECK(t.inv.n_outer == 1);
  CHECK_FALSE(t.inv.tiled);  // nothing percolates: the rest of the torus is no traced face
  CHECK(t.inv.wrapping_area == Approx(100));
}

TEST_CASE("a finite cluster inside a void of a percolating network", "[topology]") {
  // Three touching disks r = 0.05 at the centre of the square void (0,0)-(1,1): not rattlers
  // (2 contacts each) but not connected to the lattice. Euler: 19 - 35 + 18 = 2 = 2 n_outer;
  // areas: 16 voids of 1 + the cluster's triangle - the triangle (outer face) = 16.
  Assembly a = fixtures::square(4, 4);
  const double s = 0.1, h = s * std::sqrt(3.0) / 2;
  add(a, Vec2(0.5 - s / 2, 0.5 - h / 3), 0.05);
  add(a, Vec2(0.5 + s / 2, 0.5 - h / 3), 0.05);
  add(a, Vec2(0.5, 0.5 + 2 * h / 3), 0.05);
  const Topology t = build_topology(a, fixtures::find_contacts(a), "cluster in void");
  CHECK(t.inv.n_nodes == 19);
  CHECK(t.inv.components == 2);
  CHECK(t.inv.n_outer == 1);
  CHECK(t.inv.n_winding == 0);
  CHECK(t.inv.tiled);
  CHECK(t.inv.euler == 2);
  CHECK(t.inv.n_voids == 17);
  CHECK(t.inv.void_area_sum == Approx(16 + s * h / 2).epsilon(1e-12));
  CHECK(t.inv.outer_area_sum == Approx(-s * h / 2).epsilon(1e-12));
  CHECK(t.inv.wrapping_area == Approx(0).margin(1e-12));
  // The enclosing void keeps valence 4; its e_v counts the cluster as void space.
  int v4 = 0;
  for (int f = 0; f < t.n_faces(); ++f) v4 += t.flag[f] == topology::kVoid && t.valence[f] == 4;
  CHECK(v4 == 16);
}

TEST_CASE("bad input and invariant violations name the snapshot", "[topology]") {
  const Assembly a = fixtures::square(4, 4);
  auto cs = fixtures::find_contacts(a);
  SECTION("contact naming a missing particle") {
    cs[3].j = 99;
    CHECK_THROWS_WITH(build_topology(a, cs, "frame 7"),
                      Catch::StartsWith("frame 7:") && Catch::Contains("names particles"));
  }
  SECTION("wrong image shift") {
    cs[0].shift = {2, 0};
    CHECK_THROWS_WITH(build_topology(a, cs, "frame 8"), Catch::StartsWith("frame 8:"));
  }
  SECTION("corrupted faces fail the area check") {
    Topology t = build_topology(a, cs, "ok");
    t.area[0] += 0.5;
    CHECK_THROWS_WITH(topology::check_invariants(a, t, "frame 9"),
                      Catch::StartsWith("frame 9:") && Catch::Contains("void areas"));
  }
  SECTION("crossing links (not a plane embedding) are caught") {
    // Both diagonals of one square: the faces traced from this rotation system no longer tile.
    Contact d1, d2;
    d1.i = 0, d1.j = 5;
    d2.i = 1, d2.j = 4;
    cs.push_back(d1);
    cs.push_back(d2);
    CHECK_THROWS_AS(build_topology(a, cs, "frame 10"), topology::TopologyError);
  }
  SECTION("no contacts: every particle is a rattler, empty graph") {
    const Topology t = build_topology(a, {}, "empty");
    CHECK(t.inv.n_nodes == 0);
    CHECK(t.inv.n_faces == 0);
  }
}

TEST_CASE("rotation order is exact for nearly collinear links", "[topology]") {
  // b is counter-clockwise of a by ~4e-17 rad: atan2 rounds both to the same angle.
  const Vec2 a(1.0, 3.0), b(1.0, std::nextafter(3.0, 10.0));
  CHECK(std::atan2(a.y(), a.x()) == std::atan2(b.y(), b.x()));
  CHECK(topology::angle_less(a, b));
  CHECK_FALSE(topology::angle_less(b, a));
  // Half-planes: (1,0) < (0,1) < (-1,0) < (-1,-tiny) < (0,-1) < (1,-tiny).
  const std::vector<Vec2> order = {{1, 0}, {0, 1}, {-1, 0}, {-1, -1e-300}, {0, -1}, {1, -1e-300}};
  for (std::size_t i = 0; i < order.size(); ++i)
    for (std::size_t j = 0; j < order.size(); ++j)
      CHECK(topology::angle_less(order[i], order[j]) == (i < j));
}

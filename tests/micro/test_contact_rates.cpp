// Known answers for the four contact movement rates extract_micro writes (slip, rolling,
// rigid-rotation and normal rate; Kuhn & Bagi 2004, QUANTITIES.md). Each case is a triangular
// packing (d = 1, contact directions 0, 60 and 120 degrees) under a motion whose rates follow
// by hand: affine (interior and boundary-crossing contacts), affine plus a superimposed rigid
// spin, gear-like rolling of one pair, one particle sliding past its neighbours.
#include <catch2/catch.hpp>

#include <cmath>

#include "../topology/fixtures.hpp"
#include "micro/micro.hpp"
#include "topology/topology.hpp"

using namespace gran;
using micro::extract_micro;

namespace {

Mat2 mat(double a, double b, double c, double d) {
  Mat2 m;
  m << a, b, c, d;
  return m;
}

// Orientation class of a link: 0, 1, 2 for theta = 0, 60, 120 degrees (theta in [0, pi)).
int direction(double theta) {
  const int k = static_cast<int>(std::lround(theta / (M_PI / 3)));
  REQUIRE(std::abs(theta - k * M_PI / 3) < 1e-9);
  return k % 3;
}

bool crosses_boundary(const Snapshot& s, int contact) {
  const Image& sh = s.contacts[contact].shift;
  return sh[0] != 0 || sh[1] != 0;
}

// 6 x 4 triangular packing; radius r, spacing 1 (r > 0.5 gives overlap 2r - 1, contact radius
// a = 1/2 for every contact), shifted so that contacts cross the periodic boundary.
Snapshot lattice(double r, Vec2 offset) {
  Assembly a = fixtures::triangular(6, 4, 0.5, offset);
  for (double& ri : a.radius) ri = r;
  Snapshot s = fixtures::snapshot(a, fixtures::find_contacts(a));
  fixtures::affine_movements(s, Mat2::Zero());
  return s;
}

}  // namespace

// Affine field u = L x, C = L H, no spins: every contact has dv = L l (its image term C s
// included), so with |l| = d_mean = 1 and n = (c, s), t = (-s, c):
//   normal rate = n.L.n = L11 c^2 + (L12 + L21) c s + L22 s^2
//   slip rate = rigid-rotation rate = t.L.n = (L22 - L11) c s + L21 c^2 - L12 s^2
//   rolling rate = 1/2 (a_i - a_j) w_rig = 0 (equal radii).
// For L = [[-1, 0.3], [-0.2, 0.6]] (c s = 0, +-sqrt(3)/4, c^2 = 1, 1/4, s^2 = 0, 3/4):
//   theta =   0: n.L.n = -1,          t.L.n = -0.2
//   theta =  60: n.L.n = 0.2433013,   t.L.n = 0.4178203
//   theta = 120: n.L.n = 0.1566987,   t.L.n = -0.9678203
constexpr double kNormal[3] = {-1.0, 0.2433013, 0.1566987};
constexpr double kTangent[3] = {-0.2, 0.4178203, -0.9678203};

TEST_CASE("contact rates of an affine field, interior and boundary-crossing contacts", "[micro]") {
  Snapshot s = lattice(0.5, Vec2(-0.3, -0.2));
  fixtures::affine_movements(s, mat(-1.0, 0.3, -0.2, 0.6));
  const auto topo = topology::build_topology(s, "affine");
  const micro::Micro m = extract_micro(s, topo, "affine");
  const auto& C = m.contacts;
  REQUIRE(C.contact.size() == 72);
  REQUIRE(m.bulk.d_mean == Approx(1.0));
  int crossing = 0;
  for (std::size_t k = 0; k < C.contact.size(); ++k) {
    const int d = direction(C.orientation[k]);
    crossing += crosses_boundary(s, C.contact[k]);
    INFO("contact " << C.contact[k] << " theta " << C.orientation[k]);
    CHECK(C.normal_rate[k] == Approx(kNormal[d]).margin(1e-7));
    CHECK(C.slip_rate[k] == Approx(kTangent[d]).margin(1e-7));
    CHECK(C.rigid_rotation_rate[k] == Approx(kTangent[d]).margin(1e-7));
    CHECK(C.rolling_rate[k] == Approx(0).margin(1e-12));
  }
  // Shifted by (-0.3, -0.2), row 0 wraps to the top: its 12 links to row 1 cross the bottom
  // edge; the even-row disks at x = -0.3 wrap to 5.7 and link through the side edge by the 4
  // row links and 3 more diagonals: 19 of the 72 contacts carry the image term C s.
  CHECK(crossing == 19);
}

TEST_CASE("contact rates of an affine field with a superimposed rigid spin", "[micro]") {
  // u = (L + W J) x, C = (L + W J) H, every w = W: dv = (L + W J) l, so with t.J.n = 1 and
  // n.J.n = 0 the rigid rotation gains W, the normal rate is unchanged, and the slip
  // t.(L + W J).n - (a_i + a_j) W = t.L.n + W - W (a_i + a_j = |l| = 1) is unchanged too.
  const double W = 0.8;
  const Mat2 L = mat(-1.0, 0.3, -0.2, 0.6), J = mat(0, -1, 1, 0);
  Snapshot s = lattice(0.5, Vec2(-0.3, -0.2));
  fixtures::affine_movements(s, L + W * J);
  s.rotation_rate.assign(s.assembly.size(), W);
  const auto topo = topology::build_topology(s, "spin");
  const micro::Micro m = extract_micro(s, topo, "spin");
  const auto& C = m.contacts;
  REQUIRE(C.contact.size() == 72);
  for (std::size_t k = 0; k < C.contact.size(); ++k) {
    const int d = direction(C.orientation[k]);
    INFO("contact " << C.contact[k] << " theta " << C.orientation[k]);
    CHECK(C.normal_rate[k] == Approx(kNormal[d]).margin(1e-7));
    CHECK(C.slip_rate[k] == Approx(kTangent[d]).margin(1e-7));
    CHECK(C.rigid_rotation_rate[k] == Approx(kTangent[d] + W).margin(1e-7));
    CHECK(C.rolling_rate[k] == Approx(0).margin(1e-12));
  }
  CHECK(m.identities.spin_slip < 1e-12);
  CHECK(m.identities.spin_rolling < 1e-12);
}

TEST_CASE("contact rates of one pair rolling like gears, the rest at rest", "[micro]") {
  // r = 0.52 at spacing 1: overlap 0.04, contact radius a = 0.52 - 0.02 = 0.5 (not r), and
  // d_mean = 1.04. Particles 0 at (0, 0) and 1 at (1, 0) (contact (0, 1), n = (1, 0)) spin with
  // w_0 = 2, w_1 = -2; centres fixed. Both contact points move by a w_0 t = t: no slip,
  // rolling u_r = 1/2 (-a w_0 + a w_1) = -1. Against a resting neighbour k, particle 0 (always
  // first of its pairs) gives slip -a w_0 = -1 and rolling -1/2 a w_0 = -1/2; particle 1
  // (first of all its pairs but (0, 1)) slip -a w_1 = +1 and rolling -1/2 a w_1 = +1/2.
  // No centre moves: normal and rigid-rotation rates are 0 everywhere. Rates / d_mean.
  Snapshot s = lattice(0.52, Vec2::Zero());
  s.rotation_rate[0] = 2;
  s.rotation_rate[1] = -2;
  const auto topo = topology::build_topology(s, "rolling");
  const micro::Micro m = extract_micro(s, topo, "rolling");
  const auto& C = m.contacts;
  REQUIRE(C.contact.size() == 72);
  REQUIRE(m.bulk.d_mean == Approx(1.04));
  const double dm = 1.04;
  int seen_pair = 0, seen_0 = 0, seen_1 = 0;
  for (std::size_t k = 0; k < C.contact.size(); ++k) {
    const int i = C.pair[k][0], j = C.pair[k][1];
    double slip = 0, rolling = 0;
    if (i == 0 && j == 1) {
      rolling = -1, ++seen_pair;
    } else if (i == 0) {
      slip = -1, rolling = -0.5, ++seen_0;
    } else if (i == 1) {
      slip = 1, rolling = 0.5, ++seen_1;
    }
    INFO("pair (" << i << ", " << j << ")");
    CHECK(C.slip_rate[k] == Approx(slip / dm).margin(1e-12));
    CHECK(C.rolling_rate[k] == Approx(rolling / dm).margin(1e-12));
    CHECK(C.normal_rate[k] == Approx(0).margin(1e-12));
    CHECK(C.rigid_rotation_rate[k] == Approx(0).margin(1e-12));
  }
  CHECK(seen_pair == 1);
  CHECK(seen_0 == 5);
  CHECK(seen_1 == 5);
}

TEST_CASE("contact rates of one particle sliding past its neighbours", "[micro]") {
  // Particle 1 at (1, 0) moves by u = (0, v), v = 0.3, tangentially to its contact with 0
  // (n = (1, 0), t = (0, 1)); all else at rest, no spins. For a neighbour k of 1 in the
  // direction phi (from 1 to k), either pair order gives normal rate -v sin(phi), slip
  // -v cos(phi) and rigid rotation -v cos(phi) / |l|; rolling 1/2 (a_i - a_j) w_rig = 0.
  // Neighbours (6 x 4 lattice, rows of 6, odd rows shifted by 1/2): 2 (0 deg), 7 (60),
  // 6 (120), 0 (180: the sliding pair, slip +v), 18 (240, through the bottom), 19 (300).
  // r = 0.52: d_mean = 1.04 divides the translational rates; |l| = 1.
  const double v = 0.3, s3 = std::sqrt(3.0) / 2;
  Snapshot s = lattice(0.52, Vec2::Zero());
  s.displacement_rate[1] = Vec2(0, v);
  const auto topo = topology::build_topology(s, "sliding");
  const micro::Micro m = extract_micro(s, topo, "sliding");
  const auto& C = m.contacts;
  REQUIRE(C.contact.size() == 72);
  const double dm = 1.04;
  struct Expect { int other; double normal, slip; };
  const Expect table[] = {{2, 0, -v},           {7, -v * s3, -v / 2}, {6, -v * s3, v / 2},
                          {0, 0, v},            {18, v * s3, v / 2},  {19, v * s3, -v / 2}};
  int matched = 0;
  for (std::size_t k = 0; k < C.contact.size(); ++k) {
    const int i = C.pair[k][0], j = C.pair[k][1];
    double normal = 0, slip = 0;
    if (i == 1 || j == 1)
      for (const Expect& e : table)
        if (e.other == (i == 1 ? j : i)) normal = e.normal, slip = e.slip, ++matched;
    INFO("pair (" << i << ", " << j << ")");
    CHECK(C.normal_rate[k] == Approx(normal / dm).margin(1e-12));
    CHECK(C.slip_rate[k] == Approx(slip / dm).margin(1e-12));
    CHECK(C.rigid_rotation_rate[k] == Approx(slip).margin(1e-12));
    CHECK(C.rolling_rate[k] == Approx(0).margin(1e-12));
  }
  CHECK(matched == 6);
}

#include <catch2/catch.hpp>

#include "geometry/bulk.hpp"

using namespace gran;

// Three disks in a 4 x 2 cell; contact (0,1) crosses the left/right boundary, contact (0,2) has
// l = (0.6, 0.8). Hand computation (A = 8):
//  c01: l = (-1.1, 0), n = (-1, 0), t = (0, -1), fn = 2, ft = 0.5 -> f = (-2, -0.5),
//       l (x) f = [[2.2, 0.55], [0, 0]]
//  c02: n = (0.6, 0.8), t = (-0.8, 0.6), fn = 1, ft = -0.25 -> f = (0.8, 0.65),
//       l (x) f = [[0.48, 0.39], [0.64, 0.52]]
//  sigma = [[2.68, 0.94], [0.64, 0.52]] / 8 ; fabric = ([[1,0],[0,0]] + [[.36,.48],[.48,.64]]) / 2
TEST_CASE("bulk stress, coordination and fabric of a hand-made configuration") {
  Assembly a;
  a.cell.H << 4, 0, 0, 2;
  a.position = {Vec2(0.5, 1.0), Vec2(3.4, 1.0), Vec2(1.1, 1.8)};
  a.radius = {0.6, 0.6, 0.5};
  std::vector<Contact> cs(2);
  cs[0].i = 0; cs[0].j = 1; cs[0].shift = {-1, 0}; cs[0].fn = 2; cs[0].ft = 0.5;
  cs[1].i = 0; cs[1].j = 2; cs[1].shift = {0, 0}; cs[1].fn = 1; cs[1].ft = -0.25;

  const Mat2 s = geometry::bulk_stress(a, cs);
  CHECK(s(0, 0) == Approx(2.68 / 8));
  CHECK(s(0, 1) == Approx(0.94 / 8));
  CHECK(s(1, 0) == Approx(0.64 / 8));
  CHECK(s(1, 1) == Approx(0.52 / 8));
  CHECK(geometry::mean_stress(s) == Approx(0.5 * (2.68 + 0.52) / 8));
  CHECK(geometry::coordination(3, cs) == Approx(4.0 / 3.0));
  const Mat2 f = geometry::satake_fabric(a, cs);
  CHECK(f(0, 0) == Approx(0.68));
  CHECK(f(0, 1) == Approx(0.24));
  CHECK(f(1, 1) == Approx(0.32));
  CHECK(f.trace() == Approx(1.0));
  // no contacts: zero fabric, zero stress, not NaN
  CHECK(geometry::satake_fabric(a, {}).norm() == 0.0);
  CHECK(geometry::bulk_stress(a, {}).norm() == 0.0);
}

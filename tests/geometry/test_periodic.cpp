#include <catch2/catch.hpp>

#include "geometry/periodic.hpp"

using namespace gran;
using geometry::min_image;

static Cell rect(double a, double b) {
  Cell c;
  c.H << a, 0, 0, b;
  return c;
}

TEST_CASE("min image across each boundary and a corner (4 x 2 cell)") {
  const Cell c = rect(4, 2);
  Image k;
  // right/left boundary: b near x=4, a near x=0 -> branch points left, j seen at image -1
  Vec2 l = min_image(c, Vec2(0.3, 1.0), Vec2(3.9, 1.0), &k);
  CHECK(l[0] == Approx(-0.4));
  CHECK(l[1] == Approx(0.0).margin(1e-15));
  CHECK(k == Image{-1, 0});
  l = min_image(c, Vec2(3.9, 1.0), Vec2(0.3, 1.0), &k);
  CHECK(l[0] == Approx(0.4));
  CHECK(k == Image{1, 0});
  // top/bottom boundary
  l = min_image(c, Vec2(1.0, 1.9), Vec2(1.2, 0.1), &k);
  CHECK(l[0] == Approx(0.2));
  CHECK(l[1] == Approx(0.2));
  CHECK(k == Image{0, 1});
  l = min_image(c, Vec2(1.2, 0.1), Vec2(1.0, 1.9), &k);
  CHECK(l[1] == Approx(-0.2));
  CHECK(k == Image{0, -1});
  // corner: both shifts at once
  l = min_image(c, Vec2(3.95, 1.95), Vec2(0.05, 0.1), &k);
  CHECK(l[0] == Approx(0.1));
  CHECK(l[1] == Approx(0.15));
  CHECK(k == Image{1, 1});
  // interior pair: no shift
  l = min_image(c, Vec2(1, 1), Vec2(1.5, 0.8), &k);
  CHECK(k == Image{0, 0});
  CHECK(l[0] == Approx(0.5));
}

TEST_CASE("min image in a stretched and in a sheared cell") {
  const Cell c = rect(10, 2);  // strongly stretched: reduced distances differ from real ones
  Image k;
  Vec2 l = min_image(c, Vec2(0.5, 0.5), Vec2(9.8, 1.9), &k);
  CHECK(l[0] == Approx(-0.7));
  CHECK(l[1] == Approx(-0.6));
  CHECK(k == Image{-1, -1});
  // b is 4.5 to the right: nearer directly than through the boundary (5.5)
  l = min_image(c, Vec2(1.0, 1.0), Vec2(5.5, 1.0), &k);
  CHECK(l[0] == Approx(4.5));
  CHECK(k == Image{0, 0});

  Cell s;
  s.H << 4, 1, 0, 2;  // sheared: second cell vector (1, 2)
  const Vec2 a(0.2, 0.2);
  const Vec2 b = a + s.H * Vec2(1, -1) + Vec2(0.3, 0.1);  // an image of a point next to a
  l = min_image(s, a, b, &k);
  CHECK(l[0] == Approx(0.3));
  CHECK(l[1] == Approx(0.1));
  CHECK(k == Image{-1, 1});
  CHECK(geometry::face_widths(s)[0] == Approx(8.0 / std::sqrt(5.0)));  // A / |(1,2)|
  CHECK(geometry::half_width(s) == Approx(1.0));                        // height 2 / 2
}

TEST_CASE("wrap keeps the unwrapped position and counts images") {
  const Cell c = rect(4, 2);
  Vec2 x(-0.5, 2.5);
  Image img{0, 0};
  const Vec2 before = geometry::unwrapped(c, x, img);
  geometry::wrap(c, x, img);
  CHECK(x[0] == Approx(3.5));
  CHECK(x[1] == Approx(0.5));
  CHECK(img == Image{-1, 1});
  const Vec2 after = geometry::unwrapped(c, x, img);
  CHECK(after[0] == Approx(before[0]));
  CHECK(after[1] == Approx(before[1]));
  // a point a hair below zero must land in [0,1), never on 1.0
  Vec2 s(-1e-18, 0.25);
  Image k{0, 0};
  geometry::wrap_reduced(s, k);
  CHECK(s[0] >= 0.0);
  CHECK(s[0] < 1.0);
}

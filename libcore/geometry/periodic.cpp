#include "geometry/periodic.hpp"

#include <algorithm>
#include <cmath>

namespace gran::geometry {

Vec2 min_image_reduced(const Cell& cell, const Vec2& ds, Image* shift) {
  const double k0 = -std::nearbyint(ds[0]);
  const double k1 = -std::nearbyint(ds[1]);
  if (shift) *shift = Image{static_cast<int>(k0), static_cast<int>(k1)};
  return cell.H * Vec2(ds[0] + k0, ds[1] + k1);
}

Vec2 min_image(const Cell& cell, const Vec2& a, const Vec2& b, Image* shift) {
  return min_image_reduced(cell, cell.H.inverse() * (b - a), shift);
}

void wrap_reduced(Vec2& s, Image& image) {
  for (int k = 0; k < 2; ++k) {
    const double f = std::floor(s[k]);
    if (f != 0.0) {
      s[k] -= f;
      image[k] += static_cast<int>(f);
    }
    if (s[k] >= 1.0) {  // s = -tiny gives s - floor(s) == 1.0 in floating point
      s[k] -= 1.0;
      image[k] += 1;
    }
  }
}

void wrap(const Cell& cell, Vec2& x, Image& image) {
  Vec2 s = cell.H.inverse() * x;
  wrap_reduced(s, image);
  x = cell.H * s;
}

Vec2 face_widths(const Cell& cell) {
  const double a = cell.area();
  return Vec2(a / cell.H.col(1).norm(), a / cell.H.col(0).norm());
}

double half_width(const Cell& cell) { return 0.5 * face_widths(cell).minCoeff(); }

}  // namespace gran::geometry

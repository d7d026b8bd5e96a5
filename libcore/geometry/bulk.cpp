#include "geometry/bulk.hpp"

namespace gran::geometry {

Vec2 branch(const Assembly& a, const Contact& c) {
  return a.position[c.j] + a.cell.image_offset(c.shift) - a.position[c.i];
}

Vec2 contact_force(const Vec2& l, const Contact& c) {
  const Vec2 n = l / l.norm();
  const Vec2 t(-n[1], n[0]);
  return c.fn * n + c.ft * t;
}

Mat2 bulk_stress(const Assembly& a, const std::vector<Contact>& contacts) {
  Mat2 s = Mat2::Zero();
  for (const Contact& c : contacts) {
    const Vec2 l = branch(a, c);
    s += l * contact_force(l, c).transpose();  // l_a f_b (Love-Weber / Christoffersen 1981)
  }
  return s / a.cell.area();
}

double coordination(std::size_t n_particles, const std::vector<Contact>& contacts) {
  return n_particles ? 2.0 * static_cast<double>(contacts.size()) / static_cast<double>(n_particles)
                     : 0.0;
}

Mat2 satake_fabric(const Assembly& a, const std::vector<Contact>& contacts) {
  Mat2 f = Mat2::Zero();
  if (contacts.empty()) return f;
  for (const Contact& c : contacts) {
    const Vec2 n = branch(a, c).normalized();
    f += n * n.transpose();  // Satake 1982
  }
  return f / static_cast<double>(contacts.size());
}

}  // namespace gran::geometry

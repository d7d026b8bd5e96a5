// Hand-made configurations with known topology (shared by tests/topology and tests/micro).
#pragma once
#include <cmath>
#include <vector>

#include "geometry/periodic.hpp"
#include "model/model.hpp"

namespace fixtures {

using gran::Assembly;
using gran::Contact;
using gran::Image;
using gran::Mat2;
using gran::Snapshot;
using gran::Vec2;

inline void add_particle(Assembly& a, Vec2 x, double r) {
  a.radius.push_back(r);
  a.mass.push_back(M_PI * r * r);
  a.inertia.push_back(0.5 * M_PI * r * r * r * r);
  a.species.push_back(0);
  Image img{0, 0};
  gran::geometry::wrap(a.cell, x, img);
  a.position.push_back(x);
  a.image.push_back(img);
  a.velocity.push_back(Vec2::Zero());
  a.angular_velocity.push_back(0);
  a.rotation.push_back(0);
}

// All pairs closer than r_i + r_j + tol (minimum image), brute force; fn = 1 + small variation.
inline std::vector<Contact> find_contacts(const Assembly& a, double tol = 1e-6) {
  std::vector<Contact> cs;
  for (int i = 0; i < static_cast<int>(a.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(a.size()); ++j) {
      Contact c;
      const Vec2 l = gran::geometry::min_image(a.cell, a.position[i], a.position[j], &c.shift);
      if (l.norm() < a.radius[i] + a.radius[j] + tol) {
        c.i = i;
        c.j = j;
        c.overlap = a.radius[i] + a.radius[j] - l.norm();
        c.fn = 1.0 + 0.01 * ((i * 7 + j * 3) % 5);
        c.ft = 0.1 * (((i + 2 * j) % 3) - 1);
        cs.push_back(c);
      }
    }
  return cs;
}

// Triangular packing: nx columns, ny rows (ny even), spacing 2r, offset (ox, oy).
inline Assembly triangular(int nx, int ny, double r = 0.5, Vec2 offset = Vec2::Zero()) {
  Assembly a;
  const double d = 2 * r, h = d * std::sqrt(3.0) / 2;
  a.cell.H << nx * d, 0, 0, ny * h;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      add_particle(a, Vec2(d * (x + 0.5 * (y % 2)), h * y) + offset, r);
  return a;
}

// Square lattice nx x ny, spacing 2r.
inline Assembly square(int nx, int ny, double r = 0.5, Vec2 offset = Vec2::Zero()) {
  Assembly a;
  const double d = 2 * r;
  a.cell.H << nx * d, 0, 0, ny * d;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) add_particle(a, Vec2(d * x, d * y) + offset, r);
  return a;
}

inline Snapshot snapshot(const Assembly& a, const std::vector<Contact>& cs) {
  Snapshot s;
  s.assembly = a;
  s.contacts = cs;
  return s;
}

// Affine movements u = L x (per unit strain) with the matching cell rate C = L H.
inline void affine_movements(Snapshot& s, const Mat2& L) {
  const std::size_t n = s.assembly.size();
  s.movement_increment = 1e-4;
  s.displacement_rate.resize(n);
  s.rotation_rate.assign(n, 0.0);
  for (std::size_t p = 0; p < n; ++p) s.displacement_rate[p] = L * s.assembly.position[p];
  s.cell_rate = L * s.assembly.cell.H;
}

}  // namespace fixtures

#pragma once
#include <cmath>
#include <vector>

#include "model/model.hpp"

// Disks of density 1 (mass pi r^2, inertia m r^2 / 2) at rest in a cell H.
inline gran::Assembly make_assembly(const gran::Mat2& H, const std::vector<gran::Vec2>& x,
                                    const std::vector<double>& r) {
  gran::Assembly a;
  a.cell.H = H;
  a.position = x;
  a.radius = r;
  for (double ri : r) {
    a.mass.push_back(M_PI * ri * ri);
    a.inertia.push_back(0.5 * M_PI * ri * ri * ri * ri);
    a.species.push_back(0);
  }
  a.velocity.assign(x.size(), gran::Vec2::Zero());
  a.angular_velocity.assign(x.size(), 0.0);
  a.rotation.assign(x.size(), 0.0);
  a.image.assign(x.size(), gran::Image{0, 0});
  return a;
}

inline gran::Mat2 diag(double a, double b) {
  gran::Mat2 H;
  H << a, 0, 0, b;
  return H;
}

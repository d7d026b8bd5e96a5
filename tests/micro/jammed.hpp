// Synthetic jammed-like configurations for tests and benchmarks (until the DEM produces
// trajectories): bi-disperse disks (d = 1 and 1.5, counts 468:208 per 676 as in study.md
// section 1) placed at random in a square periodic cell at packing fraction phi, then relaxed
// with FIRE (Bitzek et al. 2006) on the harmonic overlap energy 1/2 k delta^2. The result is a
// mechanically (nearly) balanced, over-compressed packing with a realistic contact network and
// a few rattlers. Contacts: fn = k delta, ft = deterministic small values below mu fn.
#pragma once
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/bulk.hpp"
#include "geometry/periodic.hpp"
#include "model/model.hpp"

namespace fixtures {

struct Grid {
  int nx = 1, ny = 1;
  std::vector<int> head, next;
};

inline void build_grid(const gran::Assembly& a, double cut, Grid& g) {
  g.nx = std::max(1, static_cast<int>(a.cell.H(0, 0) / cut));
  g.ny = std::max(1, static_cast<int>(a.cell.H(1, 1) / cut));
  g.head.assign(g.nx * g.ny, -1);
  g.next.assign(a.size(), -1);
  for (int p = 0; p < static_cast<int>(a.size()); ++p) {
    const gran::Vec2 s = a.cell.to_reduced(a.position[p]);
    const int cx = std::min(g.nx - 1, std::max(0, static_cast<int>(s.x() * g.nx)));
    const int cy = std::min(g.ny - 1, std::max(0, static_cast<int>(s.y() * g.ny)));
    g.next[p] = g.head[cy * g.nx + cx];
    g.head[cy * g.nx + cx] = p;
  }
}

// Calls f(i, j, l, shift) for every overlapping pair i < j (minimum image).
template <class F>
void for_each_overlap(const gran::Assembly& a, const Grid& g, F&& f) {
  for (int cy = 0; cy < g.ny; ++cy)
    for (int cx = 0; cx < g.nx; ++cx)
      for (int p = g.head[cy * g.nx + cx]; p >= 0; p = g.next[p]) {
        int seen[9], ns = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int c = ((cy + dy + g.ny) % g.ny) * g.nx + (cx + dx + g.nx) % g.nx;
            if (std::find(seen, seen + ns, c) != seen + ns) continue;  // tiny grids
            seen[ns++] = c;
            for (int q = g.head[c]; q >= 0; q = g.next[q]) {
              if (q <= p) continue;
              gran::Image sh;
              const gran::Vec2 l = gran::geometry::min_image(a.cell, a.position[p], a.position[q], &sh);
              if (l.norm() < a.radius[p] + a.radius[q]) f(p, q, l, sh);
            }
          }
      }
}

inline gran::Snapshot jammed(int n, double phi, unsigned seed, int max_iter = 20000) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  gran::Assembly a;
  const int n_large = static_cast<int>(std::lround(n * 208.0 / 676.0));
  double solid = 0;
  for (int p = 0; p < n; ++p) {
    const double r = p < n_large ? 0.75 : 0.5;
    solid += M_PI * r * r;
    a.radius.push_back(r);
    a.mass.push_back(M_PI * r * r);
    a.inertia.push_back(0.5 * M_PI * r * r * r * r);
    a.species.push_back(p < n_large ? 1 : 0);
  }
  const double L = std::sqrt(solid / phi);
  a.cell.H << L, 0, 0, L;
  for (int p = 0; p < n; ++p) {
    a.position.push_back(gran::Vec2(U(rng) * L, U(rng) * L));
    a.image.push_back({0, 0});
  }
  a.velocity.assign(n, gran::Vec2::Zero());
  a.angular_velocity.assign(n, 0.0);
  a.rotation.assign(n, 0.0);

  // FIRE relaxation of E = 1/2 sum delta^2 (k = 1, unit masses).
  std::vector<gran::Vec2> v(n, gran::Vec2::Zero()), F(n);
  double dt = 0.05, alpha = 0.1;
  int since_neg = 0;
  Grid g;
  for (int it = 0; it < max_iter; ++it) {
    build_grid(a, 1.5, g);
    std::fill(F.begin(), F.end(), gran::Vec2::Zero());
    double fmax = 0;
    for_each_overlap(a, g, [&](int i, int j, const gran::Vec2& l, const gran::Image&) {
      const double len = l.norm();
      const gran::Vec2 f = (a.radius[i] + a.radius[j] - len) * l / len;
      F[i] -= f;
      F[j] += f;
    });
    double P = 0, vn = 0, fn = 0;
    for (int p = 0; p < n; ++p) {
      P += F[p].dot(v[p]);
      vn += v[p].squaredNorm();
      fn += F[p].squaredNorm();
      fmax = std::max(fmax, F[p].norm());
    }
    if (fmax < 1e-11) break;
    vn = std::sqrt(vn);
    fn = std::sqrt(fn);
    if (P > 0) {
      for (int p = 0; p < n; ++p) v[p] = (1 - alpha) * v[p] + alpha * vn * F[p] / fn;
      if (++since_neg > 5) {
        dt = std::min(dt * 1.1, 0.2);
        alpha *= 0.99;
      }
    } else {
      since_neg = 0;
      dt *= 0.5;
      alpha = 0.1;
      std::fill(v.begin(), v.end(), gran::Vec2::Zero());
    }
    for (int p = 0; p < n; ++p) {
      v[p] += dt * F[p];
      a.position[p] += dt * v[p];
      gran::geometry::wrap(a.cell, a.position[p], a.image[p]);
    }
  }
  gran::Snapshot s;
  s.assembly = a;
  build_grid(s.assembly, 1.5, g);
  for_each_overlap(s.assembly, g, [&](int i, int j, const gran::Vec2& l, const gran::Image& sh) {
    gran::Contact c;
    c.i = i;
    c.j = j;
    c.shift = sh;
    c.overlap = a.radius[i] + a.radius[j] - l.norm();
    c.fn = 1e3 * c.overlap;  // kappa-like stiffness; the scale is normalised away by p
    c.ft = 0.2 * c.fn * std::sin(0.7 * i + 1.3 * j);
    c.sliding = std::abs(std::sin(0.7 * i + 1.3 * j)) > 0.95;
    s.contacts.push_back(c);
  });
  std::sort(s.contacts.begin(), s.contacts.end(),
            [](const gran::Contact& x, const gran::Contact& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  s.stress = gran::geometry::bulk_stress(s.assembly, s.contacts);
  // Movements: biaxial-like affine part plus a deterministic fluctuation.
  gran::Mat2 Lm;
  Lm << -1.0, 0, 0, 0.8;
  s.movement_increment = 1e-4;
  for (int p = 0; p < n; ++p) {
    s.displacement_rate.push_back(Lm * s.assembly.position[p] +
                                  0.3 * gran::Vec2(std::sin(1.1 * p), std::cos(0.7 * p)));
    s.rotation_rate.push_back(0.5 * std::sin(0.37 * p));
  }
  s.cell_rate = Lm * s.assembly.cell.H;
  s.velocity_gradient = Lm * 1e-3;
  return s;
}

}  // namespace fixtures

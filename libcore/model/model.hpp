// Value types every room shares: the periodic cell, an assembly of disks, contacts, a snapshot,
// a bulk time-series sample. Plain data, no algorithms beyond one-line geometry of the cell.
//
// Conventions (stated once, used everywhere; study.md "Conventions"):
//  - 2D, reduced units: small-disk diameter d_s = 1, 2D density rho = 1 mass/area, p0 = 1 force/length.
//  - Geomechanics sign convention: compressive stress and compressive strain are POSITIVE.
//  - x1 horizontal, x2 vertical. Cell matrix H: its columns are the two cell vectors, x = H s with
//    s the reduced coordinate in [0,1)^2. The study's cell stays rectangular (H diagonal) but
//    nothing here assumes it.
//  - Contact c between particles i < j: branch vector l = x_j + H*shift - x_i (shift = image of j
//    seen from i), unit normal n = l/|l| from i to j, tangent t = (-n2, n1).
//    Force exerted BY i ON j: f = fn n + ft t, fn > 0 repulsive. Then the bulk stress
//    sigma = (1/A) sum_c l (x) f is compression-positive (study.md section 4).
#pragma once
#include <Eigen/Core>
#include <Eigen/LU>  // Cell::area / to_reduced use determinant() and inverse()
#include <array>
#include <cmath>
#include <vector>

namespace gran {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Image = std::array<int, 2>;

// Periodic (toroidal) cell with homogeneous deformation.
struct Cell {
  Mat2 H = Mat2::Identity();  // columns = cell vectors

  double area() const { return std::abs(H.determinant()); }
  Vec2 to_reduced(const Vec2& x) const { return H.inverse() * x; }
  Vec2 to_real(const Vec2& s) const { return H * s; }
  Vec2 image_offset(const Image& s) const { return H * Vec2(s[0], s[1]); }
};

// Species codes of the bi-disperse mixture (data-model.md: species 0 small, 1 large).
enum Species : int { kSmall = 0, kLarge = 1 };

// Disks in a periodic cell, structure of arrays (index = particle id, 0-based).
struct Assembly {
  Cell cell;
  std::vector<double> radius;            // length
  std::vector<double> mass;              // rho * pi r^2 (rho = 1)
  std::vector<double> inertia;           // moment of inertia, m r^2 / 2 (solid disk)
  std::vector<int> species;              // Species
  std::vector<Vec2> position;            // real coordinates, wrapped into the cell
  std::vector<Image> image;              // times each particle was wrapped (unwrapped = x + H*image)
  std::vector<Vec2> velocity;            // TOTAL velocity at the wrapped position (affine L x + fluctuation)
  std::vector<double> angular_velocity;  // spin, counter-clockwise positive
  std::vector<double> rotation;          // accumulated rotation angle, rad

  std::size_t size() const { return radius.size(); }
  double solid_area() const {
    double a = 0;
    for (double r : radius) a += M_PI * r * r;
    return a;
  }
  // e = (A - A_solid) / A_solid (study.md section 4, bulk measures)
  double void_ratio() const { return (cell.area() - solid_area()) / solid_area(); }
};

struct Contact {
  int i = -1, j = -1;     // particle ids, i < j
  Image shift{0, 0};      // image of j seen from i: l = x_j + H*shift - x_i
  double fn = 0;          // normal force (force/length in 2D), > 0 repulsive
  double ft = 0;          // tangential force along t = (-n2, n1), force exerted by i on j
  double overlap = 0;     // delta = r_i + r_j - |l| >= 0
  double ut = 0;          // tangential spring elongation (history), length
  bool sliding = false;   // |ft| reached mu*fn at this step
};

enum Phase : int { kPreparation = 0, kForward = 1, kReverse = 2 };

// One recorded state of one specimen.
struct Snapshot {
  long step = 0;
  double time = 0;
  int phase = kPreparation;
  Assembly assembly;
  std::vector<Contact> contacts;
  Mat2 velocity_gradient = Mat2::Zero();   // L = dH/dt H^-1 at this instant, 1/time
  Vec2 strain = Vec2::Zero();              // (eps11, eps22) engineering, compression positive,
                                           // relative to the cell before loading
  Mat2 stress = Mat2::Zero();              // bulk stress, compression positive, force/length
  // MOVEMENTS over the small strain increment d_eps following the snapshot (study.md section 2),
  // empty when not recorded. Total (affine + fluctuating) displacement divided by d_eps.
  double movement_increment = 0;           // d_eps, dimensionless (0 = no movements)
  std::vector<Vec2> displacement_rate;     // du / d_eps, length
  std::vector<double> rotation_rate;       // dtheta / d_eps, rad
  Mat2 cell_rate = Mat2::Zero();           // dH / d_eps (so L_move = cell_rate * H^-1)

  bool has_movements() const { return movement_increment > 0 && !displacement_rate.empty(); }
};

// One row of the bulk time series (study.md section 2, "Bulk time series").
struct BulkSample {
  long step = 0;
  double time = 0;
  int phase = kPreparation;
  Mat2 stress = Mat2::Zero();    // compression positive
  Vec2 strain = Vec2::Zero();    // eps11, eps22
  Vec2 edges = Vec2::Zero();     // cell lengths L1, L2 (rectangular cell)
  double void_ratio = 0;
  double coordination = 0;       // 2M/N, all particles
  Mat2 fabric = Mat2::Zero();    // Satake fabric (1/M) sum n (x) n
  double kinetic_energy = 0;     // of the fluctuating motion, translation + rotation
  double unbalanced_force = 0;   // mean |net force| / mean |contact force|
  double servo_error = 0;        // p/p0 - 1
};

}  // namespace gran

// Bulk measures of a disk assembly from its contact list (study.md section 4, "Bulk").
//
// Inputs: the assembly (cell, positions) and contacts (pairs, image shift, fn, ft) following the
// model.hpp conventions: l = x_j + H*shift - x_i, n = l/|l|, t = (-n2, n1), force by i on j
// f = fn n + ft t. Outputs are compression-positive (geomechanics convention).
#pragma once
#include <vector>

#include "model/model.hpp"

namespace gran::geometry {

// Branch vector l of contact c.
Vec2 branch(const Assembly& a, const Contact& c);

// Contact force by i on j, f = fn n + ft t.
Vec2 contact_force(const Vec2& l, const Contact& c);

// Contact (Love-Weber) stress sigma = (1/A) sum_c l (x) f, force/length in 2D; kinetic part not
// included. Compression positive because fn > 0 is repulsive and l points from i to j.
Mat2 bulk_stress(const Assembly& a, const std::vector<Contact>& contacts);

// Mean stress p = (s11 + s22)/2 and deviator q = s11 - s22 (study.md section 4).
inline double mean_stress(const Mat2& s) { return 0.5 * (s(0, 0) + s(1, 1)); }
inline double deviator_stress(const Mat2& s) { return s(0, 0) - s(1, 1); }

// Mean coordination 2M/N over n_particles (M = number of contacts given).
double coordination(std::size_t n_particles, const std::vector<Contact>& contacts);

// Satake fabric F = (1/M) sum n (x) n (trace 1); zero matrix when M = 0.
Mat2 satake_fabric(const Assembly& a, const std::vector<Contact>& contacts);

}  // namespace gran::geometry

// The integrator of the DEM engine (HOOMD-blue's "integrator" piece): velocity Verlet with
// rotation for the fluctuating velocities in a deforming periodic cell (dem/system.hpp),
// vectorised with Highway's run-time dispatch like the pair pass. Every operation is per
// particle (no sums across particles; the displacement maximum is exact), so every SIMD target
// gives the same bits as the one-lane code.
//
//   half kick   du = h (F/m - L u - c u),  dw = h (T/I - c w),  h = dt / 2  (written once:
//               the opening kick of kick_drift and the closing kick of closing_kick)
//   drift       s += dt H(t+dt)^-1 u,  theta += dt w
//
// kick_drift also writes the particle records of the next pair pass (pair_force.hpp), so the
// pass reads them without a separate packing sweep.
#pragma once
#include <cstddef>

namespace gran::dem {

// The particle arrays in internal order, n entries each (records: kRecordDoubles n, 64-byte
// aligned).
struct ParticleArrays {
  std::size_t n = 0;
  double *ux = nullptr, *uy = nullptr, *w = nullptr, *sx = nullptr, *sy = nullptr, *theta = nullptr;
  const double *fx = nullptr, *fy = nullptr, *torque = nullptr;   // contact forces and torques
  const double *inv_m = nullptr, *inv_I = nullptr, *radius = nullptr;
  const double *sx0 = nullptr, *sy0 = nullptr;                    // reduced positions at the last rebuild
  double* records = nullptr;
};

struct StepConstants {
  double h = 0, dt = 0;          // half step and step
  double damping = 0;            // c, 1/time
  double L[4] = {0, 0, 0, 0};    // velocity gradient, row-major
  double H[4] = {1, 0, 0, 1};    // cell matrix after the cell update, row-major
  double Hinv[4] = {1, 0, 0, 1}; // its inverse
};

// Opening half kick, drift, records; returns the largest squared real displacement since the
// last rebuild, |H (s - s0)|^2 (for the skin criterion).
double kick_drift(const ParticleArrays& p, const StepConstants& c);
// Closing half kick with the forces at t + dt.
void closing_kick(const ParticleArrays& p, const StepConstants& c);
// The particle records from the arrays (after a rebuild's wrap, at construction).
void pack_records(const ParticleArrays& p);

}  // namespace gran::dem

// The pair-force pass of the DEM engine (HOOMD-blue's "pair force" piece): every pair of the
// neighbour list through the contact law, written once (pair_force-inl.h) and run either as the
// scalar pass (lane type double) or as the SIMD pass, whose instruction set Highway picks at run
// time (dynamic dispatch: AVX-512, AVX2, SSE4, SSSE3 or its portable 128-bit emulation), so one
// binary runs on any x86-64 node at its best speed. Every target and the scalar pass give the same
// bits: same operations in the same order, no FMA contraction, and the stress sum in a fixed
// order (pair q adds to slot q mod 8; the eight slots are summed in order at the end), whatever
// the vector width.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"

namespace gran::dem {

// Doubles per particle record (sx, sy, ux, uy, w, w, r, r): the pass reads each pair's two disks
// as two aligned records instead of gathering ten fields.
inline constexpr std::size_t kRecordDoubles = 8;

struct PairJob {
  // ---- inputs
  std::size_t np = 0;                              // listed pairs
  const int* pi = nullptr;                         // particle i of pair q (i < j)
  const int* pj = nullptr;
  const double* kx = nullptr;                      // image shift of j seen from i, as doubles
  const double* ky = nullptr;
  const double* records = nullptr;                 // particle records, 64-byte aligned
  double H[4] = {1, 0, 0, 1};                      // cell matrix, row-major
  double L[4] = {0, 0, 0, 0};                      // velocity gradient, row-major
  ContactLaw law;
  double dt = 0;
  // ---- state: tangential spring of each pair, updated (0 out of contact)
  double* ut = nullptr;
  // ---- outputs per pair
  double* fn = nullptr;
  double* ft = nullptr;
  std::uint8_t* touch = nullptr;                   // 1 when the disks overlap
  std::uint8_t* sliding = nullptr;                 // 1 when at the Coulomb cap
  double* fx = nullptr;                            // side-major, 2 np: on i at [q], on j at [np + q]
  double* fy = nullptr;
  double* torque = nullptr;
  // ---- output: contact stress sum l (x) f (not divided by the area): s11, s12, s21, s22
  double stress[4] = {0, 0, 0, 0};
};

enum class PairKernel { simd, scalar };

// Runs the pass with the given kernel.
void run_pair_pass(PairJob& job, PairKernel kernel);

// The SIMD target the dispatch picks now (Highway's name: AVX3, AVX2, SSE4, SSSE3, EMU128).
std::string simd_target();
// The targets compiled into this binary that this CPU runs, best first.
std::vector<std::string> available_simd_targets();
// Restricts the dispatch to one target by name (for tests and benchmarks); "" or "best" restores
// the best one. Throws std::invalid_argument for a target that is not compiled in or that this
// CPU cannot run.
void set_simd_target(const std::string& name);

}  // namespace gran::dem

// The DEM engine: 2D disks in a homogeneously deforming periodic cell.
//
// State (structure of arrays, no allocation per step):
//  - cell matrix H and velocity gradient L (set by the driver before each step);
//  - reduced coordinates s (x = H s) — the affine motion is carried exactly by the cell update
//    H(t+dt) = (I + L dt) H(t); s is wrapped into [0,1) only when the neighbour list is rebuilt;
//  - fluctuating velocities u (total velocity v = L x + u) and spins w;
//  - a Verlet pair list (cell list in reduced coordinates + skin) whose entries carry the image
//    shift and the contact history (tangential spring ut) in flat arrays, keyed by
//    (i, j, shift) and carried over at each rebuild.
// Integration: velocity Verlet with rotation; the fluctuating velocity obeys the SLLOD-type
// equation du/dt = F/m - L u - c u (Evans & Morriss 1984), with viscous damping c acting on
// fluctuations only (and c on spins). The drift is ds = dt H(t+dt)^-1 u, so in the new cell the
// non-affine displacement is exactly u dt. The relative velocity of a contact is
// dv = u_j - u_i + L l (which for an image pair includes dH/dt * shift, since L H k = dH/dt k).
//
// Force pass (compute_forces): pass 1 over every listed pair (branch vector, masked contact law,
// stress sum: pair_force.hpp, one template for the scalar pass and every SIMD target); pass 2
// gathers each particle's pair forces through a CSR particle -> pairs table (no scattered writes).
//
// Time step: dt = dt_fraction * t_crit with t_crit = 2 / omega_max and omega_max^2 =
// max(2 kn / m_min, 6 kt / m_min): the normal mode of two smallest disks (reduced mass m/2) and
// the tangential mode including rotation (1/m_eff = 2 (1/m + r^2/I) = 6/m for solid disks).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/integrator.hpp"
#include "model/model.hpp"

namespace gran::dem {

struct DemParams {
  ContactLaw law;              // kn, kt, mu, cn (cn computed from normal_damping_ratio if > 0)
  double normal_damping_ratio = 0.0;  // zeta of the normal dashpot, cn = 2 zeta sqrt(kn m_small/2)
  double damping = 0.0;        // viscous damping of fluctuating velocities and spins, 1/time
  double dt = 0.0;             // time step; 0 = dt_fraction * critical_time_step
  double dt_fraction = 0.1;    // fraction of the critical step
  double skin = 0.1;           // Verlet skin, length (d_small = 1)
};

// The pair pass (pair_force.hpp) runs SIMD code for the best instruction set of the CPU (Highway's
// dynamic dispatch) or, when set here, the scalar pass; both give the same bits (tests compare).
void set_scalar_pair_pass(bool scalar);
std::string pair_pass_kernel();  // "scalar" or "simd <target>"

// Critical step of velocity Verlet for the stiffest contact mode (see header comment).
double critical_time_step(double kn, double kt, double m_min);

class DemSystem {
 public:
  DemSystem() = default;
  // Builds the engine from an assembly (positions real, velocities TOTAL). Contacts given are used
  // only for their tangential history ut (matched by i, j, shift).
  DemSystem(const Assembly& a, const DemParams& p, const Mat2& L = Mat2::Zero(),
            const std::vector<Contact>& history = {});

  // ---- driving
  void set_velocity_gradient(const Mat2& L) { L_ = L; }
  void set_friction(double mu) { p_.law.mu = mu; }
  void set_damping(double c) { p_.damping = c; }
  void step();                 // one velocity-Verlet step with the current L
  // Time step of the following steps (> 0, finite): the FIRE minimiser (dem/fire.hpp) adapts it.
  void set_time_step(double dt);
  // ---- FIRE primitives (dem/fire.hpp), on the fluctuating velocities u and the contact forces F
  double power() const;                  // P = sum F . u + T w
  void mix_velocities(double alpha);     // u <- (1 - alpha) u + alpha |u| F / |F| (global norms)
  void stop_particles();                 // u = 0, w = 0
  void run(long n) { for (long k = 0; k < n; ++k) step(); }

  // ---- observation (cheap)
  std::size_t size() const { return r_.size(); }
  long step_count() const { return step_; }
  double time() const { return time_; }
  double dt() const { return p_.dt; }
  const DemParams& params() const { return p_; }
  const Mat2& H() const { return H_; }
  const Mat2& L() const { return L_; }
  Cell cell() const { Cell c; c.H = H_; return c; }
  // contact stress (1/A) sum l (x) f at the last force evaluation, compression positive;
  // the kinetic (Reynolds) part is NOT included.
  Mat2 stress() const;
  double mean_stress() const { const Mat2 s = stress(); return 0.5 * (s(0, 0) + s(1, 1)); }
  double void_ratio() const;
  double kinetic_energy() const;    // fluctuating translation + rotation
  double elastic_energy() const;    // 1/2 kn delta^2 + 1/2 kt ut^2 over contacts
  std::size_t contact_count() const;   // active contacts (overlap > 0)
  double unbalanced_force() const;  // mean |net contact force| / mean |contact force|
  double max_overlap_ratio() const; // max delta / min(r_i, r_j) over contacts
  // Contacts with delta / min(r_i, r_j) > ratio: their number, the deepest ratio (2 = coincident
  // centres, or the smaller disk inside the larger) and its pair (assembly ids); the smallest
  // centre distance of a touching pair.
  struct OverlapCensus {
    std::size_t count = 0;
    double worst = 0;
    int i = -1, j = -1;
    double closest = INFINITY;
  };
  OverlapCensus overlaps_above(double ratio) const;
  bool finite() const;              // all positions, velocities and forces finite
  long rebuilds() const { return rebuilds_; }
  std::size_t pair_count() const { return pair_i_.size(); }

  // Unwrapped real position of particle k (assembly id): H (s + image), and accumulated rotation.
  Vec2 unwrapped_position(std::size_t k) const;
  double rotation(std::size_t k) const { return theta_[internal_[k]]; }
  // Full state as model types: wrapped positions, images, TOTAL velocities, spins, rotations;
  // active contacts with forces, overlap, history and sliding flag.
  Assembly assembly() const;
  std::vector<Contact> contacts() const;

  // ---- exact restart: every number that influences the future, in native byte order.
  void serialize(std::vector<char>& out) const;
  // reads from buf at offset (advanced); throws std::runtime_error on a malformed buffer
  void deserialize(const std::vector<char>& buf, std::size_t& offset);

 private:
  void rebuild();
  bool need_rebuild() const;
  // contact forces and torques at the current state; h > 0 then applies the closing half kick
  // du = h (F/m - L u - c u), dw = h (T/I - c w) of velocity Verlet in the same pass
  void compute_forces(double h);
  double* records();  // the particle records of the pair pass (in records_, aligned)
  ParticleArrays arrays();
  StepConstants step_constants() const;
  void derive_pair_copies();
  void build_particle_pairs();
  void refresh_active() const;

  DemParams p_;
  Mat2 H_ = Mat2::Identity(), L_ = Mat2::Zero();
  long step_ = 0;
  double time_ = 0;
  long rebuilds_ = 0;
  // particles, in internal (spatial) order; external_[k] = assembly id of internal k, internal_ = inverse
  std::vector<int> external_, internal_;
  std::vector<double> r_, m_, inv_m_, inv_I_;
  std::vector<double> sx_, sy_, ux_, uy_, w_, theta_;
  std::vector<int> image_x_, image_y_;
  std::vector<double> fx_, fy_, torque_;   // contact forces and torques (no damping)
  // neighbour list (sorted by i, then j, then shift)
  std::vector<int> pair_i_, pair_j_, pair_kx_, pair_ky_;
  std::vector<double> spring_;               // history: tangential spring (0 when not touching)
  std::vector<double> shift_x_, shift_y_, radius_sum_;  // shift as doubles, r_i + r_j (hot-loop copies)
  std::vector<double> pair_fn_, pair_ft_;          // forces, valid for the touching pairs touching_[0..n_touching_)
  std::vector<std::uint8_t> pair_sliding_;
  mutable std::size_t n_touching_ = 0;
  mutable bool touching_fresh_ = true;       // touching_/n_touching_ match the flags of the last force pass
  // reference for the skin criterion
  std::vector<double> sx0_, sy0_;
  Mat2 H0_ = Mat2::Identity();
  double rmax_ = 0;
  // stress accumulators of the last force evaluation: sum l_a f_b
  double s11_ = 0, s12_ = 0, s21_ = 0, s22_ = 0;
  // scratch (kept to avoid allocation)
  std::vector<int> bin_head_, bin_next_, wrapx_, wrapy_, old_start_;
  std::vector<int> cand_i_, cand_j_, cand_kx_, cand_ky_;
  std::vector<double> cand_spring_;
  mutable std::vector<int> touching_;        // touching pairs of the current force pass (refresh_active)
  std::vector<std::uint8_t> pair_touch_;     // touching flag of the listed pairs
  std::vector<double> side_fx_, side_fy_, side_torque_;   // per-pair force and torque on i at [q], on j at [np + q]
  std::vector<int> particle_start_, particle_pairs_, particle_fill_;  // particle -> pair lists (see build_particle_pairs)
  std::vector<double> records_;              // particle records of the pair pass (scratch)
};

}  // namespace gran::dem

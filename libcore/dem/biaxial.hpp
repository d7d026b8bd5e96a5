// Quasi-static biaxial loading at constant mean stress and its reversal (study.md section 2).
//
// Loading path. Width: constant engineering strain rate d(eps11)/dt = +rate in the forward phase
// (compression), -rate in the reverse phase, eps11 = (L1_0 - L1)/L1_0, so L11 = -/+ rate L1_0/L1.
// rate = I sqrt(p0/rho) / d_mean from the inertial number I (d_mean = number-mean diameter).
// Height: servo on the MEAN CONTACT stress p = (s11 + s22)/2 (no kinetic part):
//     L22 = -L11 + alpha (p/p0 - 1) / (kappa dt)
// an isochoric feed-forward plus a proportional correction scaled by the contact stiffness and
// the time step, as the wall servo of PFC (Itasca PFC2D manual, "servo-control": wall velocity
// G (sigma - sigma0) with G = alpha A / (kn Nc dt)): one step then corrects about c alpha of the
// relative error, c = K/kn ~ 0.1-0.3 for the 2D bulk modulus K of the packing, whatever the
// loading rate. Measured stability limit alpha ~ 4-5 (dense, 676 disks, kappa 1e4: alpha = 5
// spikes to 53 %, 8 runs away); alpha = 1 keeps a 4x margin. A dilatancy mismatch D (d eps_v /
// d eps11) leaves a steady error ~ D rate kappa dt / alpha, so slower loading is held tighter.
// The former rate-scaled law L22 = -L11 + G rate (p/p0 - 1) with G = 50 equals alpha ~ 0.3 at
// I = 1e-3 and alpha ~ 3 at I = 1e-2 (measured errors: README, Loading).
// The cell update is H(t+dt) = (I + L dt) H (DemSystem), positions live in reduced coordinates.
//
// Rate schedule (optional): with slow_inertial_number > 0, the width is strained at the slow rate
// over the last slow_strain of eps11 before every snapshot (and through its movement increment),
// at the base rate elsewhere. The study records the contact network only at snapshots; the network
// of a frictional packing is set by the rate it was last sheared at (README, "Speed against error
// of the micro-structure": the rate schedule), so the fast stretches in between cost little.
// The bulk series stays uniform in strain under a schedule: a sample every series_every steps at
// the base rate, every series_every x (rate / slow rate) steps on the slow stretches.
// Snapshots at prescribed eps11 (first step reaching the target). Movements: the state is copied
// and the copy is loaded further (same phase direction, same servo) until |d eps11| >= d_eps;
// displacement (unwrapped, total), rotation and dH are divided by the achieved d eps11. The main
// run is not affected by taking a snapshot. Bulk series every `series_every` steps.
// Guards: non-finite state, overlap above max_overlap x the smaller radius, kinetic energy per
// particle above ke_limit p0 d_mean^2, |p/p0 - 1| above servo_runaway: std::runtime_error naming
// step, eps11 and cause. Checked every `check_every` steps, at every snapshot and at each phase
// end, so that a run shorter than check_every is checked too; the servo error (computed every
// step for the servo statistics anyway) every step.
// Input: overlaps deeper than max_overlap in the given assembly are counted (input_overlaps(),
// for the caller to warn about: the pre-settling pushes them apart); coincident centres (no
// contact normal) are refused.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "dem/system.hpp"
#include "model/model.hpp"

namespace gran::dem {

std::vector<double> default_forward_snapshots();   // 22 strains, 0 .. 0.30
std::vector<double> default_reverse_snapshots();   // 21 strains, 0.299 .. 0.01

struct BiaxialParams {
  double p0 = 1.0;
  double kappa = 1e4;            // kn / p0
  double kt_ratio = 1.0;         // kt / kn
  double mu = 0.5;
  double inertial_number = 1e-3;
  double slow_inertial_number = 0;  // rate schedule (see header): 0 = one rate throughout
  double slow_strain = 0;           // eps11 before each snapshot loaded at the slow rate
  double eps_max = 0.30;         // end of the forward phase
  double eps_end = 0.01;         // end of the reverse phase
  bool reverse = true;           // run the reverse phase
  double servo_alpha = 1.0;      // alpha (dimensionless), see header comment
  double damping = 0.1;          // viscous damping of fluctuations, 1/time
  double normal_damping_ratio = 0.0;
  double dt_fraction = 0.1;
  double dt = 0.0;               // explicit time step (0 = dt_fraction x critical step)
  double skin = 0.1;
  std::vector<double> snapshots_forward = default_forward_snapshots();
  std::vector<double> snapshots_reverse = default_reverse_snapshots();
  double movement_increment = 1e-4;  // d_eps
  long series_every = 1000;          // steps between bulk samples
  int check_every = 100;
  // Before loading, the specimen is brought to equilibrium at p0 with THIS contact law (needed
  // when kappa differs from the one it was prepared with): isotropic barostat
  // l = clamp(presettle_rate (p/p0 - 1)), damping presettle_damping, until |p/p0 - 1| <
  // presettle_tolerance and unbalanced-force ratio < presettle_unbalanced (skipped if already so).
  double presettle_rate = 1e-2;      // 1/time
  double presettle_damping = 1.0;    // 1/time
  double presettle_tolerance = 2e-3;
  double presettle_unbalanced = 1e-3;
  long presettle_max_steps = 5'000'000;
  double max_overlap = 0.25;         // of the smaller radius
  double ke_limit = 1e-2;            // per particle, in p0 d_mean^2
  double servo_runaway = 0.5;        // |p/p0 - 1|
};

struct ServoStats {
  double sum_abs = 0, max_abs = 0;
  long count = 0;
  double mean_abs() const { return count ? sum_abs / static_cast<double>(count) : 0.0; }
};

// One specimen's loading, resumable: advance() runs a bounded number of steps, serialize()
// captures everything (engine, servo, recorded frames and series) for an exact restart.
class BiaxialRun {
 public:
  BiaxialRun() = default;
  BiaxialRun(const Assembly& a, const std::vector<Contact>& history, const BiaxialParams& p);

  // Runs at most max_steps steps; returns early at a phase end. Throws on a guard.
  void advance(long max_steps);
  bool finished() const { return phase_ == kDone; }
  int phase() const { return phase_; }  // kForward, kReverse, or kDone (3)
  static constexpr int kDone = 3;

  double eps11() const;
  double eps22() const;
  double rate() const { return rate_; }            // base strain rate, 1/time
  double slow_rate() const { return slow_rate_; }  // before snapshots (0: no schedule)
  double rate_now() const;                          // the rate of the next step
  double dt() const { return sys_.dt(); }
  long step() const { return sys_.step_count(); }
  double p_over_p0() const { return sys_.mean_stress() / p_.p0; }
  double q_over_p() const;
  long total_steps_estimate() const;  // forward + reverse steps of the whole run (schedule included)
  // Steps from eps11 = e to the end of `phase` at the rates of the schedule (progress and ETA:
  // under a schedule strain is not proportional to work).
  double steps_to_phase_end(double e, int phase) const;
  const DemSystem& system() const { return sys_; }
  const BiaxialParams& params() const { return p_; }
  const std::vector<Snapshot>& frames() const { return frames_; }
  const std::vector<BulkSample>& series() const { return series_; }
  const ServoStats& servo_stats(int phase) const { return phase == kForward ? fwd_ : rev_; }
  Vec2 initial_edges() const { return Vec2(L10_, L20_); }
  long presettle_steps() const { return presettle_steps_; }
  // Overlaps of the input assembly deeper than max_overlap (DemSystem::overlaps_above).
  const DemSystem::OverlapCensus& input_overlaps() const { return input_overlaps_; }

  void serialize(std::vector<char>& out) const;
  void deserialize(const std::vector<char>& buf, std::size_t& off);

 private:
  void apply_servo(DemSystem& s, int phase, double rate) const;
  void take_snapshot(int phase);
  void sample();
  void check_guards() const;
  Snapshot state_of(const DemSystem& s, int phase) const;

  BiaxialParams p_;
  DemSystem sys_;
  int phase_ = kForward;
  double L10_ = 0, L20_ = 0, rate_ = 0, slow_rate_ = 0, d_mean_ = 0;
  std::size_t next_fwd_ = 0, next_rev_ = 0;
  long presettle_steps_ = 0;
  double series_clock_ = 0;  // base-rate steps since the last bulk sample (schedule only)
  DemSystem::OverlapCensus input_overlaps_;
  ServoStats fwd_, rev_;
  std::vector<Snapshot> frames_;
  std::vector<BulkSample> series_;
};

}  // namespace gran::dem

// Preparation of a specimen (study.md section 1): sparse granular gas -> isotropic compaction
// with compaction friction mu_c until the assembly seizes at p0 -> friction mu (0.5) and
// relaxation to equilibrium at p0.
//
// Protocol (all stated in the result's parameters):
//  1. Gas: n_small + n_large disks at random non-overlapping positions (solid fraction
//     gas_fraction) in a square cell, Gaussian velocities of rms gas_speed per component
//     (units sqrt(p0/rho)), zero mean momentum, zero spins. Seeded std::mt19937_64, own mapping.
//  2. Compaction: isotropic velocity gradient L = l I with a proportional barostat on the CONTACT
//     mean stress (no kinetic part): l = clamp(shrink_rate * (p/p0 - 1), -shrink_rate,
//     +shrink_rate), i.e. constant-rate shrinking of the gas (p = 0) that fades out as p -> p0.
//     Viscous damping `damping` (1/time) on fluctuating velocities and spins.
//     When p first reaches p0 (1 - seize_tolerance) the damping becomes seize_damping (still at
//     mu_c); seized when |p/p0 - 1| < seize_tolerance and unbalanced ratio < seize_unbalanced.
//     Stages 1-2 run at dt_fraction_compaction of the critical step. With fire_jammed > 0 (mu_c = 0
//     only) FIRE minimisation (dem/fire.hpp) replaces the damped seizing once the assembly is
//     jammed (kinetic < fire_jammed x elastic energy) and seizes at the ratio fire_unbalanced.
//  3. Relaxation: mu = mu_load, same barostat, damping relax_damping, until
//     |p/p0 - 1| < relax_tolerance and unbalanced-force ratio < relax_unbalanced
//     (mean |net contact force| / mean |contact force|).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/system.hpp"
#include "model/model.hpp"

namespace gran::dem {

struct CompactionParams {
  int n_small = 468, n_large = 208;
  double d_small = 1.0, d_large = 1.5;
  double p0 = 1.0;             // target mean stress, force/length
  double kappa = 1e4;          // kn / p0
  double kt_ratio = 1.0;       // kt / kn
  double mu_compaction = 0.2;  // mu_c
  double mu_load = 0.5;
  double gas_fraction = 0.40;  // solid fraction of the initial gas
  double gas_speed = 1.0;      // rms velocity per component of the gas, sqrt(p0/rho)
  double shrink_rate = 1e-3;   // max |l| of the barostat, 1/time (reduced: sqrt(p0/rho)/d_s)
  double damping = 0.1;        // viscous damping during compaction, 1/time
  double seize_damping = 1.0;  // viscous damping from p ~ p0 until seized (still mu_c), 1/time
  double relax_damping = 1.0;  // viscous damping during relaxation, 1/time
  double dt_fraction = 0.1;             // time step / critical step of the relaxation (stage 3)
  double dt_fraction_compaction = 0.1;  // the same for the damped dynamics of stages 1-2
  double skin = 0.1;
  double seize_tolerance = 0.01, seize_unbalanced = 0.01;
  double relax_tolerance = 2e-3, relax_unbalanced = 1e-3;
  // FIRE seizing (dem/fire.hpp; mu_c = 0 only): 0 = off (damped seizing to the end); > 0 =
  // FIRE from the first check where kinetic energy < fire_jammed x elastic energy, with a
  // largest step fire_dt_max x the critical step.
  double fire_jammed = 0;
  double fire_dt_max = 1.0;       // FIRE's largest step / critical step (10 x the step 0.1 t_crit, as Bitzek et al.)
  double fire_unbalanced = 1e-2;  // unbalanced-force ratio ending FIRE (with |p/p0 - 1| < seize_tolerance)
  long max_steps = 20'000'000;
  std::uint64_t seed = 1;
  int check_every = 100;       // steps between criterion checks
};

// Presets of gen-assembly: dense and loose (see compaction.cpp for the justification).
CompactionParams compaction_preset(const std::string& name);

struct CompactionProgress {
  int stage;  // 1 compaction (to p0), 2 seizing (at p0, mu_c), 3 relaxation (mu_load)
  long step;
  double void_ratio, p_over_p0, unbalanced, kinetic_energy;
  bool fire = false;  // stage 2 run by FIRE (its tolerance is fire_unbalanced)
};

struct CompactionResult {
  Assembly assembly;               // final state, velocities TOTAL (here ~0), wrapped
  std::vector<Contact> contacts;   // active contacts with history
  Mat2 stress = Mat2::Zero();
  double void_ratio_seized = 0, void_ratio = 0;
  double coordination = 0, unbalanced = 0, p_over_p0 = 0;
  long steps_compaction = 0, steps_relaxation = 0;
  long steps_damped = 0;           // steps of stages 1-2 before FIRE took over (all of them without FIRE)
  double coordination_seized = 0;  // Z at the end of stage 2
  double unbalanced_seized = 0;    // unbalanced-force ratio at the end of stage 2
  double void_ratio_jammed = 0;    // e when FIRE took over (0 without FIRE)
  double dt = 0;                   // the engine's step of the relaxation (stage 3)
  double dt_compaction = 0;        // the engine's step of the damped dynamics of stages 1-2
  double time = 0;                 // physical time at the end (FIRE's steps vary)
  DemParams dem;                   // resolved engine parameters
};

// Random non-overlapping gas of step 1 (exposed for tests). Throws if it cannot place the disks.
Assembly granular_gas(const CompactionParams& p);

// Runs steps 1-3. Throws std::runtime_error (naming step and cause) on non-finite state or when
// max_steps is exceeded. `progress` (optional) is called every 10'000 steps and at the first step of each stage.
CompactionResult compact(const CompactionParams& p,
                         const std::function<void(const CompactionProgress&)>& progress = {});

}  // namespace gran::dem

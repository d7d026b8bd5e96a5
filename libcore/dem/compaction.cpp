#include "dem/compaction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/servo.hpp"
#include "numeric/rng.hpp"
#include "geometry/bulk.hpp"

namespace gran::dem {

CompactionParams compaction_preset(const std::string& name) {
  CompactionParams p;
  // Measured (676 disks, kappa 1e4, seed 1; dem_compaction_probe, see the report/README):
  //  mu_c 0.2 -> e = 0.217 (gas damping 0.01) .. 0.233 (damping 1); mu_c 0.1 -> 0.209-0.213;
  //  mu_c 0 -> 0.177-0.189 depending on how long the packing is agitated near p0. So the dense
  //  preset uses mu_c = 0 (study.md section 1 allows a lower mu_c) with a hot (rms speed 2),
  //  weakly damped (0.003) gas shrunk fast (1e-2) so that it reaches p0 still agitated, then
  //  settles at p0 under damping 0.02 (0.03 -> e 0.1785, 0.01 -> 0.1767 at twice the steps).
  //  loose: mu_c 0.5, shrink 1e-3; seed 1: damping 0.01 -> 0.236, 0.1 -> 0.249, 1 -> 0.253;
  //  10 seeds at damping 0.1 gave 0.2513 +- 0.0071, hence damping 0.04.
  if (name == "dense") {
    p.mu_compaction = 0.0;
    p.gas_speed = 2.0;
    p.shrink_rate = 1e-2;
    p.damping = 0.003;
    p.seize_damping = 0.02;
  } else if (name == "loose") {
    p.mu_compaction = 0.5;
    p.damping = 0.04;
  } else {
    throw std::invalid_argument("unknown preset '" + name + "' (dense or loose)");
  }
  return p;
}

Assembly granular_gas(const CompactionParams& p) {
  if (p.n_small < 0 || p.n_large < 0 || p.n_small + p.n_large < 2)
    throw std::invalid_argument("need at least 2 disks");
  if (!(p.d_small > 0) || !(p.d_large > 0)) throw std::invalid_argument("diameters must be > 0");
  // inf or overflowing sizes made the cell side inf and the bin count undefined (a crash)
  if (!(p.d_large / p.d_small >= 0.01 && p.d_large / p.d_small <= 100) || !std::isfinite(p.d_small) ||
      !std::isfinite(p.d_large) || !std::isfinite(p.d_large * p.d_large * (p.n_small + p.n_large)))
    throw std::invalid_argument("diameters must be finite, with d_large / d_small in [0.01, 100]");
  if (!(p.gas_fraction > 0 && p.gas_fraction < 0.5))
    throw std::invalid_argument("gas fraction must be in (0, 0.5)");
  const int n = p.n_small + p.n_large;
  std::vector<double> r(n);
  double as = 0;
  for (int k = 0; k < n; ++k) {
    r[k] = 0.5 * (k < p.n_small ? p.d_small : p.d_large);
    as += M_PI * r[k] * r[k];
  }
  const double side = std::sqrt(as / p.gas_fraction);
  numeric::Rng rng(p.seed);
  Assembly a;
  a.cell.H << side, 0, 0, side;
  a.radius = r;
  a.position.assign(n, Vec2::Zero());
  // place large disks first (hardest), each by rejection against all placed ones (O(N^2),
  // fine for the study's sizes); a bin grid of size 2 r_max keeps it O(N) per attempt
  std::vector<int> order(n);
  for (int k = 0; k < n; ++k) order[k] = p.n_small + k < n ? p.n_small + k : k - p.n_large;
  const double rmax = 0.5 * std::max(p.d_small, p.d_large);
  const int nb = std::max(1, static_cast<int>(side / (2 * rmax)));
  const double bs = side / nb;
  std::vector<std::vector<int>> bins(static_cast<std::size_t>(nb) * nb);
  for (int k : order) {
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const Vec2 x(rng.uniform() * side, rng.uniform() * side);
      const int bx = std::min(nb - 1, static_cast<int>(x[0] / bs));
      const int by = std::min(nb - 1, static_cast<int>(x[1] / bs));
      bool ok = true;
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          const int cx = (bx + dx + nb) % nb, cy = (by + dy + nb) % nb;
          for (int o : bins[static_cast<std::size_t>(cy) * nb + cx]) {
            Vec2 d = a.position[o] - x;
            d[0] -= side * std::nearbyint(d[0] / side);
            d[1] -= side * std::nearbyint(d[1] / side);
            if (d.squaredNorm() < (r[o] + r[k]) * (r[o] + r[k])) { ok = false; break; }
          }
        }
      if (ok) {
        a.position[k] = x;
        bins[static_cast<std::size_t>(by) * nb + bx].push_back(k);
        placed = true;
      }
    }
    if (!placed) throw std::runtime_error("could not place the gas: lower the gas fraction");
  }
  a.mass.resize(n);
  a.inertia.resize(n);
  a.species.resize(n);
  a.image.assign(n, Image{0, 0});
  a.velocity.resize(n);
  a.angular_velocity.assign(n, 0.0);
  a.rotation.assign(n, 0.0);
  Vec2 mom = Vec2::Zero();
  double mtot = 0;
  for (int k = 0; k < n; ++k) {
    a.mass[k] = M_PI * r[k] * r[k];  // rho = 1
    a.inertia[k] = 0.5 * a.mass[k] * r[k] * r[k];
    a.species[k] = k < p.n_small ? kSmall : kLarge;
    const double vx = p.gas_speed * rng.normal();
    const double vy = p.gas_speed * rng.normal();
    a.velocity[k] = Vec2(vx, vy);
    mom += a.mass[k] * a.velocity[k];
    mtot += a.mass[k];
  }
  for (int k = 0; k < n; ++k) a.velocity[k] -= mom / mtot;
  return a;
}

CompactionResult compact(const CompactionParams& p,
                         const std::function<void(const CompactionProgress&)>& progress) {
  if (!(p.kappa > 0) || !(p.p0 > 0) || !(p.shrink_rate > 0))
    throw std::invalid_argument("kappa, p0 and shrink rate must be > 0");
  if (p.mu_compaction < 0 || p.mu_load < 0) throw std::invalid_argument("friction must be >= 0");
  for (double x : {p.p0, p.kappa, p.kt_ratio, p.mu_compaction, p.mu_load, p.gas_speed, p.shrink_rate, p.damping,
                   p.seize_damping, p.relax_damping, p.dt_fraction, p.skin})
    if (!std::isfinite(x)) throw std::invalid_argument("compaction parameters must be finite");
  const Assembly gas = granular_gas(p);
  DemParams dp;
  dp.law = stiffness_scaled_law(p.kappa, p.p0, p.kt_ratio, p.mu_compaction);
  dp.damping = p.damping;
  dp.dt_fraction = p.dt_fraction;
  dp.skin = p.skin;
  DemSystem s(gas, dp);
  CompactionResult res;
  res.dt = s.dt();
  auto check_state = [&](const char* stage) {
    if (!s.finite())
      throw std::runtime_error(std::string(stage) + ": non-finite state at step " +
                               std::to_string(s.step_count()));
    if (s.step_count() > p.max_steps)
      throw std::runtime_error(std::string(stage) + ": not converged within " +
                               std::to_string(p.max_steps) + " steps");
  };
  const IsotropicBarostat barostat{p.p0, p.shrink_rate};
  int reported = 0;  // the first step of each stage is reported too, so every stage shows
  auto report = [&](int stage) {
    if (!progress || (s.step_count() % 10000 != 0 && stage == reported)) return;
    reported = stage;
    progress({stage, s.step_count(), s.void_ratio(), s.mean_stress() / p.p0, s.unbalanced_force(), s.kinetic_energy()});
  };
  // stage 2a: compaction (damping `damping`) until p first reaches p0 (within seize_tolerance)
  for (;;) {
    barostat.apply(s);
    s.step();
    report(1);
    if (s.step_count() % p.check_every == 0) {
      check_state("compaction");
      if (s.mean_stress() / p.p0 > 1 - p.seize_tolerance) break;
    }
  }
  // stage 2b: still at mu_c, settle (damping seize_damping) until seized: p at p0 and
  // unbalanced-force ratio below seize_unbalanced
  s.set_damping(p.seize_damping);
  for (;;) {
    barostat.apply(s);
    s.step();
    report(2);
    if (s.step_count() % p.check_every == 0) {
      check_state("seizing");
      if (std::abs(s.mean_stress() / p.p0 - 1) < p.seize_tolerance &&
          s.unbalanced_force() < p.seize_unbalanced)
        break;
    }
  }
  res.steps_compaction = s.step_count();
  res.void_ratio_seized = s.void_ratio();
  // stage 3: loading friction, relaxation at p0
  s.set_friction(p.mu_load);
  s.set_damping(p.relax_damping);
  for (;;) {
    barostat.apply(s);
    s.step();
    report(3);
    if (s.step_count() % p.check_every == 0) {
      check_state("relaxation");
      if (std::abs(s.mean_stress() / p.p0 - 1) < p.relax_tolerance &&
          s.unbalanced_force() < p.relax_unbalanced)
        break;
    }
  }
  res.steps_relaxation = s.step_count() - res.steps_compaction;
  s.set_velocity_gradient(Mat2::Zero());
  res.assembly = s.assembly();
  res.contacts = s.contacts();
  res.stress = s.stress();
  res.void_ratio = s.void_ratio();
  res.coordination = geometry::coordination(s.size(), res.contacts);
  res.unbalanced = s.unbalanced_force();
  res.p_over_p0 = s.mean_stress() / p.p0;
  res.dem = s.params();
  return res;
}

}  // namespace gran::dem

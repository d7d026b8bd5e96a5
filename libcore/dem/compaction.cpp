#include "dem/compaction.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "dem/fire.hpp"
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
  //  The dense protocol's cost (1.26 M steps, 16 CPU-s at seed 1) went half into draining the
  //  vibrations of the already jammed packing (e moved by 3e-4 after kinetic < elastic energy,
  //  step 635,100 of 1,252,200). So the dense preset runs its damped stages at 0.2 t_crit (the
  //  same equations; 2x fewer steps) and hands over to FIRE once kinetic < elastic energy, to an
  //  unbalanced ratio of 1e-4 (a true frictionless equilibrium; about 3,000 steps): 4.3 CPU-s, the
  //  same e, Z, fabric and loading response over 10 seeds (README, tests/bench/dem_preparation.sh).
  if (name == "dense") {
    p.mu_compaction = 0.0;
    p.gas_speed = 2.0;
    p.shrink_rate = 1e-2;
    p.damping = 0.003;
    p.seize_damping = 0.02;
    p.dt_fraction_compaction = 0.2;
    p.fire_jammed = 1.0;
    p.fire_unbalanced = 1e-4;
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
  if (p.fire_jammed > 0 && p.mu_compaction != 0)
    throw std::invalid_argument("FIRE seizing needs frictionless compaction (mu_c = 0)");
  if (p.fire_jammed < 0 || !(p.fire_dt_max > 0 && p.fire_dt_max <= 2) || !(p.fire_unbalanced > 0))
    throw std::invalid_argument("fire_jammed must be >= 0, fire_dt_max in (0, 2], fire_unbalanced > 0");
  if (!(p.dt_fraction > 0 && p.dt_fraction <= 0.5) || !(p.dt_fraction_compaction > 0 && p.dt_fraction_compaction <= 0.5))
    throw std::invalid_argument("time step fractions must be in (0, 0.5]");
  for (double x : {p.p0, p.kappa, p.kt_ratio, p.mu_compaction, p.mu_load, p.gas_speed, p.shrink_rate, p.damping,
                   p.seize_damping, p.relax_damping, p.dt_fraction, p.dt_fraction_compaction, p.skin, p.fire_jammed,
                   p.fire_dt_max, p.fire_unbalanced})
    if (!std::isfinite(x)) throw std::invalid_argument("compaction parameters must be finite");
  const Assembly gas = granular_gas(p);
  DemParams dp;
  dp.law = stiffness_scaled_law(p.kappa, p.p0, p.kt_ratio, p.mu_compaction);
  dp.damping = p.damping;
  // the relaxation runs at dt_fraction of the critical step (the loading's step), the damped
  // compaction and seizing at dt_fraction_compaction of it (dem/system.hpp: critical_time_step)
  double m_min = INFINITY;
  for (double m : gas.mass) m_min = std::min(m_min, m);
  const double t_crit = critical_time_step(dp.law.kn, dp.law.kt, m_min);
  dp.dt_fraction = p.dt_fraction;
  if (p.dt_fraction_compaction != p.dt_fraction) dp.dt = p.dt_fraction_compaction * t_crit;
  dp.skin = p.skin;
  DemSystem s(gas, dp);
  CompactionResult res;
  res.dt_compaction = s.dt();
  res.dt = p.dt_fraction_compaction != p.dt_fraction ? p.dt_fraction * t_crit : s.dt();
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
  bool fire_on = false;  // FIRE runs the rest of stage 2
  auto report = [&](int stage) {
    if (!progress || (s.step_count() % 10000 != 0 && stage == reported)) return;
    reported = stage;
    progress({stage, s.step_count(), s.void_ratio(), s.mean_stress() / p.p0, s.unbalanced_force(), s.kinetic_energy(),
              fire_on});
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
  // unbalanced-force ratio below seize_unbalanced. With fire_jammed > 0 (frictionless only),
  // FIRE takes over once the assembly is jammed, kinetic < fire_jammed x elastic energy: from
  // there on the damped dynamics only drains the vibrations of a solid towards the nearest
  // mechanical equilibrium, which FIRE finds in far fewer steps.
  s.set_damping(p.seize_damping);
  std::optional<FireMinimiser> fire;
  for (;;) {
    barostat.apply(s);
    if (fire) fire->step();
    else s.step();
    report(2);
    if (s.step_count() % p.check_every == 0) {
      check_state("seizing");
      if (std::abs(s.mean_stress() / p.p0 - 1) < p.seize_tolerance &&
          s.unbalanced_force() < (fire ? p.fire_unbalanced : p.seize_unbalanced))
        break;
      if (p.fire_jammed > 0 && !fire && s.kinetic_energy() < p.fire_jammed * s.elastic_energy()) {
        res.steps_damped = s.step_count();
        res.void_ratio_jammed = s.void_ratio();
        FireParams fp;
        fp.dt_max = std::max(p.fire_dt_max * t_crit, s.dt());
        fire.emplace(s, fp);
        fire_on = true;
      }
    }
  }
  res.steps_compaction = s.step_count();
  if (!fire) res.steps_damped = res.steps_compaction;
  res.void_ratio_seized = s.void_ratio();
  res.coordination_seized = geometry::coordination(s.size(), s.contacts());
  res.unbalanced_seized = s.unbalanced_force();
  s.set_time_step(res.dt);
  fire_on = false;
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
  res.time = s.time();
  return res;
}

}  // namespace gran::dem

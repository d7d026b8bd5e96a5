// Probe of the compaction protocol: e against mu_c and protocol parameters (bench helper).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dem/compaction.hpp"

int main(int argc, char** argv) {
  gran::dem::CompactionParams p;
  bool trace = false;  // "trace 1": one line per 10,000 steps (stage, e, p/p0, unbalanced, kinetic energy)
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string o = argv[k];
    const double v = std::atof(argv[k + 1]);
    if (o == "mu") p.mu_compaction = v;
    else if (o == "rate") p.shrink_rate = v;
    else if (o == "damp") p.damping = v;
    else if (o == "sdamp") p.seize_damping = v;
    else if (o == "speed") p.gas_speed = v;
    else if (o == "seed") p.seed = static_cast<std::uint64_t>(v);
    else if (o == "kappa") p.kappa = v;
    else if (o == "frac") p.gas_fraction = v;
    else if (o == "trace") trace = v != 0;
    else if (o == "dtf") p.dt_fraction = v;
    else if (o == "cdtf") p.dt_fraction_compaction = v;
    else if (o == "fire") p.fire_jammed = v;
    else if (o == "firedt") p.fire_dt_max = v;
    else if (o == "fireub") p.fire_unbalanced = v;
    else if (o == "n") { p.n_small = static_cast<int>(v * 468 / 676); p.n_large = static_cast<int>(v) - p.n_small; }
    else { std::fprintf(stderr, "unknown %s\n", o.c_str()); return 2; }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = gran::dem::compact(p, [&](const gran::dem::CompactionProgress& g) {
    if (trace)
      std::printf("stage %d step %ld e=%.5f p/p0=%.4f unbalanced=%.3e kinetic=%.3e\n", g.stage, g.step,
                  g.void_ratio, g.p_over_p0, g.unbalanced, g.kinetic_energy);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("mu_c=%.2f rate=%.1e damp=%.3g/%.3g speed=%.2g seed=%llu kappa=%.0e  e_jammed=%.5f e_seized=%.5f e=%.5f Z_seized=%.3f Z=%.3f p/p0=%.4f ub=%.1e steps=%ld+%ld (damped %ld) wall=%.1fs (%.0f steps/s)\n",
              p.mu_compaction, p.shrink_rate, p.damping, p.seize_damping, p.gas_speed, (unsigned long long)p.seed, p.kappa,
              r.void_ratio_jammed, r.void_ratio_seized, r.void_ratio, r.coordination_seized, r.coordination, r.p_over_p0, r.unbalanced,
              r.steps_compaction, r.steps_relaxation, r.steps_damped, wall,
              (r.steps_compaction + r.steps_relaxation) / wall);
  return 0;
}

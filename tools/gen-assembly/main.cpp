// gen-assembly: a periodic bi-disperse disk assembly, compacted from a granular gas to p0
// (study.md section 1). parse -> gran::dem::compact -> write one H5MD frame.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "dem/compaction.hpp"
#include "formats/h5md.hpp"
#include "formats/lammps_data.hpp"
#include "geometry/bulk.hpp"

int main(int argc, char** argv) {
  using gran::cli::Integer;
  using gran::cli::Real;
  using gran::cli::kOpenLow;
  std::string preset = "dense", out, lammps_out, author;
  gran::dem::CompactionParams p;
  double mu_c = -1;
  int n_total = -1, n_small = -1, n_large = -1;
  unsigned long long seed = 1;
  CLI::Option* opt_damp = nullptr;
  CLI::Option* opt_rate = nullptr;
  CLI::Option* opt_speed = nullptr;
  CLI::Option* opt_cdt = nullptr;
  CLI::Option* opt_fire = nullptr;
  return gran::cli::run(
      argc, argv, "gen-assembly",
      "Periodic bi-disperse disk assembly: a sparse granular gas compacted isotropically by a "
      "barostat on the contact mean stress until it seizes at p0 with compaction friction mu_c, "
      "then friction mu = 0.5 and relaxation to equilibrium at p0 (ends when the unbalanced-force ratio "
      "mean|net force|/mean|contact force| < 1e-3 and |p/p0-1| < 2e-3). Presets: dense = mu_c 0.0 "
      "(mu_c 0.2 gives e = 0.21-0.24 and mu_c 0.1 gives 0.197-0.205 depending on the protocol, above the study's 0.175: see the README table), hot gas "
      "(rms speed 2) shrunk at 1e-2/time, damped 0.003/time, 0.02/time once p reaches p0, these damped stages at time step 0.2 t_crit; "
      "once jammed (kinetic < elastic energy) FIRE energy minimisation (Bitzek et al. 2006) to an unbalanced ratio 1e-4 replaces the "
      "damped seizing; loose = mu_c 0.5, shrunk at 1e-3/time, gas damping 0.04/time, 0.1 t_crit, no FIRE. Units: d_small = 1, rho = 1, p0 = 1.",
      [&](CLI::App& app) {
        app.add_option("--preset", preset, "dense or loose")->check(CLI::IsMember({"dense", "loose"}));
        app.add_option("--mu-compaction", mu_c, "compaction friction mu_c (overrides the preset)")
            ->check(Real(0, 1e6));
        app.add_option("--mu", p.mu_load, "friction for loading and the final relaxation")
            ->check(Real(0, 1e6))->default_val(0.5);
        app.add_option("-n,--count", n_total, "total disks, split 468:208 (default 676)")->check(Integer(2, 100000000));
        app.add_option("--count-small", n_small, "number of small disks (default 468)")->check(Integer(0, 100000000));
        app.add_option("--count-large", n_large, "number of large disks (default 208)")->check(Integer(0, 100000000));
        app.add_option("--d-small", p.d_small, "small diameter (d_large / d_small within [0.01, 100])")
            ->check(Real(1e-3, 1e3))->default_val(1.0);
        app.add_option("--d-large", p.d_large, "large diameter")->check(Real(1e-3, 1e3))->default_val(1.5);
        app.add_option("--seed", seed, "random seed (gas positions and velocities), 0 .. 2^63-1")->check(gran::cli::Seed())->default_val(1);
        app.add_option("--kappa", p.kappa, "normal stiffness kn / p0 (2D)")->check(Real(0, 1e9, kOpenLow))->default_val(1e4);
        app.add_option("--kt-ratio", p.kt_ratio, "kt / kn")->check(Real(0, 100))->default_val(1.0);
        app.add_option("--author", author, "H5MD author of the file (/h5md/author@name)");
        app.add_option("--p0", p.p0, "target mean stress")->check(Real(0, 1e6, kOpenLow))->default_val(1.0);
        opt_rate = app.add_option("--shrink-rate", p.shrink_rate, "max isotropic strain rate of the barostat, 1/time (preset: dense 1e-2, loose 1e-3)")
                       ->check(Real(0, 1, kOpenLow))->default_str("preset");
        opt_damp = app.add_option("--damping", p.damping, "viscous damping of fluctuations during compaction, 1/time (preset: dense 0.003, loose 0.04)")
                       ->check(Real(0, 1e3))->default_str("preset");
        app.add_option("--gas-fraction", p.gas_fraction, "solid fraction of the initial gas")
            ->check(Real(0, 0.5, gran::cli::kOpen))->default_val(0.4);
        opt_speed = app.add_option("--gas-speed", p.gas_speed, "rms velocity per component of the gas (preset: dense 2, loose 1)")
                        ->check(Real(0, 1e3))->default_str("preset");
        app.add_option("--dt-fraction", p.dt_fraction, "time step / critical step of the final relaxation (and of the loading)")->check(Real(1e-4, 0.5))->default_val(0.1);
        opt_cdt = app.add_option("--dt-fraction-compaction", p.dt_fraction_compaction,
                                 "time step / critical step of the damped compaction and seizing (preset: dense 0.2, loose 0.1)")
                      ->check(Real(1e-4, 0.5))->default_str("preset");
        opt_fire = app.add_option("--fire-jammed", p.fire_jammed,
                                  "FIRE minimisation replaces the damped seizing once kinetic < RATIO x elastic energy; 0 = off "
                                  "(preset: dense 1, loose 0; needs mu_c = 0, off by default when --mu-compaction > 0)")
                       ->check(Real(0, 1e6))->default_str("preset");
        app.add_option("--relax-unbalanced", p.relax_unbalanced, "unbalanced-force ratio ending the relaxation")
            ->check(Real(0, 1, kOpenLow))->default_val(1e-3);
        app.add_option("--max-steps", p.max_steps, "give up after this many steps")
            ->check(Integer(1, 1'000'000'000'000))->default_val(20000000);
        app.add_option("-o,--output", out, "assembly file (H5MD) to write")->required()->group(gran::cli::kOutputGroup);
        app.add_option("--lammps-data", lammps_out,
                       "also write the assembly as a LAMMPS data file (atom_style sphere, 2D; LAMMPS 2D density convention)")
            ->group(gran::cli::kOutputGroup);
      },
      [&](gran::cli::Context& ctx) {
        ctx.add_output(out, gran::cli::Context::Format::kHdf5);
        if (!lammps_out.empty()) ctx.add_output(lammps_out);
        // preset first, explicit options over it
        const gran::dem::CompactionParams base = gran::dem::compaction_preset(preset);
        const double kappa = p.kappa, kt = p.kt_ratio, p0 = p.p0, mu = p.mu_load, ds = p.d_small,
                     dl = p.d_large, frac = p.gas_fraction, speed = p.gas_speed, dtf = p.dt_fraction,
                     ru = p.relax_unbalanced;
        const long maxs = p.max_steps;
        const double rate = p.shrink_rate, damp = p.damping, cdt = p.dt_fraction_compaction, fire = p.fire_jammed;
        gran::dem::CompactionParams q = base;
        q.kappa = kappa; q.kt_ratio = kt; q.p0 = p0; q.mu_load = mu; q.d_small = ds; q.d_large = dl;
        q.gas_fraction = frac;
        q.dt_fraction = dtf;
        q.relax_unbalanced = ru;
        if (*opt_speed) q.gas_speed = speed;
        q.max_steps = maxs;
        if (*opt_rate) q.shrink_rate = rate;
        if (*opt_damp) q.damping = damp;
        if (mu_c >= 0) q.mu_compaction = mu_c;
        if (*opt_cdt) q.dt_fraction_compaction = cdt;
        if (q.mu_compaction > 0 && !*opt_fire) q.fire_jammed = 0;  // FIRE minimises only without friction
        if (*opt_fire) q.fire_jammed = fire;
        if (q.fire_jammed > 0 && q.mu_compaction > 0)
          throw gran::UsageError("--fire-jammed > 0 needs --mu-compaction 0 (FIRE minimises the energy only without friction)");
        if (n_total >= 0 && (n_small >= 0 || n_large >= 0))
          throw gran::UsageError("give either -n/--count or --count-small/--count-large, not both");
        if (n_total >= 0) {
          q.n_small = static_cast<int>(std::lround(n_total * 468.0 / 676.0));
          q.n_large = n_total - q.n_small;
        }
        if (n_small >= 0) q.n_small = n_small;
        if (n_large >= 0) q.n_large = n_large;
        if (q.n_small + q.n_large < 2) throw gran::UsageError("need at least 2 disks (N < 2)");
        if (!(q.d_small > 0) || !(q.d_large > 0)) throw gran::UsageError("diameters must be > 0");
        if (!(q.d_large / q.d_small >= 0.01 && q.d_large / q.d_small <= 100))
          throw gran::UsageError("--d-large / --d-small = " + gran::cli::format_number(q.d_large / q.d_small) +
                                      " is not in [0.01, 100]");
        if (!(q.gas_fraction > 0 && q.gas_fraction < 0.5))
          throw gran::UsageError("--gas-fraction must be in (0, 0.5)");
        q.seed = seed;
        ctx.set_seed(seed);
        // Progress of the three phases (dem/compaction.hpp). They end on criteria, not after a
        // known number of steps, so the percent says how far the criterion is: compaction, p/p0
        // of its end value 1 - seize_tolerance; seizing and relaxation, the unbalanced-force ratio
        // u between its peak so far in the phase and the phase's tolerance, on a log scale (u
        // decays about exponentially once the packing is seized). A new peak resets it to 0 and
        // the rate of the ETA counts from there: an estimate, as the phase's length is unknown.
        const char* const phase_name[] = {"", "compaction", "seizing", "relaxation"};
        int phase = 1;
        double peak = 0;
        ctx.meter().stage(phase_name[1], 1);
        auto prog = [&](const gran::dem::CompactionProgress& g) {
          if (g.stage != phase) {
            ctx.meter().finish("step " + std::to_string(g.step));
            phase = std::clamp(g.stage, 1, 3);
            peak = 0;
            ctx.meter().stage(phase_name[phase], 1);
          }
          const double tol = phase == 2 ? (g.fire ? q.fire_unbalanced : q.seize_unbalanced) : q.relax_unbalanced;
          double fraction = g.p_over_p0 / (1 - q.seize_tolerance);
          if (phase > 1) {
            if (g.unbalanced >= peak) {
              peak = g.unbalanced;
              ctx.meter().restart_rate(0);
            }
            fraction = peak > tol && g.unbalanced > 0 ? std::log(peak / g.unbalanced) / std::log(peak / tol) : 1.0;
          }
          fraction = std::clamp(fraction, 0.0, 1.0);
          std::ostringstream os;
          os.precision(4);
          os << "step " << g.step << " e=" << g.void_ratio << " p/p0=" << g.p_over_p0 << " unbalanced=" << g.unbalanced;
          if (phase > 1) os << " (to " << tol << (g.fire ? ", FIRE" : "") << ")";
          ctx.meter().update(fraction, os.str());
        };
        gran::dem::CompactionResult r;
        try {
          r = gran::dem::compact(q, prog);
        } catch (const std::invalid_argument& e) {
          throw gran::UsageError(e.what());
        } catch (const std::runtime_error& e) {
          throw gran::DataError(out, std::string("compaction failed: ") + e.what());
        }
        ctx.meter().finish("step " + std::to_string(r.steps_compaction + r.steps_relaxation));

        gran::h5md::Trajectory t;
        gran::Snapshot s;
        s.step = r.steps_compaction + r.steps_relaxation;
        s.time = r.time;
        s.phase = gran::kPreparation;
        s.assembly = r.assembly;
        s.contacts = r.contacts;
        s.stress = r.stress;
        t.frames.push_back(s);
        gran::BulkSample b;
        b.step = s.step;
        b.time = s.time;
        b.stress = r.stress;
        b.edges = gran::Vec2(r.assembly.cell.H(0, 0), r.assembly.cell.H(1, 1));
        b.void_ratio = r.void_ratio;
        b.coordination = r.coordination;
        b.fabric = gran::geometry::satake_fabric(r.assembly, r.contacts);
        b.unbalanced_force = r.unbalanced;
        b.servo_error = r.p_over_p0 - 1;
        t.series.push_back(b);
        auto& x = ctx.extra_parameters();
        x["preset"] = preset;
        x["mu_compaction"] = q.mu_compaction;
        x["shrink_rate"] = q.shrink_rate;
        x["gas_speed"] = q.gas_speed;
        x["gas_fraction"] = q.gas_fraction;
        x["damping_compaction"] = q.damping;
        x["damping_seize"] = q.seize_damping;
        x["damping_relax"] = q.relax_damping;
        x["seize_tolerance"] = q.seize_tolerance;
        x["seize_unbalanced"] = q.seize_unbalanced;
        x["relax_tolerance"] = q.relax_tolerance;
        x["count_small"] = q.n_small;
        x["count_large"] = q.n_large;
        x["kn"] = r.dem.law.kn;
        x["kt"] = r.dem.law.kt;
        x["dt"] = r.dt;
        x["dt_compaction"] = r.dt_compaction;
        x["fire_jammed"] = q.fire_jammed;
        if (q.fire_jammed > 0) {
          x["fire_dt_max_fraction"] = q.fire_dt_max;
          x["fire_unbalanced"] = q.fire_unbalanced;
          x["steps_damped"] = r.steps_damped;
          x["void_ratio_jammed"] = r.void_ratio_jammed;
        }
        x["coordination_seized"] = r.coordination_seized;
        x["skin"] = r.dem.skin;
        x["barostat"] = "l = clamp(shrink_rate*(p/p0-1), -shrink_rate, shrink_rate), L = l I, contact stress only";
        x["void_ratio_seized"] = r.void_ratio_seized;
        x["void_ratio"] = r.void_ratio;
        x["steps_compaction"] = r.steps_compaction;
        x["steps_relaxation"] = r.steps_relaxation;
        x["unbalanced_force"] = r.unbalanced;
        x["coordination"] = r.coordination;
        t.parameters["gen-assembly"] = ctx.options();
        for (auto it = x.begin(); it != x.end(); ++it) t.parameters["gen-assembly"][it.key()] = it.value();
        t.provenance = ctx.provenance();
        t.author = author;
        gran::h5md::write_trajectory(out, t, "gen-assembly");
        if (!lammps_out.empty())
          gran::lammps::write_data(lammps_out, r.assembly, "gen-assembly --preset " + preset + " --seed " + std::to_string(seed));
        std::ostringstream os;
        os.precision(5);
        os << "wrote " << out << ": N=" << r.assembly.size() << " e=" << r.void_ratio
           << " (seized " << r.void_ratio_seized << ") Z=" << r.coordination << " p/p0=" << r.p_over_p0
           << " unbalanced=" << r.unbalanced << " steps=" << s.step;
        if (q.fire_jammed > 0 && r.steps_damped < r.steps_compaction)
          os << " (damped " << r.steps_damped << ", FIRE " << r.steps_compaction - r.steps_damped << ", relaxation "
             << r.steps_relaxation << ")";
        ctx.progress(os.str());
        return 0;
      });
}

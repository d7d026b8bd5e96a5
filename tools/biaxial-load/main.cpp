// biaxial-load: quasi-static biaxial compression at constant mean stress and its reversal
// (study.md section 2). parse -> read assembly -> gran::dem::BiaxialRun (checkpointed) -> write
// one H5MD trajectory + XDMF sidecar.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>

#include "cli/runner.hpp"
#include "dem/biaxial.hpp"
#include "io/atomic_file.hpp"
#include "io/h5md.hpp"
#include "io/lammps_data.hpp"

namespace {

constexpr char kMagic[8] = {'G', 'R', 'B', 'X', 'C', 'K', 'P', '1'};

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// checkpoint = magic | u64 len | options JSON | u64 len | provenance JSON | BiaxialRun bytes
void write_checkpoint(const std::string& path, const nlohmann::json& opts, const nlohmann::json& prov,
                      const gran::dem::BiaxialRun& run) {
  std::vector<char> b(kMagic, kMagic + 8);
  auto put_str = [&](const std::string& s) {
    const std::uint64_t n = s.size();
    const char* p = reinterpret_cast<const char*>(&n);
    b.insert(b.end(), p, p + 8);
    b.insert(b.end(), s.begin(), s.end());
  };
  put_str(opts.dump());
  put_str(prov.dump());
  run.serialize(b);
  gran::io::write_text_atomic(path, std::string(b.begin(), b.end()));
}

void read_checkpoint(const std::string& path, nlohmann::json& opts, nlohmann::json& prov,
                     gran::dem::BiaxialRun& run) {
  const std::string s = gran::io::read_text(path);
  std::vector<char> b(s.begin(), s.end());
  if (b.size() < 8 || !std::equal(kMagic, kMagic + 8, b.begin()))
    throw gran::cli::DataError(path, "not a biaxial-load checkpoint");
  std::size_t off = 8;
  auto get_str = [&]() {
    std::uint64_t n = 0;
    if (off + 8 > b.size()) throw gran::cli::DataError(path, "checkpoint truncated");
    std::memcpy(&n, b.data() + off, 8);
    off += 8;
    if (n > b.size() - off) throw gran::cli::DataError(path, "checkpoint truncated");
    std::string r(b.data() + off, n);
    off += n;
    return r;
  };
  try {
    opts = nlohmann::json::parse(get_str());
    prov = nlohmann::json::parse(get_str());
    run.deserialize(b, off);
  } catch (const gran::cli::DataError&) {
    throw;
  } catch (const std::exception& e) {
    throw gran::cli::DataError(path, std::string("corrupt checkpoint: ") + e.what());
  }
}

std::vector<double> percent_to_strain(const std::vector<double>& v) {
  std::vector<double> r;
  for (double x : v) r.push_back(x / 100.0);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string in, out;
  gran::dem::BiaxialParams p;
  double eps_max_pct = 30, eps_end_pct = 1, ckpt_minutes = 5;
  bool no_reverse = false, resume = false;
  std::vector<double> snaps_f, snaps_r;
  CLI::Option* opt_kappa = nullptr;
  return gran::cli::run(
      argc, argv, "biaxial-load",
      "Quasi-static biaxial compression of a periodic assembly at constant mean stress, then "
      "reversal. Width at constant d(eps11)/dt = I sqrt(p0/rho)/d_mean (compression positive); "
      "height servo on the mean CONTACT stress p = (s11+s22)/2: L22 = -L11 + alpha (p/p0 - 1) / (kappa dt), kappa = kn/p0 (stiffness-scaled, as a PFC wall servo). "
      "Snapshots (full state + movements over d_eps) and a bulk series go to one H5MD "
      "trajectory with an XDMF sidecar; a checkpoint (<output>.ckpt) is written every few minutes "
      "and at phase ends, SIGINT/SIGTERM write it and exit 1; --resume continues exactly.",
      [&](CLI::App& app) {
        app.add_option("input", in, "assembly: H5MD from gen-assembly (last frame used) or a LAMMPS data file (*.data)")->required();
        app.add_option("-o,--output", out, "trajectory (H5MD) to write; sidecar <output>.xdmf")->required();
        app.add_option("-I,--inertial-number", p.inertial_number, "inertial number I of the width strain rate")
            ->check(CLI::Range(1e-7, 1.0))->default_val(1e-3);
        opt_kappa = app.add_option("--kappa", p.kappa, "kn / p0 (default: the assembly's, else 1e4)")
                        ->check(CLI::PositiveNumber);
        app.add_option("--kt-ratio", p.kt_ratio, "kt / kn")->check(CLI::NonNegativeNumber)->default_val(1.0);
        app.add_option("--mu", p.mu, "friction coefficient")->check(CLI::NonNegativeNumber)->default_val(0.5);
        app.add_option("--p0", p.p0, "mean stress held by the servo")->check(CLI::PositiveNumber)->default_val(1.0);
        app.add_option("--servo-alpha", p.servo_alpha, "servo gain alpha: L22 = -L11 + alpha (p/p0 - 1) / (kappa dt)")->check(CLI::PositiveNumber)->default_val(1.0);
        app.add_option("--damping", p.damping, "viscous damping of fluctuating velocities, 1/time")
            ->check(CLI::NonNegativeNumber)->default_val(0.1);
        app.add_option("--normal-damping-ratio", p.normal_damping_ratio, "normal dashpot, fraction of critical")
            ->check(CLI::Range(0.0, 1.0))->default_val(0.0);
        app.add_option("--dt-fraction", p.dt_fraction, "time step / critical step")->check(CLI::Range(1e-4, 0.5))->default_val(0.1);
        app.add_option("--skin", p.skin, "Verlet list skin, d_small units (speed only: the list is exact at any skin)")
            ->check(CLI::Range(1e-3, 1.0))->default_val(p.skin);
        app.add_option("--eps-max", eps_max_pct, "eps11 at the end of the forward phase, percent")
            ->check(CLI::Range(0.001, 90.0))->default_val(30.0);
        app.add_option("--eps-end", eps_end_pct, "eps11 at the end of the reverse phase, percent")->default_val(1.0);
        app.add_flag("--no-reverse", no_reverse, "stop after the forward phase");
        app.add_option("--snapshots-forward", snaps_f, "snapshot strains of the forward phase, percent (default: study's 22)")
            ->delimiter(',');
        app.add_option("--snapshots-reverse", snaps_r, "snapshot strains of the reverse phase, percent (default: study's 21)")
            ->delimiter(',');
        app.add_option("--movement-increment", p.movement_increment, "d_eps of the movements (0 = none)")
            ->check(CLI::NonNegativeNumber)->default_val(1e-4);
        app.add_option("--series-every", p.series_every, "steps between bulk samples")->check(CLI::PositiveNumber)->default_val(1000);
        app.add_option("--max-overlap", p.max_overlap, "guard: overlap / smaller radius")->check(CLI::PositiveNumber)->default_val(0.25);
        app.add_option("--checkpoint-minutes", ckpt_minutes, "wall-time minutes between checkpoints")
            ->check(CLI::PositiveNumber)->default_val(5.0);
        app.add_flag("--resume", resume, "continue from <output>.ckpt if present");
      },
      [&](gran::cli::Context& ctx) {
        const std::string ckpt = out + ".ckpt";
        ctx.add_input(in);
        ctx.enable_graceful_interrupt();
        nlohmann::json opts = ctx.options();
        opts.erase("resume");
        opts.erase("checkpoint-minutes");
        nlohmann::json prov;
        gran::dem::BiaxialRun run;
        if (resume && exists(ckpt)) {
          nlohmann::json old_opts;
          read_checkpoint(ckpt, old_opts, prov, run);
          if (!*opt_kappa && old_opts.contains("kappa")) opts["kappa"] = old_opts["kappa"];  // resolved then
          if (old_opts != opts)
            throw gran::cli::UsageError("options differ from those of the checkpoint " + ckpt +
                                        " (remove it to start afresh)");
          ctx.progress("resuming from " + ckpt + " at step " + std::to_string(run.step()));
        } else {
          gran::io::Trajectory a;
          if (in.size() > 5 && in.compare(in.size() - 5, 5, ".data") == 0) {
            // LAMMPS data file (atom_style sphere, 2D): no contact history, LAMMPS's 2D density quirk
            // handled by the reader
            a.frames.emplace_back();
            a.frames.back().assembly = gran::io::read_lammps_data(in);
          } else {
            a = gran::io::read_frame(in, -1);
          }
          if (a.frames.empty()) throw gran::cli::DataError(in, "no frame in the assembly file");
          const gran::Snapshot& s = a.frames.back();
          if (!*opt_kappa) {
            p.kappa = 1e4;
            if (a.parameters.contains("gen-assembly") && a.parameters["gen-assembly"].contains("kappa") &&
                a.parameters["gen-assembly"]["kappa"].is_number())
              p.kappa = a.parameters["gen-assembly"]["kappa"].get<double>();
          }
          p.eps_max = eps_max_pct / 100;
          p.eps_end = eps_end_pct / 100;
          p.reverse = !no_reverse;
          if (!snaps_f.empty()) p.snapshots_forward = percent_to_strain(snaps_f);
          if (!snaps_r.empty()) p.snapshots_reverse = percent_to_strain(snaps_r);
          if (p.reverse && !(p.eps_end < p.eps_max)) throw gran::cli::UsageError("--eps-end must be below --eps-max");
          try {
            run = gran::dem::BiaxialRun(s.assembly, s.contacts, p);
          } catch (const std::invalid_argument& e) {
            throw gran::cli::DataError(in, e.what());
          }
          opts["kappa"] = p.kappa;
          prov = ctx.provenance();
        }
        const auto t0 = std::chrono::steady_clock::now();
        auto last_ckpt = t0;
        const long s0 = run.step();
        const long total = run.total_steps_estimate();
        int last_phase = run.phase();
        while (!run.finished()) {
          try {
            run.advance(2000);
          } catch (const std::runtime_error& e) {
            throw gran::cli::DataError(in, std::string("loading stopped: ") + e.what());
          }
          const auto now = std::chrono::steady_clock::now();
          const double wall = std::chrono::duration<double>(now - t0).count();
          const double sps = wall > 0 ? static_cast<double>(run.step() - s0) / wall : 0.0;
          {
            std::ostringstream os;
            os.precision(4);
            os << (run.phase() == gran::kForward ? "forward" : run.phase() == gran::kReverse ? "reverse" : "done")
               << " eps11=" << 100 * run.eps11() << "% q/p=" << run.q_over_p()
               << " p/p0-1=" << run.p_over_p0() - 1 << " steps/s=" << static_cast<long>(sps)
               << " ETA=" << (sps > 0 ? static_cast<long>((total - run.step()) / sps) : 0) << "s";
            ctx.status(os.str());
          }
          const bool phase_end = run.phase() != last_phase;
          last_phase = run.phase();
          if (gran::cli::interrupt_requested()) {
            ctx.end_status();
            write_checkpoint(ckpt, opts, prov, run);
            throw gran::cli::DataError(out, "interrupted by signal " + std::to_string(gran::cli::interrupt_signal()) +
                                                "; checkpoint written to " + ckpt + " (rerun with --resume)");
          }
          if (!run.finished() &&
              (phase_end || std::chrono::duration<double>(now - last_ckpt).count() > 60.0 * ckpt_minutes)) {
            write_checkpoint(ckpt, opts, prov, run);
            last_ckpt = now;
          }
        }
        ctx.end_status();
        gran::io::Trajectory t;
        t.frames = run.frames();
        t.series = run.series();
        nlohmann::json par = opts;
        const auto& sf = run.servo_stats(gran::kForward);
        const auto& sr = run.servo_stats(gran::kReverse);
        const auto& sys = run.system();
        par["strain_rate"] = run.rate();
        par["dt"] = run.dt();
        par["kn"] = sys.params().law.kn;
        par["kt"] = sys.params().law.kt;
        par["skin"] = sys.params().skin;
        par["initial_edges"] = {run.initial_edges()[0], run.initial_edges()[1]};
        par["servo_law"] = "L22 = -L11 + G*rate*(p/p0 - 1), p = mean contact stress (no kinetic part)";
        par["servo_error_forward"] = {{"mean_abs", sf.mean_abs()}, {"max_abs", sf.max_abs}, {"steps", sf.count}};
        par["servo_error_reverse"] = {{"mean_abs", sr.mean_abs()}, {"max_abs", sr.max_abs}, {"steps", sr.count}};
        par["steps"] = run.step();
        par["presettle_steps"] = run.presettle_steps();
        par["presettle"] = "isotropic barostat to |p/p0-1| < 2e-3 and unbalanced < 1e-3 with this contact law before loading (skipped when already so)";
        par["guards"] = {{"max_overlap_over_radius", run.params().max_overlap},
                         {"ke_per_particle_over_p0_d2", run.params().ke_limit},
                         {"servo_runaway_abs", run.params().servo_runaway}};
        t.parameters["biaxial-load"] = par;
        t.provenance = prov;
        gran::io::write_trajectory(out, t, "biaxial-load");
        gran::io::write_xdmf(out + ".xdmf", out, t);
        std::remove(ckpt.c_str());
        std::ostringstream os;
        os.precision(4);
        os << "wrote " << out << " (" << t.frames.size() << " snapshots, " << t.series.size()
           << " samples); |p/p0-1| forward mean " << sf.mean_abs() << " max " << sf.max_abs << ", reverse mean "
           << sr.mean_abs() << " max " << sr.max_abs;
        ctx.progress(os.str());
        return 0;
      });
}

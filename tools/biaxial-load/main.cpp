// biaxial-load: quasi-static biaxial compression at constant mean stress and its reversal
// (study.md section 2). parse -> read assembly -> gran::dem::BiaxialRun (checkpointed) -> write
// one H5MD trajectory + two XDMF sidecars (time and strain axes).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>
#include <utility>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "dem/biaxial.hpp"
#include "formats/checkpoint.hpp"
#include "formats/h5md.hpp"
#include "formats/lammps_data.hpp"
#include "io/h5.hpp"
#include "io/sha256.hpp"

namespace {

namespace checkpoint = gran::biaxial_checkpoint;

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::vector<double> percent_to_strain(const std::vector<double>& v) {
  std::vector<double> r;
  for (double x : v) r.push_back(x / 100.0);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  using gran::cli::Integer;
  using gran::cli::Real;
  using gran::cli::kOpenLow;
  std::string in, out;
  gran::dem::BiaxialParams p;
  double eps_max_pct = 30, eps_end_pct = 1, ckpt_minutes = 5, slow_strain_pct = 0;
  bool no_reverse = false, resume = false, restart = false;
  std::string author;
  std::vector<double> snaps_f, snaps_r;
  CLI::Option* opt_kappa = nullptr;
  return gran::cli::run(
      argc, argv, "biaxial-load",
      "Quasi-static biaxial compression of a periodic assembly at constant mean stress, then "
      "reversal. Width at constant d(eps11)/dt = I sqrt(p0/rho)/d_mean (compression positive); "
      "height servo on the mean CONTACT stress p = (s11+s22)/2: L22 = -L11 + alpha (p/p0 - 1) / (kappa dt), kappa = kn/p0 (stiffness-scaled, as a PFC wall servo). "
      "Snapshots (full state + movements over d_eps) and a bulk series go to one H5MD "
      "trajectory with an XDMF sidecar; a checkpoint (<output>.ckpt) is written every few minutes "
      "and at phase ends, SIGINT/SIGTERM write it and exit 1; --resume continues exactly. "
      "A checkpoint resumes only its own run: same input file (SHA-256), same resolved options, "
      "same toolkit version, intact checksum; otherwise --resume refuses, naming what differs, and "
      "--restart discards it. Guards (non-finite state, overlap, kinetic energy, servo runaway) "
      "are checked every 100 steps, at every snapshot and at each phase end.",
      [&](CLI::App& app) {
        app.add_option("input", in, "assembly: H5MD from gen-assembly (last frame used) or a LAMMPS data file (atom_style "
                                    "sphere, 2D, any name: recognised by content, i.e. by the absence of the HDF5 signature)")->required();
        app.add_option("-o,--output", out, "trajectory (H5MD) to write; sidecars <output>.xdmf (time axis) and "
                                           "<output>.strain.xdmf (loading-path strain axis, percent)")->required()->group(gran::cli::kOutputGroup);
        app.add_option("--author", author, "H5MD author of the trajectory (/h5md/author@name; default: the input's)");
        app.add_option("-I,--inertial-number", p.inertial_number, "inertial number I of the width strain rate")
            ->check(Real(1e-7, 1.0))->default_val(1e-3);
        app.add_option("--slow-inertial-number", p.slow_inertial_number,
                       "rate schedule: inertial number over the last --slow-strain before every snapshot and through "
                       "its movement increment, -I elsewhere (0 = none; README, Speed against error of the micro-structure)")
            ->check(Real(0, 1.0))->default_val(0.0);
        app.add_option("--slow-strain", slow_strain_pct, "rate schedule: eps11 loaded at --slow-inertial-number before each snapshot, percent")
            ->check(Real(0, 90.0))->default_val(0.0);
        opt_kappa = app.add_option("--kappa", p.kappa, "kn / p0 (default: the assembly's, else 1e4)")
                        ->check(Real(0, 1e9, kOpenLow));
        app.add_option("--kt-ratio", p.kt_ratio, "kt / kn")->check(Real(0, 100))->default_val(1.0);
        app.add_option("--mu", p.mu, "friction coefficient")->check(Real(0, 1e6))->default_val(0.5);
        app.add_option("--p0", p.p0, "mean stress held by the servo")->check(Real(0, 1e6, kOpenLow))->default_val(1.0);
        app.add_option("--servo-alpha", p.servo_alpha, "servo gain alpha: L22 = -L11 + alpha (p/p0 - 1) / (kappa dt)")
            ->check(Real(0, 100, kOpenLow))->default_val(1.0);
        app.add_option("--damping", p.damping, "viscous damping of fluctuating velocities, 1/time")
            ->check(Real(0, 1e3))->default_val(0.1);
        app.add_option("--normal-damping-ratio", p.normal_damping_ratio, "normal dashpot, fraction of critical")
            ->check(Real(0.0, 1.0))->default_val(0.0);
        app.add_option("--dt-fraction", p.dt_fraction, "time step / critical step")->check(Real(1e-4, 0.5))->default_val(0.1);
        app.add_option("--skin", p.skin, "Verlet list skin, d_small units (speed only: the list is exact at any skin)")
            ->check(Real(1e-3, 1.0))->default_val(p.skin);
        app.add_option("--eps-max", eps_max_pct, "eps11 at the end of the forward phase, percent")
            ->check(Real(0.001, 90.0))->default_val(30.0);
        app.add_option("--eps-end", eps_end_pct, "eps11 at the end of the reverse phase, percent (below --eps-max)")
            ->check(Real(-90.0, 90.0))->default_val(1.0);
        app.add_flag("--no-reverse", no_reverse, "stop after the forward phase");
        app.add_option("--snapshots-forward", snaps_f,
                       "snapshot strains of the forward phase, percent, within [0, --eps-max] (default: study's 22)")
            ->delimiter(',')->check(Real(0.0, 90.0));
        app.add_option("--snapshots-reverse", snaps_r,
                       "snapshot strains of the reverse phase, percent, within [--eps-end, --eps-max] (default: study's 21)")
            ->delimiter(',')->check(Real(-90.0, 90.0));
        app.add_option("--movement-increment", p.movement_increment, "d_eps of the movements (0 = none)")
            ->check(Real(0, 0.1))->default_val(1e-4);
        app.add_option("--series-every", p.series_every, "steps between bulk samples")->check(Integer(1, 1'000'000'000))->default_val(1000);
        app.add_option("--max-overlap", p.max_overlap, "guard: overlap / smaller radius")->check(Real(0, 1, kOpenLow))->default_val(0.25);
        app.add_option("--checkpoint-minutes", ckpt_minutes, "wall-time minutes between checkpoints")
            ->check(Real(0, 1e6, kOpenLow))->default_val(5.0);
        auto* o_resume = app.add_flag("--resume", resume,
                                      "continue from <output>.ckpt if present; refused if it belongs to another input "
                                      "file (SHA-256), other options or another toolkit version, or is corrupt");
        app.add_flag("--restart", restart, "discard <output>.ckpt if present and start afresh")->excludes(o_resume);
      },
      [&](gran::cli::Context& ctx) {
        const std::string ckpt = out + ".ckpt";
        ctx.add_input(in);
        ctx.add_output(out, gran::cli::Context::Format::kHdf5);
        ctx.add_output(out + ".xdmf");
        ctx.add_output(out + ".strain.xdmf");
        ctx.enable_graceful_interrupt();
        nlohmann::json opts = ctx.options();
        opts.erase("resume");
        opts.erase("restart");
        opts.erase("checkpoint-minutes");
        // everything below is resolved exactly as a fresh start would, so that a resume can be
        // compared with the run it continues
        gran::h5md::Trajectory a;
        // by content, not by name (LAMMPS writes data.NAME): HDF5 signature, else LAMMPS data
        const bool lammps = !gran::io::is_hdf5(in);
        if (lammps) {
          // LAMMPS data file (atom_style sphere, 2D): no contact history, LAMMPS's 2D density quirk
          // handled by the reader
          a.frames.emplace_back();
          try {
            a.frames.back().assembly = gran::lammps::read_data(in);
          } catch (const gran::DataError& e) {
            if (!exists(in)) throw;
            const std::string why = e.what();
            throw gran::DataError(in, "not an HDF5 file, nor a LAMMPS data file (" +
                                               (why.rfind(in + ": ", 0) == 0 ? why.substr(in.size() + 2) : why) + ")");
          }
        } else {
          a = gran::h5md::read_frame(in, -1);
        }
        if (a.frames.empty()) throw gran::DataError(in, "no frame in the assembly file");
        if (!*opt_kappa) {
          p.kappa = 1e4;
          if (a.parameters.contains("gen-assembly") && a.parameters["gen-assembly"].contains("kappa") &&
              a.parameters["gen-assembly"]["kappa"].is_number())
            p.kappa = a.parameters["gen-assembly"]["kappa"].get<double>();
          if (!(p.kappa > 0 && p.kappa <= 1e9))
            throw gran::DataError(in, "gen-assembly kappa " + gran::cli::format_number(p.kappa) + " is not in (0, 1e9]: give --kappa");
        }
        if ((p.slow_inertial_number > 0) != (slow_strain_pct > 0))
          throw gran::UsageError("--slow-inertial-number and --slow-strain go together (a rate schedule needs both > 0)");
        if (p.slow_inertial_number > 0 && p.slow_inertial_number < 1e-7)
          throw gran::UsageError("--slow-inertial-number: " + gran::cli::format_number(p.slow_inertial_number) +
                                 " is below 1e-7 (the range of -I)");
        p.slow_strain = slow_strain_pct / 100;
        // without a schedule the recorded options stay those of a one-rate run (same bytes as before
        // the schedule existed)
        if (!(p.slow_inertial_number > 0)) {
          opts.erase("slow-inertial-number");
          opts.erase("slow-strain");
        }
        p.eps_max = eps_max_pct / 100;
        p.eps_end = eps_end_pct / 100;
        p.reverse = !no_reverse;
        if (p.reverse && !(p.eps_end < p.eps_max)) throw gran::UsageError("--eps-end must be below --eps-max");
        for (double e : snaps_f)
          if (e > eps_max_pct)
            throw gran::UsageError("--snapshots-forward: " + gran::cli::format_number(e) + " lies beyond --eps-max " +
                                        gran::cli::format_number(eps_max_pct) + " (never reached)");
        if (p.reverse)
          for (double e : snaps_r)
            if (e > eps_max_pct || e < eps_end_pct)
              throw gran::UsageError("--snapshots-reverse: " + gran::cli::format_number(e) + " lies outside [--eps-end " +
                                          gran::cli::format_number(eps_end_pct) + ", --eps-max " +
                                          gran::cli::format_number(eps_max_pct) + "] (never reached)");
        if (!snaps_f.empty()) p.snapshots_forward = percent_to_strain(snaps_f);
        if (!snaps_r.empty()) p.snapshots_reverse = percent_to_strain(snaps_r);
        opts["kappa"] = p.kappa;
        nlohmann::json bound = opts;  // paths out: the input is bound by content, the output by the checkpoint's path
        bound.erase("input");
        bound.erase("output");
        bound.erase("author");  // metadata, not physics
        const checkpoint::Binding binding{gran::toolkit_version(), gran::io::sha256_file(in), bound};

        nlohmann::json prov;
        gran::dem::BiaxialRun run;
        const bool have_ckpt = exists(ckpt);
        if (have_ckpt && !resume && !restart)
          throw gran::UsageError(ckpt + ": a checkpoint of an interrupted run exists: --resume continues it, "
                                      "--restart discards it");
        if (have_ckpt && resume) {
          checkpoint::Resumed r = checkpoint::read(ckpt, binding, in);
          run = std::move(r.run);
          prov = std::move(r.provenance);
          ctx.progress("resuming from " + ckpt + " at step " + std::to_string(run.step()));
        } else {
          if (have_ckpt) {  // --restart
            if (std::remove(ckpt.c_str()) != 0) throw gran::DataError(ckpt, "cannot remove the old checkpoint");
            ctx.progress("discarded " + ckpt + " (--restart)");
          }
          const gran::Snapshot& s = a.frames.back();
          try {
            run = gran::dem::BiaxialRun(s.assembly, s.contacts, p);
          } catch (const std::invalid_argument& e) {
            throw gran::DataError(in, e.what());
          }
          prov = ctx.provenance();
          // the pre-settling (DemSystem at p0 with this contact law) is part of the run: say so
          if (run.presettle_steps() > 0)
            ctx.progress("pre-settled " + std::to_string(run.presettle_steps()) + " steps at p0 before loading (" +
                         (lammps ? "LAMMPS data: no contact history" : "input not at p0 or not balanced with this contact law") +
                         "); recorded in /parameters/biaxial-load/presettle_steps");
          else
            ctx.progress("input already at p0 and balanced: no pre-settling");
        }
        if (run.input_overlaps().count > 0)  // a warning, not progress: printed even with -q
          std::cerr << "biaxial-load: warning: " << in << ": " << run.input_overlaps().count
                    << " pair(s) of disks overlap by more than --max-overlap " << gran::cli::format_number(p.max_overlap)
                    << " of the smaller radius, the deepest by " << gran::cli::format_number(run.input_overlaps().worst)
                    << " (near 2 or more: nearly coincident disks); the pre-settling pushes them apart before loading\n";
        auto last_ckpt = std::chrono::steady_clock::now();
        // progress: strain done of each phase's path (forward 0 -> eps-max, reverse eps-max -> eps-end)
        // under a rate schedule, work is not proportional to strain: the phase's progress is then
        // its fraction of the steps (the slow stretches cost I / I_slow times more per strain)
        const bool scheduled = run.slow_rate() > 0;
        auto strain_done = [&] {
          return std::max(0.0, run.phase() == gran::kReverse ? eps_max_pct - 100 * run.eps11() : 100 * run.eps11());
        };
        double phase_steps = 0;  // the open phase's steps, from its start (schedule only)
        auto done = [&] {
          if (!scheduled) return strain_done();
          const double left = run.steps_to_phase_end(run.eps11(), run.phase());
          return phase_steps > 0 ? std::clamp(1 - left / phase_steps, 0.0, 1.0) : 0.0;
        };
        auto open_stage = [&] {
          const bool fwd = run.phase() == gran::kForward;
          if (!fwd && run.phase() != gran::kReverse) return;
          const std::string name = fwd ? "forward loading" : "reverse loading";
          if (scheduled) {
            phase_steps = run.steps_to_phase_end(fwd ? 0.0 : p.eps_max, run.phase());
            ctx.meter().stage(name, 1, "", 0, done());
          } else {
            ctx.meter().stage(name, fwd ? eps_max_pct : eps_max_pct - eps_end_pct, "% strain", 2, strain_done());
          }
        };
        open_stage();
        int last_phase = run.phase();
        while (!run.finished()) {
          try {
            run.advance(2000);
          } catch (const std::runtime_error& e) {
            throw gran::DataError(in, std::string("loading stopped: ") + e.what());
          }
          const auto now = std::chrono::steady_clock::now();
          const bool phase_end = run.phase() != last_phase;
          last_phase = run.phase();
          if (phase_end) {
            ctx.meter().finish("step " + std::to_string(run.step()));
            open_stage();
          } else {
            std::ostringstream os;
            os.precision(4);
            if (scheduled) os << "eps11 " << 100 * run.eps11() << " % ";
            os << "step " << run.step() << " q/p=" << run.q_over_p() << " p/p0-1=" << run.p_over_p0() - 1;
            ctx.meter().update(done(), os.str());
          }
          if (gran::cli::interrupt_requested()) {
            checkpoint::write(ckpt, binding, prov, run);
            throw gran::DataError(out, "interrupted by signal " + std::to_string(gran::cli::interrupt_signal()) +
                                                "; checkpoint written to " + ckpt + " (rerun with --resume)");
          }
          if (!run.finished() &&
              (phase_end || std::chrono::duration<double>(now - last_ckpt).count() > 60.0 * ckpt_minutes)) {
            checkpoint::write(ckpt, binding, prov, run);
            last_ckpt = now;
          }
        }
        ctx.meter().finish();
        gran::h5md::Trajectory t;
        t.frames = run.frames();
        t.series = run.series();
        nlohmann::json par = opts;
        const auto& sf = run.servo_stats(gran::kForward);
        const auto& sr = run.servo_stats(gran::kReverse);
        const auto& sys = run.system();
        par["strain_rate"] = run.rate();
        if (run.slow_rate() > 0) {
          par["strain_rate_slow"] = run.slow_rate();
          par["rate_schedule"] = "strain rate of --slow-inertial-number over the last --slow-strain of eps11 before every "
                                 "snapshot and through its movement increment, of -I elsewhere";
        }
        par["dt"] = run.dt();
        par["kn"] = sys.params().law.kn;
        par["kt"] = sys.params().law.kt;
        par["skin"] = sys.params().skin;
        par["initial_edges"] = {run.initial_edges()[0], run.initial_edges()[1]};
        par["servo_law"] = "L22 = -L11 + alpha*(p/p0 - 1)/(kappa*dt), alpha = servo-alpha, kappa = kn/p0, p = mean contact stress (no kinetic part)";  // dem/biaxial.hpp
        par["servo_error_forward"] = {{"mean_abs", sf.mean_abs()}, {"max_abs", sf.max_abs}, {"steps", sf.count}};
        par["servo_error_reverse"] = {{"mean_abs", sr.mean_abs()}, {"max_abs", sr.max_abs}, {"steps", sr.count}};
        par["steps"] = run.step();
        par["input_format"] = lammps ? "LAMMPS data (atom_style sphere, 2D)" : "H5MD";
        par["presettle_steps"] = run.presettle_steps();
        par["presettle"] = "isotropic barostat to |p/p0-1| < 2e-3 and unbalanced < 1e-3 with this contact law before loading (skipped when already so)";
        par["input_overlaps_above_guard"] = run.input_overlaps().count;
        par["guards"] = {{"max_overlap_over_radius", run.params().max_overlap},
                         {"ke_per_particle_over_p0_d2", run.params().ke_limit},
                         {"servo_runaway_abs", run.params().servo_runaway},
                         {"checked", "every " + std::to_string(run.params().check_every) + " steps, at every snapshot and at each phase end; servo runaway every step"}};
        t.author = author.empty() ? a.author : author;  // --author, else the input's
        par["author"] = t.author.empty() ? gran::h5md::kUnknownAuthor : t.author;
        t.parameters["biaxial-load"] = par;
        t.provenance = prov;
        gran::h5md::write_trajectory(out, t, "biaxial-load");
        gran::h5md::write_xdmf(out + ".xdmf", out, t, gran::h5md::XdmfTime::time);
        gran::h5md::write_xdmf(out + ".strain.xdmf", out, t, gran::h5md::XdmfTime::strain);
        ctx.commit_outputs();  // trajectory and sidecars in place (or none): only then drop the checkpoint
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

// extract-micro: trajectory (H5MD) + voids file (topo-voids) in -> micro file out.
// parse -> read -> gran::micro::extract_micro per frame -> write (micro_file.hpp).
#include <cmath>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "formats/h5md.hpp"
#include "formats/micro_file.hpp"
#include "formats/voids_file.hpp"
#include "micro/micro.hpp"

int main(int argc, char** argv) {
  std::string in, voids, out, movements = "require";
  double identity_tol = 1e-9;
  return gran::cli::run(
      argc, argv, "extract-micro",
      "The twenty micro quantities (study.md section 4) of every snapshot, per particle, void and "
      "contact (non-rattlers), normalised (stress by p, contact forces by p d_mean, movements per "
      "unit strain and by d_mean), with bulk measures and the identities sum A_p sigma_p = A sigma, "
      "sum A_v L_v = A L, objectivity of slip and rolling checked per frame",
      [&](CLI::App& app) {
        app.add_option("input", in, "trajectory (H5MD)")->required();
        app.add_option("voids", voids, "voids file of the same trajectory (topo-voids)")->required();
        app.add_option("-o,--output", out, "micro file (HDF5) to write")->required()->group(gran::cli::kOutputGroup);
        app.add_option("--movements", movements,
                       "frames without recorded movements: require (error), velocity (use velocities "
                       "/ |d eps11/dt|), skip (movement quantities NaN, micro/has_movements = 0)")
            ->check(CLI::IsMember({"require", "velocity", "skip"}));
        app.add_option("--identity-tol", identity_tol,
                       "relative tolerance of the exact identities (error beyond it)")
            ->check(gran::cli::Real(0, 1, gran::cli::kOpenLow));
      },
      [&](gran::cli::Context& ctx) {
        ctx.add_input(in);
        ctx.add_input(voids);
        ctx.add_output(out, gran::cli::Context::Format::kHdf5);
        const gran::h5md::Trajectory traj = gran::h5md::read_trajectory(in);
        const gran::voids_file::Frames vf = gran::voids_file::read(voids);
        if (vf.topo.size() != traj.frames.size())
          throw gran::DataError(voids, "has " + std::to_string(vf.topo.size()) + " frames, " + in +
                                                " has " + std::to_string(traj.frames.size()));
        gran::micro::Options opt;
        opt.movements = movements == "require"    ? gran::micro::MovementSource::kRequire
                        : movements == "velocity" ? gran::micro::MovementSource::kVelocity
                                                  : gran::micro::MovementSource::kSkip;
        gran::micro_file::Frames mf;
        ctx.meter().stage("micro quantities", double(traj.frames.size()), "frames");
        for (std::size_t k = 0; k < traj.frames.size(); ++k) {
          const gran::Snapshot& s = traj.frames[k];
          std::ostringstream label;
          label << "frame " << k << " (step " << s.step << ")";
          if (vf.step[k] != s.step)
            throw gran::DataError(voids, label.str() + ": voids file frame is step " +
                                                  std::to_string(vf.step[k]) + " (not made from " + in + "?)");
          gran::micro::Micro m;
          try {
            m = gran::micro::extract_micro(s, vf.topo[k], label.str(), opt);
          } catch (const gran::micro::MicroError& e) {
            throw gran::DataError(in, e.what());
          }
          // Exact identities: beyond tolerance is a defect of the input (or of this code).
          const auto& id = m.identities;
          auto check = [&](double v, const char* what) {
            if (std::isfinite(v) && v > identity_tol) {
              std::ostringstream os;
              os << label.str() << ": identity " << what << " violated, relative residual " << v
                 << " > " << identity_tol;
              throw gran::DataError(in, os.str());
            }
          };
          check(id.particle_stress, "sum A_p sigma_p = A sigma");
          if (vf.topo[k].inv.tiled) check(id.void_velocity_gradient, "sum A_v L_v = A L");
          check(id.spin_slip, "slip objectivity");
          check(id.spin_rolling, "rolling objectivity");
          std::ostringstream os;
          os << label.str() << ": q/p=" << m.bulk.q_over_p << " e=" << m.bulk.void_ratio
             << " Z'=" << m.bulk.coordination_rattler_free
             << (m.has_movements ? "" : " (no movements: skipped)");
          ctx.meter().update(double(k + 1), os.str());
          if (!m.has_movements) ctx.progress(label.str() + ": no movements, movement quantities NaN (--movements skip)");
          mf.step.push_back(s.step);
          mf.time.push_back(s.time);
          mf.phase.push_back(s.phase);
          mf.strain.push_back(s.strain);
          mf.micro.push_back(std::move(m));
        }
        ctx.meter().finish();
        mf.parameters["extract-micro"] = ctx.options();
        mf.provenance = ctx.provenance();
        gran::micro_file::write(out, mf, "extract-micro");
        ctx.progress("wrote " + out + " (" + std::to_string(mf.micro.size()) + " frames)");
        return 0;
      });
}

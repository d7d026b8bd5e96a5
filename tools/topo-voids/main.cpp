// topo-voids: trajectory (H5MD) in -> voids file out (formats/voids_file.hpp); study.md section 3.
// parse -> read -> gran::topology::build_topology per frame -> write.
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "formats/h5md.hpp"
#include "formats/voids_file.hpp"
#include "topology/topology.hpp"

int main(int argc, char** argv) {
  std::string in, out;
  double area_tol = 1e-9;
  return gran::cli::run(
      argc, argv, "topo-voids",
      "Voids of every snapshot: rattlers (< 2 contacts, removed iteratively), particle graph, "
      "rotation system, faces on the torus, valence, void ratio, contact journal; invariants "
      "(torus Euler, sum of valences = 2M', sum of void areas = cell area) checked per frame",
      [&](CLI::App& app) {
        app.add_option("input", in, "trajectory (H5MD, from biaxial-load or gen-assembly)")->required();
        app.add_option("-o,--output", out, "voids file (HDF5) to write")->required()->group(gran::cli::kOutputGroup);
        app.add_option("--area-tol", area_tol, "relative tolerance of sum A_v = cell area")
            ->check(gran::cli::Real(0, 1, gran::cli::kOpenLow));
      },
      [&](gran::cli::Context& ctx) {
        ctx.add_input(in);
        ctx.add_output(out, gran::cli::Context::Format::kHdf5);
        const gran::h5md::Trajectory traj = gran::h5md::read_trajectory(in);
        gran::topology::Options opt;
        opt.area_rel_tol = area_tol;
        gran::voids_file::Frames f;
        ctx.meter().stage("voids", double(traj.frames.size()), "frames");
        for (std::size_t k = 0; k < traj.frames.size(); ++k) {
          const gran::Snapshot& s = traj.frames[k];
          std::ostringstream label;
          label << "frame " << k << " (step " << s.step << ")";
          if (s.contacts.empty())
            throw gran::DataError(in, label.str() + ": empty contact list (no particle graph)");
          try {
            f.topo.push_back(gran::topology::build_topology(s, label.str(), opt));
          } catch (const gran::topology::TopologyError& e) {
            throw gran::DataError(in, e.what());
          }
          f.step.push_back(s.step);
          f.time.push_back(s.time);
          const auto& v = f.topo.back().inv;
          std::ostringstream os;
          os << label.str() << ": N'=" << v.n_nodes << " M'=" << v.n_links << " voids=" << v.n_voids
             << " wrapping=" << v.n_wrapping << " euler=" << v.euler;
          ctx.meter().update(double(k + 1), os.str());
        }
        ctx.meter().finish();
        f.parameters["topo-voids"] = ctx.options();
        f.provenance = ctx.provenance();
        gran::voids_file::write(out, f, "topo-voids");
        ctx.progress("wrote " + out + " (" + std::to_string(f.topo.size()) + " frames)");
        return 0;
      });
}

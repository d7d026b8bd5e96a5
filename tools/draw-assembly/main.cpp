// draw-assembly: one frame of a trajectory (H5MD) -> SVG (optionally PNG) with disks by species,
// contact network, force chains (width proportional to f_n) and voids shaded by valence.
// parse -> read -> gran::picture::assembly_svg -> write.
#include <cstdlib>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "formats/h5md.hpp"
#include "formats/voids_file.hpp"
#include "io/atomic_file.hpp"
#include "picture/picture.hpp"

namespace {

bool have(const char* prog) {
  const std::string cmd = std::string("command -v ") + prog + " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

}  // namespace

int main(int argc, char** argv) {
  std::string in, voids, out, png;
  long frame = -1;
  gran::picture::Style st;
  bool no_contacts = false, no_chains = false, no_voids = false;
  return gran::cli::run(
      argc, argv, "draw-assembly",
      "SVG picture of an assembly frame: disks by species (rattlers pale), contact network, "
      "force chains (line width proportional to the normal force), voids shaded by valence; a key below names species, rattlers, chain widths and valences",
      [&](CLI::App& app) {
        app.add_option("input", in, "trajectory or assembly (H5MD)")->required();
        app.add_option("-o,--output", out, "SVG file to write ('-' = stdout)")->required()->group(gran::cli::kOutputGroup);
        app.add_option("--frame", frame, "frame index (negative counts from the end)")->check(gran::cli::Integer(-1000000000, 1000000000));
        app.add_option("--voids", voids, "voids file of the trajectory (topo-voids): shade voids by valence");
        app.add_option("--png", png, "also write a PNG (needs rsvg-convert or ImageMagick convert)")->group(gran::cli::kOutputGroup);
        app.add_option("--width", st.width_px, "picture width in pixels")->check(gran::cli::Real(1, 100000));
        app.add_option("--chain-threshold", st.chain_threshold,
                       "draw force chains for f_n >= threshold * mean f_n")->check(gran::cli::Real(0, 1e6));
        app.add_option("--chain-width", st.chain_width,
                       "chain line width for the mean f_n, in mean diameters")->check(gran::cli::Real(0, 100, gran::cli::kOpenLow));
        app.add_option("--title", st.title, "caption under the picture");
        app.add_flag("--no-contacts", no_contacts, "omit the contact network");
        app.add_flag("--no-chains", no_chains, "omit the force chains");
        app.add_flag("--no-voids", no_voids, "omit the void shading");
      },
      [&](gran::cli::Context& ctx) {
        if (!png.empty() && out == "-")
          throw gran::UsageError("--png needs an SVG file (-o FILE), not stdout");
        ctx.add_output(out);
        if (!png.empty()) ctx.add_output(png);
        st.contacts = !no_contacts;
        st.force_chains = !no_chains;
        st.voids = !no_voids;
        ctx.add_input(in);
        const gran::h5md::Trajectory t = gran::h5md::read_frame(in, frame);
        if (t.frames.empty()) throw gran::DataError(in, "no frame to draw");
        const gran::Snapshot& s = t.frames.front();
        gran::topology::Topology topo;
        const gran::topology::Topology* tp = nullptr;
        if (!voids.empty()) {
          ctx.add_input(voids);
          const gran::voids_file::Frames vf = gran::voids_file::read(voids);
          for (std::size_t k = 0; k < vf.step.size(); ++k)
            if (vf.step[k] == s.step && vf.topo[k].rattler.size() == s.assembly.size()) {
              topo = vf.topo[k];
              tp = &topo;
            }
          if (!tp)
            throw gran::DataError(voids, "no frame with step " + std::to_string(s.step) + " and " +
                                                  std::to_string(s.assembly.size()) + " particles");
        }
        // SVG and PNG are prepared as temporaries (the converter reads the SVG's) and put in place
        // together by the runner: a failed conversion leaves neither
        gran::io::AtomicFile svg(out);
        svg.write(gran::picture::assembly_svg(s.assembly, s.contacts, tp, st));
        if (!png.empty()) {
          gran::io::AtomicFile pic(png);
          std::string cmd;
          if (have("rsvg-convert"))
            cmd = "rsvg-convert -o " + quote(pic.tmp_path()) + " " + quote(svg.tmp_path());
          else if (have("convert"))
            cmd = "convert svg:" + quote(svg.tmp_path()) + " png:" + quote(pic.tmp_path());
          else
            throw gran::DataError(png, "neither rsvg-convert nor ImageMagick convert is installed "
                                              "(Debian: apt-get install librsvg2-bin, or scripts/deps.sh study)");
          if (std::system(cmd.c_str()) != 0) throw gran::DataError(png, "PNG conversion failed (" + cmd + ")");
          pic.commit();
        }
        svg.commit();
        if (out != "-") ctx.progress("wrote " + out + (png.empty() ? "" : " and " + png));
        return 0;
      });
}

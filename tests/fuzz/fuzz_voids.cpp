// Fuzz target: the voids file reader (voids_file::read), then what extract-micro does with an
// accepted file (micro quantities of the seed trajectory's frames with the read topologies).
// Input: an edit script (fuzz_util.hpp) on a voids file of the two-frame seed trajectory.
#include <hdf5.h>

#include "formats/voids_file.hpp"
#include "micro/micro.hpp"
#include "seeds.hpp"
#include "topology/topology.hpp"

namespace {
gran::h5md::Trajectory g_traj;
std::vector<char> g_voids;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  g_traj = fuzz::seed_trajectory(true);
  const std::string p = fuzz::scratch_path("voids.h5");
  gran::voids_file::write(p, fuzz::seed_voids_frames(g_traj), "fuzz-seed");
  g_voids = fuzz::read_bytes(p);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string p = fuzz::mutated_copy(g_voids, data, size);
  try {
    const gran::voids_file::Frames f = gran::voids_file::read(p);
    if (f.topo.size() != g_traj.frames.size()) return 0;  // extract-micro refuses this
    for (std::size_t k = 0; k < f.topo.size(); ++k) {
      try {
        (void)gran::micro::extract_micro(g_traj.frames[k], f.topo[k], "frame");
      } catch (const std::exception&) {
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}

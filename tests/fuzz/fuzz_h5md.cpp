// Fuzz target: the H5MD reader (assemblies and trajectories: h5md::read_trajectory, read_frame,
// check_granular_file), then what the tools do with an accepted file (topology and micro
// quantities of each frame). Input: first byte picks the seed (assembly / trajectory), the rest
// is an edit script (fuzz_util.hpp). Contract: a DataError (any std::exception) or a result
// whose frames keep the reader's promises (finite positions and radii, contact indices in range).
#include <hdf5.h>

#include <cmath>

#include "micro/micro.hpp"
#include "seeds.hpp"
#include "topology/topology.hpp"

namespace {

std::vector<char> g_assembly, g_trajectory;

void check_promises(const gran::h5md::Trajectory& t) {
  for (const gran::Snapshot& s : t.frames) {
    const std::size_t n = s.assembly.size();
    if (s.assembly.radius.size() != n) __builtin_trap();
    for (std::size_t p = 0; p < n; ++p)
      if (!s.assembly.position[p].allFinite() || !std::isfinite(s.assembly.radius[p])) __builtin_trap();
    for (const gran::Contact& c : s.contacts)
      if (c.i < 0 || c.j < 0 || static_cast<std::size_t>(c.i) >= n || static_cast<std::size_t>(c.j) >= n) __builtin_trap();
  }
}

void consume(const gran::h5md::Trajectory& t) {
  check_promises(t);
  for (std::size_t k = 0; k < t.frames.size() && k < 3; ++k) {
    try {
      const auto topo = gran::topology::build_topology(t.frames[k], "frame");
      gran::micro::Options o;
      o.movements = gran::micro::MovementSource::kSkip;
      (void)gran::micro::extract_micro(t.frames[k], topo, "frame", o);
    } catch (const std::exception&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  g_assembly = fuzz::seed_file_bytes("assembly.h5", fuzz::seed_trajectory(false));
  g_trajectory = fuzz::seed_file_bytes("trajectory.h5", fuzz::seed_trajectory(true));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string p = fuzz::mutated_copy((data[0] & 1) ? g_trajectory : g_assembly, data + 1, size - 1);
  try {
    gran::h5md::check_granular_file(p);
  } catch (const std::exception&) {
  }
  try {
    consume(gran::h5md::read_trajectory(p));
  } catch (const std::exception&) {
  }
  try {
    consume(gran::h5md::read_frame(p, (data[0] & 2) ? -1 : 0));
  } catch (const std::exception&) {
  }
  return 0;
}

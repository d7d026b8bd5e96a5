// Seed files of the HDF5 fuzz targets, written once per process by the project's own writers
// from hand-made configurations (tests/topology/fixtures.hpp): an assembly (one frame, no
// movements), a trajectory (two frames with movements and a bulk series), its voids frames and
// its micro frames.
#pragma once
#include <string>
#include <vector>

#include "../topology/fixtures.hpp"
#include "formats/h5md.hpp"
#include "formats/micro_file.hpp"
#include "formats/voids_file.hpp"
#include "fuzz_util.hpp"
#include "geometry/bulk.hpp"
#include "micro/micro.hpp"
#include "topology/topology.hpp"

namespace fuzz {

inline gran::h5md::Trajectory seed_trajectory(bool movements) {
  using namespace gran;
  h5md::Trajectory t;
  for (int k = 0; k < (movements ? 2 : 1); ++k) {
    Snapshot s = fixtures::snapshot(fixtures::triangular(6, 4, 0.5, Vec2(-0.3, -0.2)), {});
    s.contacts = fixtures::find_contacts(s.assembly);
    s.contacts[3].sliding = true;
    s.step = 100 * k;
    s.time = k;
    s.phase = movements ? kForward : kPreparation;
    s.strain = Vec2(0.01 * k, -0.01 * k);
    if (movements) {
      Mat2 L;
      L << -1, 0.2 * k, 0.1, 0.5;
      fixtures::affine_movements(s, L);
      s.rotation_rate[2] = 0.3;
    }
    s.stress = geometry::bulk_stress(s.assembly, s.contacts);
    t.frames.push_back(s);
    if (movements) {
      BulkSample b;
      b.step = s.step;
      b.time = s.time;
      b.phase = s.phase;
      b.stress = s.stress;
      b.strain = s.strain;
      b.edges = Vec2(6, 4 * std::sqrt(3.0) / 2);
      b.void_ratio = 0.1;
      b.coordination = 6;
      t.series.push_back(b);
    }
  }
  t.parameters = {{"fuzz-seed", {{"kappa", 1e4}, {"snapshots", {0, 1}}}}};
  t.provenance = nlohmann::json::array({{{"tool", "fuzz-seed"}, {"version", "0"}}});
  return t;
}

// The voids frames of a seed trajectory (what topo-voids writes for it).
inline gran::voids_file::Frames seed_voids_frames(const gran::h5md::Trajectory& t) {
  gran::voids_file::Frames f;
  for (const auto& s : t.frames) {
    f.step.push_back(s.step);
    f.time.push_back(s.time);
    f.topo.push_back(gran::topology::build_topology(s, "seed"));
  }
  return f;
}

// The micro frames of a seed trajectory (what extract-micro writes for it).
inline gran::micro_file::Frames seed_micro_frames(const gran::h5md::Trajectory& t) {
  gran::micro_file::Frames f;
  for (const auto& s : t.frames) {
    f.step.push_back(s.step);
    f.time.push_back(s.time);
    f.phase.push_back(s.phase);
    f.strain.push_back(s.strain);
    f.micro.push_back(gran::micro::extract_micro(s, gran::topology::build_topology(s, "seed"), "seed"));
  }
  return f;
}

// Writes `t` to the scratch folder and returns the file's bytes.
inline std::vector<char> seed_file_bytes(const std::string& name, const gran::h5md::Trajectory& t) {
  const std::string p = scratch_path(name);
  gran::h5md::write_trajectory(p, t, "fuzz-seed");
  return read_bytes(p);
}

// The fuzzed copy of a seed: seed bytes, then the edit script (fuzz_util.hpp).
inline std::string mutated_copy(const std::vector<char>& seed, const std::uint8_t* data, std::size_t size) {
  const std::string p = scratch_path("input.h5");
  write_bytes(p, seed.data(), seed.size());
  mutate_h5(p, data, size);
  return p;
}

}  // namespace fuzz

// Fuzz target: the micro file readers (entropy-estimate's open_micro / micro_frame for every
// quantity and frame, study-report's read_micro_quantity). Input: an edit script
// (fuzz_util.hpp) on the micro file of the two-frame seed trajectory.
#include <hdf5.h>

#include "micro/quantities.hpp"
#include "micro_file.hpp"
#include "report.hpp"
#include "samples_io.hpp"
#include "seeds.hpp"
#include "topology/topology.hpp"

namespace {
std::vector<char> g_micro;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const gran::io::Trajectory t = fuzz::seed_trajectory(true);
  gran::micro_file::Frames f;
  for (const auto& s : t.frames) {
    f.step.push_back(s.step);
    f.time.push_back(s.time);
    f.phase.push_back(s.phase);
    f.strain.push_back(s.strain);
    f.micro.push_back(gran::micro::extract_micro(s, gran::topology::build_topology(s, "seed"), "seed"));
  }
  const std::string p = fuzz::scratch_path("micro.h5");
  gran::micro_file::write(p, f, "fuzz-seed");
  g_micro = fuzz::read_bytes(p);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string p = fuzz::mutated_copy(g_micro, data, size);
  try {
    const auto f = gran::entropy_tool::open_micro(p);
    for (const auto& q : gran::micro::kQuantities) {
      const std::string name = std::string(q.group) + "/" + std::string(q.name);
      for (std::size_t k = 0; k < 3; ++k) {
        try {
          (void)gran::entropy_tool::micro_frame(f, name, k);
        } catch (const std::exception&) {
        }
      }
    }
    for (const auto& [joint, members] : f.joints)
      for (const auto& m : members) {
        try {
          (void)gran::entropy_tool::micro_frame(f, m, 0);
        } catch (const std::exception&) {
        }
      }
  } catch (const std::exception&) {
  }
  for (const char* q : {"particles/stress_pressure", "contacts/orientation", "contacts/journal"}) {
    try {
      (void)gran::report::read_micro_quantity(p, q);
    } catch (const std::exception&) {
    }
  }
  return 0;
}

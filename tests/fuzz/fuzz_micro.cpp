// Fuzz target: the micro file readers (the micro/1 reader of libcore/formats: open / frame for every
// quantity and frame, read_quantity). Input: an edit script
// (fuzz_util.hpp) on the micro file of the two-frame seed trajectory.
#include <hdf5.h>

#include "formats/micro_file.hpp"
#include "micro/quantities.hpp"
#include "seeds.hpp"
#include "topology/topology.hpp"

namespace {
std::vector<char> g_micro;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string p = fuzz::scratch_path("micro.h5");
  gran::micro_file::write(p, fuzz::seed_micro_frames(fuzz::seed_trajectory(true)), "fuzz-seed");
  g_micro = fuzz::read_bytes(p);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string p = fuzz::mutated_copy(g_micro, data, size);
  try {
    const auto f = gran::micro_file::open(p);
    for (const auto& q : gran::micro::kQuantities) {
      const std::string name = std::string(q.group) + "/" + std::string(q.name);
      for (std::size_t k = 0; k < 3; ++k) {
        try {
          (void)gran::micro_file::frame(f, name, k);
        } catch (const std::exception&) {
        }
      }
    }
    for (const auto& [joint, members] : f.joints)
      for (const auto& m : members) {
        try {
          (void)gran::micro_file::frame(f, m, 0);
        } catch (const std::exception&) {
        }
      }
  } catch (const std::exception&) {
  }
  for (const char* q : {"particles/stress_pressure", "contacts/orientation", "contacts/journal"}) {
    try {
      (void)gran::micro_file::read_quantity(p, q);
    } catch (const std::exception&) {
    }
  }
  return 0;
}

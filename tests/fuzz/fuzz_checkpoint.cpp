// Fuzz target: the restart reader of biaxial-load checkpoints (dem::BiaxialRun::deserialize,
// which holds the DEM engine's DemSystem::deserialize), then a few steps of the restored run,
// as --resume does. The input is the serialized state; GRAN_FUZZ_SEEDS=DIR writes a valid one
// (a 30-disk specimen, 200 steps into loading) to DIR at start. Contract: std::exception (the
// tool turns it into "corrupt checkpoint") or a run that steps without memory errors.
#include <cstdlib>

#include "dem/biaxial.hpp"
#include "fuzz_util.hpp"
#include "seed_run.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("GRAN_FUZZ_SEEDS");
  if (!dir) return 0;
  const gran::dem::BiaxialRun run = fuzz::seed_biaxial_run();
  std::vector<char> b;
  run.serialize(b);
  fuzz::write_bytes(std::string(dir) + "/seed-run", b.data(), b.size());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<char> b(data, data + size);
  gran::dem::BiaxialRun run;
  std::size_t off = 0;
  try {
    run.deserialize(b, off);
  } catch (const std::exception&) {
    return 0;
  }
  try {
    run.advance(3);
  } catch (const std::exception&) {
  }
  return 0;
}

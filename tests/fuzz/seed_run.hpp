// The checkpoint seed: a 30-disk loose specimen 200 steps into its loading, made by the DEM
// itself. Shared by the fuzz_checkpoint seed and the checkpoint round-trip tests
// (tests/formats/test_checkpoint.cpp), so both exercise the same state.
#pragma once
#include "dem/biaxial.hpp"
#include "dem/compaction.hpp"

namespace fuzz {

inline gran::dem::BiaxialRun seed_biaxial_run() {
  gran::dem::CompactionParams c = gran::dem::compaction_preset("loose");
  c.n_small = 20;
  c.n_large = 10;
  c.kappa = 1e3;
  c.shrink_rate = 1e-2;
  c.seed = 3;
  const gran::dem::CompactionResult r = gran::dem::compact(c);
  gran::dem::BiaxialParams p;
  p.kappa = 1e3;
  p.eps_max = 0.01;
  p.eps_end = 0.005;
  p.series_every = 50;
  p.snapshots_forward = {0, 0.01};
  p.snapshots_reverse = {0.005};
  gran::dem::BiaxialRun run(r.assembly, r.contacts, p);
  run.advance(200);
  return run;
}

}  // namespace fuzz

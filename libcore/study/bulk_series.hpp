// The bulk series of a biaxial-load trajectory as the study reads it (study.md section 6): one
// sample per recorded /observables row with a contact stress, derived once here for
// stationarity-test (its per-specimen series) and study-report (its tables).
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "stats/stationarity.hpp"

namespace gran::study {

struct BulkSample {
  int phase = 0;                 // 0 preparation, 1 forward, 2 reverse
  double strain = 0;             // eps11 (fraction, compression positive)
  double stress_ratio = 0;       // q/p, q = s11 - s22, p = (s11 + s22)/2
  double void_ratio = 0;
  double fabric_anisotropy = 0;  // F11 - F22
  double coordination = 0;       // 2M/N
  double servo_error = 0;        // relative error of the held mean stress
  // under a rate schedule: within the slow stretch of a snapshot of its phase (|eps11 - eps_snap|
  // <= slow-strain, so the stretch before it and the recovery after): neither the base rate nor
  // the snapshot's (measured at 50 specimens, dense, 22 and 25 %: q/p 0.55-0.57 in the stretch,
  // 0.62-0.64 over the 0.05 % after the snapshot, 0.59 at the base rate elsewhere)
  bool rate_transition = false;
};

// Whether a trajectory's biaxial-load parameters (its /parameters/biaxial-load) ran a rate
// schedule: --slow-inertial-number > 0 (biaxial-load requires --slow-strain with it).
bool has_rate_schedule(const nlohmann::json& biaxial_load);

// The samples of the trajectory at `path` with p > 0 (a sample without contact stress carries no
// stress ratio), every phase; DataError when the file has no bulk series.
std::vector<BulkSample> read_bulk_series(const std::string& path);

// The series of one specimen as libcore/stats takes it (name = the file): the base rate's samples
// only (rate_transition samples left out), so that the stationarity, ergodicity and convergence
// tests compare samples of one loading rate.
stats::SpecimenSeries specimen_series(const std::string& name, const std::vector<BulkSample>& samples);

}  // namespace gran::study

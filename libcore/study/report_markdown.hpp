// study-report's Markdown (study.md section 7): the stationarity, ergodicity and convergence
// tables of a stationarity-test output, the H^cs reaches-zero matrix and its tidy table, and the
// report around them. Rendering only: every number comes from the files.
#pragma once
#include <cstddef>
#include <map>
#include <set>
#include <string>

#include "formats/stationarity_file.hpp"
#include "model/model.hpp"

namespace gran::report {

// Strain measure of each phase in the reaches-zero matrix (issue 17): forward = eps11 (%);
// reverse = strain since the reversal, eps11_rev - eps11 (%), so the reverse phase also counts
// up from 0 (the former "29.9" is 0.1 % after the reversal at 30 %).
struct PhaseStrain {
  std::map<std::string, double> reversal;  // density -> eps11 at the reversal (fraction)
  double operator()(const std::string& d, int phase, double eps) const {
    if (phase != gran::kReverse) return 100 * eps;
    auto it = reversal.find(d);
    return 100 * ((it == reversal.end() ? 0.0 : it->second) - eps);
  }
};


std::string stationarity_section(const stationarity_file::Results& r);
std::string reaches_zero_section(const stationarity_file::Results& r, const PhaseStrain& ps);
// hcs_reaches_zero.csv: one row per density, phase, quantity, estimator and path (whole / before
// the q^cs window); strains in the phase's own measure as in the report.
std::string reaches_zero_csv(const stationarity_file::Results& r, const PhaseStrain& ps);
// The inertial number of the study's micro-structure (issue 15; README "Speed against error of the
// micro-structure", tests/bench/micro_speed_error.sh): no faster rate measured keeps 2M'/N', voids
// and contacts per snapshot inside the specimen-to-specimen noise of I = 3e-5, the slowest rate of
// the sweep. A study loaded faster is a preview: from I = 1e-3 its bulk curves hold, its
// micro-structure is biased.
inline constexpr double kConvergedInertialNumber = 3e-5;
// The inertial number from which the bulk curves (critical-state q/p and e) are within the
// specimen noise of the slowest rate (README "Speed against error", tests/bench/dem_speed_error.sh).
inline constexpr double kBulkQuasiStaticInertialNumber = 1e-3;
// The system size the rates above were measured at. A larger cell is further from quasi-static at
// the same I (README "Finite size", tests/bench/rate_size.py: at I = 3e-4 a 10,816-disk cell still
// has 0.23 rattlers against 0.16 at 676 disks; at 1e-4 the two agree).
inline constexpr std::size_t kRateMeasuredParticles = 676;

// The shortest slow stretch of the rate schedule (biaxial-load --slow-strain, percent of eps11
// before each snapshot at kConvergedInertialNumber, I = 1e-3 between) measured to leave the
// micro-structure at the snapshots inside the specimen noise of loading at kConvergedInertialNumber
// throughout (README "Speed against error of the micro-structure", the rate schedule).
inline constexpr double kScheduleSlowStrainPercent = 0.3;

// How the specimens were loaded, as each trajectory records it (/parameters/biaxial-load).
struct Loading {
  std::set<double> inertial_number, kappa, dt_fraction, damping;  // -I: the base rate
  // the rate each trajectory's snapshots were taken at: its slow rate under a schedule, else -I
  // (empty: taken as inertial_number)
  std::set<double> snapshot_inertial_number;
  std::set<double> slow_strain;  // --slow-strain (percent) of the trajectories with a schedule
  std::set<std::size_t> particles;
};
// "Loading: ..." paragraph: the stiffness stated as part of the material, the preview warning when
// a rate is above kConvergedInertialNumber, and a size note above kRateMeasuredParticles.
std::string loading_section(const Loading& l);
// report.md around the sections (empty zero_text: no reaches-zero section)
std::string report_markdown(std::size_t dense, std::size_t loose, const std::string& loading_text,
                            const std::string& stationarity_text, const std::string& zero_text);

}  // namespace gran::report

// Bulk stationarity, ergodicity and dense-vs-loose convergence (study.md section 6) on plain
// per-specimen series. Strains are fractions (0.25 = 25 %), compression positive.
//
// Definitions (stated here because the spec leaves them open):
//  - Stationarity: for each strain interval [a, b) of the forward phase, the ensemble sample is
//    every bulk-series value of q/p of every specimen inside it. Mean and variance carry CIs with
//    n replaced by the effective sample size (sum over specimens of Sokal's n/tau_int), since
//    consecutive samples of one specimen are correlated. Equality of means between intervals:
//    Welch t on those effective sizes; of variances: Brown-Forsythe on the samples thinned to one
//    per autocorrelation time.
//  - Ergodicity: the ensemble statistic is q/p of each specimen at eps11 = ensemble_strain
//    (linear interpolation in the series), one value per specimen; the time statistics are the
//    mean and variance of each specimen's own series over time_window. Tests: Welch t of the
//    ensemble values against each specimen's thinned time series (fraction of specimens whose
//    time mean equals the ensemble mean) and Brown-Forsythe of the ensemble values against the
//    pooled thinned time series.
//  - Convergence: per specimen, the time mean over the critical-state window (forward: 25-30 %;
//    reverse: the final window, e.g. eps11 in [1, 5] % of phase 2) of q/p, e, fabric
//    anisotropy F11-F22 and coordination; dense vs loose by Welch t and a bootstrap CI of each
//    density's mean.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace gran::stats {

struct SpecimenSeries {
  std::string name;
  std::vector<double> strain;             // eps11
  std::vector<int> phase;                 // 1 forward, 2 reverse (others ignored)
  std::vector<double> stress_ratio;       // q/p, q = s11 - s22, p = (s11 + s22)/2
  std::vector<double> void_ratio;
  std::vector<double> fabric_anisotropy;  // F11 - F22
  std::vector<double> coordination;
};

struct StationarityOptions {
  std::vector<std::pair<double, double>> intervals{{0.20, 0.25}, {0.25, 0.30}};
  double ensemble_strain = 0.25;
  std::pair<double, double> time_window{0.20, 0.30};
  std::pair<double, double> forward_cs_window{0.25, 0.30};
  std::pair<double, double> reverse_cs_window{0.01, 0.05};
  double alpha = 0.05;
  double level = 0.95;
  int bootstrap_reps = 2000;
  unsigned long long seed = 1;
};

// One density's specimens -> {"stationarity": ..., "ergodicity": ...}.
nlohmann::json stationarity_and_ergodicity(const std::vector<SpecimenSeries>& specimens,
                                           const StationarityOptions& o);
// Dense vs loose critical-state bulk values, forward and after reversal.
nlohmann::json convergence(const std::vector<SpecimenSeries>& dense, const std::vector<SpecimenSeries>& loose,
                           const StationarityOptions& o);

// Strain at which a H^cs curve reaches zero within its CI: the first strain (in the given order)
// from which on every later CI contains 0 (hi >= 0 >= lo). null if never.
nlohmann::json strain_reaching_zero(const std::vector<double>& strain, const std::vector<double>& lo,
                                    const std::vector<double>& hi);

}  // namespace gran::stats

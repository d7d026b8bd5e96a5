// study-report's tables: the study's outputs as plot-ready tables (CSV, for scripts/figures.sh)
// (study.md section 7; the Markdown is report_markdown.hpp). Tabulating only: no physics here.
#pragma once
#include <string>
#include <vector>

#include "formats/entropy_file.hpp"
#include "formats/micro_file.hpp"
#include "study/bulk_series.hpp"

namespace gran::report {

struct SeriesRow {  // one bulk sample of one specimen
  std::string density;
  int specimen = 0, phase = 0;
  double strain = 0, stress_ratio = 0, void_ratio = 0, fabric_anisotropy = 0, coordination = 0, servo_error = 0;
  bool rate_transition = false;  // study::BulkSample::rate_transition: kept in qp_all, left out of the means
};

const char* phase_name(int phase);  // "forward" (kForward) or "reverse"
// the forward and reverse samples of one specimen
std::vector<SeriesRow> series_rows(const std::vector<study::BulkSample>& samples, const std::string& density, int specimen);
// Tables are tidy CSV (one header row, one row per observation, no comments: units and
// meanings are in the tables/README.md that study-report writes beside them). Phases are named
// forward/reverse; strain_percent = 100 eps11.
// q/p of every specimen against strain: density,specimen,phase,strain_percent,q_over_p
std::string all_specimens_csv(const std::vector<SeriesRow>& rows);
// Means over specimens in strain bins of `bin` (fraction) per density and phase, of the base
// rate's samples (rate_transition rows left out, as the stationarity tests do), long format:
// density,phase,strain_percent,quantity,n,mean,sd (quantity q_over_p, void_ratio, ...)
std::string mean_series_csv(const std::vector<SeriesRow>& rows, double bin);
// H, H^u and H^cs of an entropy-estimate output, long format (rows without a value left out):
// density,phase,strain_percent,quantity,estimator,measure,value,ci_low,ci_high (header separate,
// so densities share one file; infinities as inf/-inf, missing CI bounds empty)
std::string entropy_csv_header();
std::string entropy_csv(const std::string& density, const std::vector<entropy_file::Record>& results);

// Histogram densities of one micro quantity at selected forward strains, pooled over specimens:
// rows density,quantity,strain_percent,x,pdf,bin_width without header (x = bin centre; range:
// 0.5-99.5 percentiles of everything pooled for the density, so a few extreme values do not flatten
// the picture; pdf = count / (n w), so a curve integrates to its share inside the range).
std::string density_csv(const std::string& density, const std::string& quantity,
                        const std::vector<micro_file::QuantityFrames>& files, const std::vector<double>& strains, int bins);

// The bulk measures of the snapshots themselves (extract-micro's /micro/bulk: the contact network
// the study's micro quantities come from; under a rate schedule the bulk series between snapshots
// is the faster base rate's). `measures` holds, per measure name, one QuantityFrames per specimen
// (micro_file::read_bulk_measure). Rows density,phase,strain_percent,quantity,n,mean,sd without
// header, the format of mean_series_csv: per phase and snapshot (specimens' snapshots matched by
// eps11, within 0.005 %), mean and sd over the specimens' finite values, strain_percent = their mean eps11.
std::string snapshot_bulk_csv(const std::string& density,
                              const std::vector<std::pair<std::string, std::vector<micro_file::QuantityFrames>>>& measures);
// the measures snapshot_bulk_csv tabulates, in order
const std::vector<std::string>& snapshot_bulk_measures();

// tables/README.md: the units and meaning of every column (the CSVs carry none)
std::string tables_readme(double bin);

}  // namespace gran::report

// study-report: turns the study's outputs into plot-ready tables (CSV, for scripts/figures.sh)
// and a Markdown report (study.md section 7). Reading and tabulating only: no physics here.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "io/h5md.hpp"

namespace gran::report {

struct SeriesRow {  // one bulk sample of one specimen
  std::string density;
  int specimen = 0, phase = 0;
  double strain = 0, stress_ratio = 0, void_ratio = 0, fabric_anisotropy = 0, coordination = 0, servo_error = 0;
};

std::vector<SeriesRow> series_rows(const io::Trajectory& t, const std::string& density, int specimen);
// q/p of every specimen against strain: density,specimen,phase,eps11_percent,q_over_p
std::string all_specimens_csv(const std::vector<SeriesRow>& rows);
// Means over specimens in strain bins of `bin` (fraction) per density and phase:
// density,phase,eps11_percent,n,q_over_p,q_over_p_sd,void_ratio,void_ratio_sd,fabric_anisotropy,...
std::string mean_series_csv(const std::vector<SeriesRow>& rows, double bin);

// Histogram densities of one micro quantity at selected forward strains, pooled over specimens:
// density,quantity,eps11_percent,x,pdf  (range: 0.5-99.5 percentiles of everything pooled, so a
// few extreme rows do not flatten the picture; the share outside is printed in the header).
struct MicroFrames {  // one micro file's frames of one quantity
  std::vector<double> strain;  // eps11 per frame
  std::vector<int> phase;
  std::vector<std::vector<double>> values;  // per frame
};
MicroFrames read_micro_quantity(const std::string& path, const std::string& quantity);
std::string density_csv(const std::string& density, const std::string& quantity,
                        const std::vector<MicroFrames>& files, const std::vector<double>& strains, int bins);

}  // namespace gran::report

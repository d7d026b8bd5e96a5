#include "report.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

namespace gran::report {

std::vector<SeriesRow> series_rows(const io::Trajectory& t, const std::string& density, int specimen) {
  std::vector<SeriesRow> rows;
  for (auto& b : t.series) {
    double p = 0.5 * (b.stress(0, 0) + b.stress(1, 1));
    if (!(p > 0) || (b.phase != kForward && b.phase != kReverse)) continue;
    SeriesRow r;
    r.density = density;
    r.specimen = specimen;
    r.phase = b.phase;
    r.strain = b.strain.x();
    r.stress_ratio = (b.stress(0, 0) - b.stress(1, 1)) / p;
    r.void_ratio = b.void_ratio;
    r.fabric_anisotropy = b.fabric(0, 0) - b.fabric(1, 1);
    r.coordination = b.coordination;
    r.servo_error = b.servo_error;
    rows.push_back(r);
  }
  return rows;
}

std::string all_specimens_csv(const std::vector<SeriesRow>& rows) {
  std::ostringstream o;
  o.precision(10);
  o << "# q/p of every specimen; eps11 in percent, compression positive; q = s11 - s22, p = (s11 + s22)/2\n"
    << "density,specimen,phase,eps11_percent,q_over_p\n";
  for (auto& r : rows) o << r.density << "," << r.specimen << "," << r.phase << "," << 100 * r.strain << "," << r.stress_ratio << "\n";
  return o.str();
}

std::string mean_series_csv(const std::vector<SeriesRow>& rows, double bin) {
  struct Acc { int n = 0; double s[5] = {0, 0, 0, 0, 0}, s2[5] = {0, 0, 0, 0, 0}; };
  // key: density, phase, bin index (reverse phase keyed by decreasing strain so lines follow the path)
  std::map<std::tuple<std::string, int, long>, Acc> acc;
  for (auto& r : rows) {
    long k = std::lround(r.strain / bin);
    auto& a = acc[{r.density, r.phase, r.phase == kReverse ? -k : k}];
    double v[5] = {r.stress_ratio, r.void_ratio, r.fabric_anisotropy, r.coordination, r.servo_error};
    ++a.n;
    for (int q = 0; q < 5; ++q) { a.s[q] += v[q]; a.s2[q] += v[q] * v[q]; }
  }
  std::ostringstream o;
  o.precision(10);
  o << "# means over specimens in eps11 bins of " << 100 * bin << " %; sd = standard deviation over all samples in the bin\n"
    << "density,phase,eps11_percent,n,q_over_p,q_over_p_sd,void_ratio,void_ratio_sd,fabric_anisotropy,fabric_anisotropy_sd,"
       "coordination,coordination_sd,servo_error,servo_error_sd\n";
  std::string last;
  for (auto& [key, a] : acc) {
    auto [d, ph, k] = key;
    std::string block = d + std::to_string(ph);
    if (!last.empty() && block != last) o << "\n\n";  // gnuplot index blocks: one per density and phase
    last = block;
    o << d << "," << ph << "," << 100 * bin * static_cast<double>(ph == kReverse ? -k : k) << "," << a.n;
    for (int q = 0; q < 5; ++q) {
      double m = a.s[q] / a.n, var = a.n > 1 ? std::max(0.0, (a.s2[q] - a.n * m * m) / (a.n - 1)) : 0.0;
      o << "," << m << "," << std::sqrt(var);
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace gran::report

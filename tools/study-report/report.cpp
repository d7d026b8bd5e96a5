#include "report.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <tuple>
#include <algorithm>

#include "cli/errors.hpp"
#include "geometry/bulk.hpp"
#include "io/csr.hpp"
#include "io/h5.hpp"

namespace gran::report {

std::vector<SeriesRow> series_rows(const io::Trajectory& t, const std::string& density, int specimen) {
  std::vector<SeriesRow> rows;
  for (auto& b : t.series) {
    const double p = geometry::mean_stress(b.stress);
    if (!(p > 0) || (b.phase != kForward && b.phase != kReverse)) continue;
    SeriesRow r;
    r.density = density;
    r.specimen = specimen;
    r.phase = b.phase;
    r.strain = b.strain.x();
    r.stress_ratio = geometry::deviator_stress(b.stress) / p;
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

MicroFrames read_micro_quantity(const std::string& path, const std::string& quantity) {
  io::H5Reader r(path);
  auto obj = quantity.substr(0, quantity.find('/'));
  r.require("/micro/" + quantity);
  auto off = r.read_int64("/micro/" + obj + "/offset");
  auto v = r.read_double("/micro/" + quantity);
  auto strain = r.read_double("/micro/strain");
  auto phase = r.read_int64("/micro/phase");
  const std::size_t T = phase.size();
  if (strain.size() != 2 * T) throw cli::DataError(path, "/micro/strain: expected one [2] row per frame");
  io::check_offsets(path, "/micro/" + obj + "/offset", off, T, v.size());
  MicroFrames m;
  for (std::size_t k = 0; k < T; ++k) {
    m.strain.push_back(strain[2 * k]);
    m.phase.push_back(static_cast<int>(phase[k]));
    m.values.emplace_back(v.begin() + off[k], v.begin() + off[k + 1]);
  }
  return m;
}

std::string density_csv(const std::string& density, const std::string& quantity,
                        const std::vector<MicroFrames>& files, const std::vector<double>& strains, int bins) {
  // pooled values per requested strain: the forward frame nearest to it in each file
  std::vector<std::vector<double>> pooled(strains.size());
  std::vector<double> all;
  for (std::size_t s = 0; s < strains.size(); ++s)
    for (auto& f : files) {
      long best = -1;
      for (std::size_t k = 0; k < f.strain.size(); ++k)
        if (f.phase[k] == kForward && (best < 0 || std::abs(f.strain[k] - strains[s]) < std::abs(f.strain[best] - strains[s])))
          best = static_cast<long>(k);
      if (best < 0 || std::abs(f.strain[best] - strains[s]) > 1e-3) continue;
      for (double x : f.values[best]) if (std::isfinite(x)) { pooled[s].push_back(x); all.push_back(x); }
    }
  std::ostringstream o;
  o.precision(8);
  if (all.size() < 2) return "# no data\ndensity,quantity,eps11_percent,x,pdf\n";
  std::sort(all.begin(), all.end());
  double lo = all[static_cast<std::size_t>(0.005 * (all.size() - 1))], hi = all[static_cast<std::size_t>(0.995 * (all.size() - 1))];
  if (!(hi > lo)) { lo -= 0.5; hi += 0.5; }
  const double w = (hi - lo) / bins;
  o << "# histogram density of " << quantity << " (" << density << "), " << bins << " bins on [" << lo << ", " << hi
    << "] (0.5-99.5 percentiles of all pooled values); pdf = count / (n_total w), so each curve integrates to its share inside the range\n"
    << "density,quantity,eps11_percent,x,pdf\n";
  for (std::size_t s = 0; s < strains.size(); ++s) {
    if (pooled[s].empty()) continue;
    std::vector<double> c(static_cast<std::size_t>(bins), 0.0);
    for (double x : pooled[s]) {
      long b = static_cast<long>(std::floor((x - lo) / w));
      if (b >= 0 && b < bins) c[static_cast<std::size_t>(b)] += 1;
    }
    for (int b = 0; b < bins; ++b)
      o << density << "," << quantity << "," << 100 * strains[s] << "," << lo + (b + 0.5) * w << ","
        << c[static_cast<std::size_t>(b)] / (static_cast<double>(pooled[s].size()) * w) << "\n";
    o << "\n\n";
  }
  return o.str();
}

}  // namespace gran::report

#include "study/report_tables.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <tuple>
#include <algorithm>

#include "base/errors.hpp"

namespace gran::report {

const char* phase_name(int phase) { return phase == kReverse ? "reverse" : "forward"; }

std::vector<SeriesRow> series_rows(const std::vector<study::BulkSample>& samples, const std::string& density, int specimen) {
  std::vector<SeriesRow> rows;
  for (const auto& b : samples) {
    if (b.phase != kForward && b.phase != kReverse) continue;
    SeriesRow r;
    r.density = density;
    r.specimen = specimen;
    r.phase = b.phase;
    r.strain = b.strain;
    r.stress_ratio = b.stress_ratio;
    r.void_ratio = b.void_ratio;
    r.fabric_anisotropy = b.fabric_anisotropy;
    r.coordination = b.coordination;
    r.servo_error = b.servo_error;
    r.rate_transition = b.rate_transition;
    rows.push_back(r);
  }
  return rows;
}

std::string all_specimens_csv(const std::vector<SeriesRow>& rows) {
  std::ostringstream o;
  o.precision(10);
  o << "density,specimen,phase,strain_percent,q_over_p\n";
  for (auto& r : rows)
    o << r.density << "," << r.specimen << "," << phase_name(r.phase) << "," << 100 * r.strain << "," << r.stress_ratio << "\n";
  return o.str();
}

std::string mean_series_csv(const std::vector<SeriesRow>& rows, double bin) {
  static const char* kQuantity[5] = {"q_over_p", "void_ratio", "fabric_anisotropy", "coordination", "servo_error"};
  struct Acc { int n = 0; double s[5] = {0, 0, 0, 0, 0}, s2[5] = {0, 0, 0, 0, 0}; };
  // key: density, phase, bin index (reverse phase keyed by decreasing strain so rows follow the path)
  std::map<std::tuple<std::string, int, long>, Acc> acc;
  for (auto& r : rows) {
    if (r.rate_transition) continue;
    long k = std::lround(r.strain / bin);
    auto& a = acc[{r.density, r.phase, r.phase == kReverse ? -k : k}];
    double v[5] = {r.stress_ratio, r.void_ratio, r.fabric_anisotropy, r.coordination, r.servo_error};
    ++a.n;
    for (int q = 0; q < 5; ++q) { a.s[q] += v[q]; a.s2[q] += v[q] * v[q]; }
  }
  std::ostringstream o;
  o.precision(10);
  o << "density,phase,strain_percent,quantity,n,mean,sd\n";  // long format: one row per bin and quantity
  for (int q = 0; q < 5; ++q)
    for (auto& [key, a] : acc) {
      auto [d, ph, k] = key;
      double m = a.s[q] / a.n, var = a.n > 1 ? std::max(0.0, (a.s2[q] - a.n * m * m) / (a.n - 1)) : 0.0;
      o << d << "," << phase_name(ph) << "," << 100 * bin * static_cast<double>(ph == kReverse ? -k : k) << "," << kQuantity[q]
        << "," << a.n << "," << m << "," << std::sqrt(var) << "\n";
    }
  return o.str();
}

const std::vector<std::string>& snapshot_bulk_measures() {
  static const std::vector<std::string> m = {"q_over_p",     "void_ratio",        "fabric_anisotropy", "coordination",
                                             "coordination_rattler_free", "rattler_fraction", "sliding_fraction"};
  return m;
}

std::string snapshot_bulk_csv(const std::string& density,
                              const std::vector<std::pair<std::string, std::vector<micro_file::QuantityFrames>>>& measures) {
  // Specimens' snapshots at the same nominal strain differ by less than a time step's strain (well
  // under 1e-5 at the study's rates); the closest snapshots of a path are 1e-3 apart. Sorted by
  // strain, a gap above kGap starts the next snapshot.
  constexpr double kGap = 5e-5;
  std::ostringstream o;
  o.precision(10);
  for (const auto& [name, files] : measures)
    for (const int phase : {kForward, kReverse}) {
      std::vector<std::pair<double, double>> sv;  // (eps11, value) of every specimen's snapshots of the phase
      for (const auto& f : files)
        for (std::size_t k = 0; k < f.values.size(); ++k)
          if (f.phase[k] == phase && !f.values[k].empty() && std::isfinite(f.values[k][0]))
            sv.emplace_back(f.strain[k], f.values[k][0]);
      std::sort(sv.begin(), sv.end());
      if (phase == kReverse) std::reverse(sv.begin(), sv.end());  // rows follow the path
      for (std::size_t i = 0; i < sv.size();) {
        std::size_t j = i;
        double s = 0, s2 = 0, e = 0;
        for (; j < sv.size() && std::abs(sv[j].first - sv[i].first) <= kGap; ++j)
          s += sv[j].second, s2 += sv[j].second * sv[j].second, e += sv[j].first;
        const double n = double(j - i), m = s / n, var = n > 1 ? std::max(0.0, (s2 - n * m * m) / (n - 1)) : 0.0;
        o << density << "," << phase_name(phase) << "," << 100 * e / n << "," << name << "," << (j - i) << "," << m << ","
          << std::sqrt(var) << "\n";
        i = j;
      }
    }
  return o.str();
}

namespace {
// a CSV number both pandas and R read as one: empty for a missing value, inf/-inf for infinities
std::string csv_number(double x) {
  if (std::isnan(x)) return "";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}
}  // namespace

std::string entropy_csv_header() { return "density,phase,strain_percent,quantity,estimator,measure,value,ci_low,ci_high\n"; }

std::string entropy_csv(const std::string& density, const std::vector<entropy_file::Record>& results) {
  std::ostringstream o;
  for (const auto& r : results) {
    if (!r.quantity || !r.strain) continue;  // plain-sample records: not on the study's path
    const std::string head = density + "," + phase_name(r.phase.value_or(1)) + "," + csv_number(100 * *r.strain) + "," +
                             *r.quantity + "," + r.estimator.value_or("") + ",";
    const std::pair<const char*, const std::optional<double>*> values[3] = {{"H", &r.H}, {"H_u", &r.H_u}, {"H_cs", &r.H_cs}};
    const std::optional<std::array<double, 2>>* cis[3] = {&r.H_ci, nullptr, &r.H_cs_ci};
    for (int m = 0; m < 3; ++m) {
      const auto& v = *values[m].second;
      if (!v) continue;  // not estimated (e.g. no q^cs): no observation
      const auto* ci = cis[m];
      o << head << values[m].first << "," << csv_number(*v) << ","
        << (ci && *ci ? csv_number((**ci)[0]) + "," + csv_number((**ci)[1]) : ",") << "\n";
    }
  }
  return o.str();
}

std::string density_csv(const std::string& density, const std::string& quantity,
                        const std::vector<micro_file::QuantityFrames>& files, const std::vector<double>& strains, int bins) {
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
  if (all.size() < 2) return "";
  std::sort(all.begin(), all.end());
  double lo = all[static_cast<std::size_t>(0.005 * (all.size() - 1))], hi = all[static_cast<std::size_t>(0.995 * (all.size() - 1))];
  if (!(hi > lo)) { lo -= 0.5; hi += 0.5; }
  const double w = (hi - lo) / bins;
  for (std::size_t s = 0; s < strains.size(); ++s) {
    if (pooled[s].empty()) continue;
    std::vector<double> c(static_cast<std::size_t>(bins), 0.0);
    for (double x : pooled[s]) {
      long b = static_cast<long>(std::floor((x - lo) / w));
      if (b >= 0 && b < bins) c[static_cast<std::size_t>(b)] += 1;
    }
    for (int b = 0; b < bins; ++b)
      o << density << "," << quantity << "," << 100 * strains[s] << "," << lo + (b + 0.5) * w << ","
        << c[static_cast<std::size_t>(b)] / (static_cast<double>(pooled[s].size()) * w) << "," << w << "\n";
  }
  return o.str();
}

std::string tables_readme(double bin) {
  std::ostringstream o;
  o << "# Tables of the study (written by study-report)\n\n"
       "Every table is CSV with one header row and one row per observation (tidy long format): "
       "`pandas.read_csv(f)` and R `read.csv(f)` load it as is. Text columns: `density` (dense, loose), "
       "`phase` (forward = loading to eps11 = 30 %, reverse = the reversal back to 1 %), `quantity`, `estimator`, `measure`, `path`, `status`; "
       "every other column is numeric. An empty field is a missing value (NaN / NA); `inf`, `-inf` are infinities.\n\n"
       "Units: reduced (d_s = 1, rho = 1, p0 = 1); stress and strain compression positive. Strain: in these tables and in the "
       "report always `strain_percent` = 100 eps11, the axial strain of the phase's own path (the reverse phase keeps "
       "the forward eps11 measure, decreasing from 30 to 1). The data files (HDF5, JSON, entropy.csv beside entropy.json) "
       "carry strain as a fraction (eps11 = 0.3 for 30 %), the data model's unit; only these tables and the report "
       "use percent, and say so in the column name.\n\n"
       "| file | columns | meaning |\n|---|---|---|\n"
       "| qp_all.csv | density, specimen, phase, strain_percent, q_over_p | every bulk sample of every specimen; q = s11 - s22, "
       "p = (s11 + s22)/2 |\n"
       "| series_mean.csv | density, phase, strain_percent, quantity, n, mean, sd | means over all samples of all specimens in "
    << 100 * bin << " % strain bins (strain_percent = bin centre, n = samples); quantity q_over_p, void_ratio (e), "
       "fabric_anisotropy (F11 - F22), coordination (2M/N), servo_error (relative error of the held mean stress); sd = standard "
       "deviation over the samples of the bin; under a rate schedule the samples within the slow stretch of a snapshot (before "
       "it and the recovery after) are left out: the means are the base rate's (qp_all.csv keeps every sample) |\n"
       "| snapshot_bulk.csv | density, phase, strain_percent, quantity, n, mean, sd | the bulk measures of the snapshots "
       "(extract-micro), whose contact network the micro quantities come from, mean and sd over the specimens at each "
       "snapshot (n = specimens, strain_percent = their mean eps11); quantity q_over_p, void_ratio, fabric_anisotropy (F11 - F22 "
       "over the links), coordination (2M/N, all particles), coordination_rattler_free (2M'/N', non-rattlers), "
       "rattler_fraction ((N - N')/N), sliding_fraction (sliding links / M'). Under a rate schedule these are at the slow "
       "rate, the series of series_mean.csv at the base rate between snapshots |\n"
       "| entropy.csv | density, phase, strain_percent, quantity, estimator, measure, value, ci_low, ci_high | entropies "
       "of each micro quantity pooled over the specimens of a density at each snapshot, in nats: measure H (differential or "
       "discrete entropy), H_u (= H - log vol(Omega), relative to the uniform on the box Omega), H_cs (= -KL(p || q^cs), 0 = "
       "the critical-state distribution); ci = the 95 % interval of entropy-estimate (ESTIMATORS.md) |\n"
       "| hcs_reaches_zero.csv | density, phase, quantity, estimator, path, status, strain_percent, bracket_low_percent, "
       "bracket_high_percent, in_reference_window, snapshots, snapshots_without_ci, reference_snapshots, reference_covered | the strain from which every later 95 % CI "
       "of H^cs covers 0 (stationarity-test); strains in the phase's own measure: forward eps11, reverse the strain since the "
       "reversal (eps11 at the reversal - eps11), both in %; bracket = (last excluding snapshot, first covering one]; status "
       "reached, covered_from_start or not_reached (strain empty); path whole or before_reference (only the snapshots before "
       "the q^cs window); in_reference_window 1 = reached only inside the q^cs window; snapshots_without_ci = snapshots "
       "skipped for want of H^cs or of its CI; reference_snapshots / reference_covered = snapshots inside the q^cs window "
       "with a CI / those whose CI covers 0 (covered 0 of them: the family is biased at its reference, its strain no evidence) |\n"
       "| density_*.csv | density, quantity, strain_percent, x, pdf, bin_width | histogram density of one micro quantity "
       "pooled over specimens at a forward strain: x = bin centre (the quantity's unit), pdf = count / (n bin_width); the "
       "range is the 0.5-99.5 percentiles of all values of the density, so a curve integrates to its share inside it |\n";
  return o.str();
}

}  // namespace gran::report

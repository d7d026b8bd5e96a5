#include "study/bulk_series.hpp"

#include "base/errors.hpp"
#include "geometry/bulk.hpp"
#include "formats/h5md.hpp"

namespace gran::study {

std::vector<BulkSample> read_bulk_series(const std::string& path) {
  const h5md::Trajectory t = h5md::read_trajectory(path);
  if (t.series.empty()) throw DataError(path, "no bulk series (/observables): not a biaxial-load trajectory?");
  std::vector<BulkSample> out;
  for (const auto& b : t.series) {
    const double p = geometry::mean_stress(b.stress);
    if (!(p > 0)) continue;
    BulkSample s;
    s.phase = b.phase;
    s.strain = b.strain.x();
    s.stress_ratio = geometry::deviator_stress(b.stress) / p;
    s.void_ratio = b.void_ratio;
    s.fabric_anisotropy = b.fabric(0, 0) - b.fabric(1, 1);
    s.coordination = b.coordination;
    s.servo_error = b.servo_error;
    out.push_back(s);
  }
  return out;
}

stats::SpecimenSeries specimen_series(const std::string& name, const std::vector<BulkSample>& samples) {
  stats::SpecimenSeries s;
  s.name = name;
  for (const auto& b : samples) {
    s.strain.push_back(b.strain);
    s.phase.push_back(b.phase);
    s.stress_ratio.push_back(b.stress_ratio);
    s.void_ratio.push_back(b.void_ratio);
    s.fabric_anisotropy.push_back(b.fabric_anisotropy);
    s.coordination.push_back(b.coordination);
  }
  return s;
}

}  // namespace gran::study

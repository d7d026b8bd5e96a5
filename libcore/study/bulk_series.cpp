#include "study/bulk_series.hpp"

#include <cmath>

#include "base/errors.hpp"
#include "geometry/bulk.hpp"
#include "formats/h5md.hpp"

namespace gran::study {

bool has_rate_schedule(const nlohmann::json& b) {
  return b.contains("slow-inertial-number") && b["slow-inertial-number"].is_number() &&
         b["slow-inertial-number"].get<double>() > 0;
}

std::vector<BulkSample> read_bulk_series(const std::string& path) {
  const h5md::Trajectory t = h5md::read_trajectory(path);
  if (t.series.empty()) throw DataError(path, "no bulk series (/observables): not a biaxial-load trajectory?");
  // the rate schedule (biaxial-load --slow-strain, percent) and the snapshots' strains by phase
  const nlohmann::json& bl = t.parameters.value("biaxial-load", nlohmann::json::object());
  const double slow = has_rate_schedule(bl) && bl.contains("slow-strain") && bl["slow-strain"].is_number()
                         ? bl["slow-strain"].get<double>() / 100
                         : 0;
  auto in_transition = [&](int phase, double e) {
    if (!(slow > 0)) return false;
    for (const auto& f : t.frames)
      if (f.phase == phase && std::abs(e - f.strain.x()) <= slow * (1 + 1e-9)) return true;
    return false;
  };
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
    s.rate_transition = in_transition(s.phase, s.strain);
    out.push_back(s);
  }
  return out;
}

stats::SpecimenSeries specimen_series(const std::string& name, const std::vector<BulkSample>& samples) {
  stats::SpecimenSeries s;
  s.name = name;
  for (const auto& b : samples) {
    if (b.rate_transition) continue;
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

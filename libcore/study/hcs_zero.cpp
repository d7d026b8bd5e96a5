#include "study/hcs_zero.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include "base/errors.hpp"

namespace gran::study {

HcsZero hcs_reaches_zero(const std::vector<EntropyInput>& inputs) {
  struct Curve {
    std::string file;
    std::vector<std::array<double, 3>> rows;  // strain, lo, hi
    std::size_t without_ci = 0;
    std::vector<double> ref;  // recorded strains of the q^cs frames of this phase, sorted
  };
  // (label, quantity, phase) -> estimator -> curve
  std::map<std::tuple<std::string, std::string, int>, std::map<std::string, Curve>> curves;
  for (const auto& in : inputs) {
    std::vector<double> ref[3];
    for (int ph : {1, 2}) {
      for (const auto& fr : entropy_file::qcs_frames(in.doc, ph)) ref[ph].push_back(fr.recorded_strain_pct / 100);
      std::sort(ref[ph].begin(), ref[ph].end());
    }
    for (const auto& r : in.doc.results) {
      if (!r.phase) continue;
      const int ph = *r.phase;
      if (ph != 1 && ph != 2) continue;  // preparation frames are not on the loading path
      if (!r.strain || !std::isfinite(*r.strain)) continue;
      const std::string q = r.quantity.value_or("?"), est = r.estimator.value_or("?");
      double lo = NAN, hi = NAN;
      if (r.H_cs && r.H_cs_ci) { lo = (*r.H_cs_ci)[0]; hi = (*r.H_cs_ci)[1]; }
      auto& c = curves[{in.label, q, ph}][est];  // a curve with no usable snapshot still gets its row
      if (c.file.empty()) { c.file = in.file; c.ref = ref[ph]; }
      else if (c.file != in.file)
        throw DataError(in.file, "family " + est + " of " + q + " is also in " + c.file + " under the label " + in.label);
      if (std::isfinite(lo) && std::isfinite(hi)) c.rows.push_back({*r.strain, lo, hi});
      else ++c.without_ci;  // a snapshot without H^cs or its CI cannot say whether it covers 0
    }
  }
  HcsZero out;
  for (auto& [key, by_est] : curves) {
    auto& [label, q, ph] = key;
    std::vector<std::pair<std::string, stats::ZeroReach>> fam, fam_pre;
    bool have_ref = false;
    for (auto& [est, c] : by_est) {
      // order along the loading path: forward by increasing eps11, reverse by decreasing eps11
      const bool rev = ph == 2;
      std::sort(c.rows.begin(), c.rows.end(), [rev](auto& a, auto& b) { return rev ? a[0] > b[0] : a[0] < b[0]; });
      std::vector<double> e, lo, hi;
      for (auto& r : c.rows) { e.push_back(r[0]); lo.push_back(r[1]); hi.push_back(r[2]); }
      stationarity_file::ZeroRow row;
      row.file = c.file;
      row.density = label;
      row.quantity = q;
      row.estimator = est;
      row.phase = ph;
      row.reach = stats::reach_zero(e, lo, hi);
      row.reach.skipped = c.without_ci;
      // inside the q^cs window: between its first and last frame's recorded strain
      auto in_ref = [&c](double x) { return !c.ref.empty() && x >= c.ref.front() - 1e-9 && x <= c.ref.back() + 1e-9; };
      for (std::size_t k = 0; k < e.size(); ++k)
        if (in_ref(e[k])) {
          ++row.reach.reference_snapshots;
          row.reach.reference_covered += lo[k] <= 0 && hi[k] >= 0;
        }
      fam.emplace_back(est, row.reach);
      // reached only inside the q^cs window: H^cs ~ 0 there by construction (p is part of q^cs)
      const auto& z = row.reach;
      row.in_reference_window = z.reached && in_ref(z.strain);
      // the same on the snapshots before the q^cs window only (along the path), where H^cs ~ 0
      // is evidence of convergence and not of p being part of q^cs
      if (!c.ref.empty()) {
        have_ref = true;
        std::vector<double> e2, lo2, hi2;
        for (std::size_t k = 0; k < e.size(); ++k)
          if (rev ? e[k] > c.ref.back() + 1e-9 : e[k] < c.ref.front() - 1e-9) {
            e2.push_back(e[k]); lo2.push_back(lo[k]); hi2.push_back(hi[k]);
          }
        auto zp = stats::reach_zero(e2, lo2, hi2);
        zp.skipped = z.skipped;  // an upper bound: the skipped snapshots are not split by window
        zp.reference_snapshots = z.reference_snapshots;  // a family biased at its reference is so before it too
        zp.reference_covered = z.reference_covered;
        row.before = zp;
        fam_pre.emplace_back(est, zp);
      }
      out.rows.push_back(row);
    }
    stationarity_file::AgreementRow a;
    a.density = label;
    a.quantity = q;
    a.phase = ph;
    a.whole = stats::family_agreement(fam, ph == 2);
    a.before_reference = have_ref ? stats::family_agreement(fam_pre, ph == 2) : nlohmann::json(nullptr);
    out.agreement.push_back(a);
  }
  return out;
}

}  // namespace gran::study

#include "study/report_markdown.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <tuple>
#include <vector>

namespace gran::report {

using json = nlohmann::json;
using stationarity_file::Results;
using stationarity_file::ZeroRow;

namespace {

std::string fmt(const json& v, int prec = 4) {
  if (v.is_null()) return "n/a";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number()) {
    std::ostringstream o;
    o << std::setprecision(prec) << v.get<double>();
    return o.str();
  }
  if (v.is_array() && v.size() == 2) return "[" + fmt(v[0], prec) + ", " + fmt(v[1], prec) + "]";
  return v.dump();
}

const std::vector<gran::stationarity_file::AgreementRow>& agreement_rows(const Results& r) {
  static const std::vector<gran::stationarity_file::AgreementRow> none;
  return r.agreement ? *r.agreement : none;
}

std::string fraction(const json& f) {
  if (!f.is_object() || f["fraction"].is_null()) return "n/a";
  return std::to_string(f["rejected"].get<int>()) + "/" + std::to_string(f["tests"].get<int>()) + " = " + fmt(f["fraction"], 3);
}

std::string short_pct(double x) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(std::abs(x) < 0.995 ? 2 : 1) << (std::abs(x) < 5e-3 ? 0.0 : x);
  return o.str();
}

// One reaches-zero block of a row: the whole path or the snapshots before the q^cs window
// (nullptr: that row has none).
struct Reach {
  const gran::stats::ZeroReach& z;
  bool in_reference_window;
};
std::optional<Reach> reach_of(const ZeroRow& row, bool before) {
  if (!before) return Reach{row.reach, row.in_reference_window};
  if (!row.before) return std::nullopt;
  return Reach{*row.before, false};
}

// One cell of the matrix: the strain of the first covering snapshot; "<= s" covered from the
// first snapshot on; "not reached"; markers ref (only inside the q^cs window) and w/o CI.
std::string reach_cell(const Reach& b, const std::string& d, int phase, const PhaseStrain& ps) {
  std::string c;
  if (!b.z.reached) c = "not reached";
  else if (!std::isfinite(b.z.last_excluding)) c = "<= " + short_pct(ps(d, phase, b.z.strain));
  else c = short_pct(ps(d, phase, b.z.strain));
  if (b.in_reference_window) c += " ref";
  if (b.z.reference_not_covered()) c += " (biased: 0 of " + std::to_string(b.z.reference_snapshots) + " ref. CIs cover 0)";
  if (b.z.skipped > 0) c += " (" + std::to_string(b.z.skipped) + " w/o CI)";
  return c;
}

// The compact matrix of one density: one row per quantity; per phase one column per estimator
// family and the families' agreement.
// before = false: the whole path; true: the snapshots before the q^cs window.
std::string reaches_zero_matrix(const Results& r, const std::string& d, bool pre, const PhaseStrain& ps) {
  std::vector<std::string> quantities, fams;
  std::map<std::tuple<std::string, int, std::string>, std::string> cell;  // (quantity, phase, estimator)
  std::map<std::pair<std::string, int>, std::string> agree;
  for (const auto& z : *r.entropy_zero) {
    const auto b = reach_of(z, pre);
    if (z.density != d || !b) continue;
    if (std::find(quantities.begin(), quantities.end(), z.quantity) == quantities.end()) quantities.push_back(z.quantity);
    if (std::find(fams.begin(), fams.end(), z.estimator) == fams.end()) fams.push_back(z.estimator);
    cell[{z.quantity, z.phase, z.estimator}] = reach_cell(*b, d, z.phase, ps);
  }
  for (const auto& a : agreement_rows(r)) {
    if (a.density != d) continue;
    const json& ag = pre ? a.before_reference : a.whole;
    agree[{a.quantity, a.phase}] = !ag.is_object() || ag["agree"].is_null() ? "n/a" : ag["agree"].get<bool>() ? "yes" : "no";
  }
  if (quantities.empty()) return "";
  std::ostringstream o;
  o << "\n**" << d << "**\n\n| quantity |";
  for (const char* ph : {"fwd", "rev"}) {
    for (auto& f : fams) o << " " << ph << " " << f << " |";
    o << " " << ph << " agree |";
  }
  o << "\n|---|";
  for (std::size_t i = 0; i < 2 * (fams.size() + 1); ++i) o << "---|";
  o << "\n";
  for (auto& q : quantities) {
    o << "| " << q << " |";
    for (int ph : {static_cast<int>(kForward), static_cast<int>(kReverse)}) {
      for (auto& f : fams) {
        auto it = cell.find({q, ph, f});
        o << " " << (it == cell.end() ? "-" : it->second) << " |";
      }
      auto it = agree.find({q, ph});
      o << " " << (it == agree.end() ? "n/a" : it->second) << " |";
    }
    o << "\n";
  }
  return o.str();
}

// How far the families agree, in one sentence per key: the share of (density, quantity, phase)
// whose brackets share a point, and the widest spread of the strains where they do not.
std::string agreement_sentence(const Results& r, bool pre, const PhaseStrain& ps) {
  int n = 0, yes = 0, no_reached_all = 0;
  double worst = -1;
  std::string worst_where;
  std::vector<double> spreads;
  for (const auto& a : agreement_rows(r)) {
    const json& ag = pre ? a.before_reference : a.whole;
    if (!ag.is_object() || ag["agree"].is_null()) continue;
    ++n;
    if (ag["agree"].get<bool>()) { ++yes; continue; }
    const json& sr = ag.value("strain_range", json());
    if (!sr.is_array() || sr.size() != 2 || !sr[0].is_number()) { ++no_reached_all; continue; }
    const std::string& d = a.density;
    const int ph = a.phase;
    const double w = std::abs(ps(d, ph, sr[1].get<double>()) - ps(d, ph, sr[0].get<double>()));
    spreads.push_back(w);
    if (w > worst) {
      worst = w;
      worst_where = a.quantity + ", " + d + " " + (ph == kReverse ? "reverse" : "forward") + ": " +
                    short_pct(std::min(ps(d, ph, sr[0].get<double>()), ps(d, ph, sr[1].get<double>()))) + " to " +
                    short_pct(std::max(ps(d, ph, sr[0].get<double>()), ps(d, ph, sr[1].get<double>()))) + " %";
    }
  }
  if (n == 0) return "No quantity has two comparable families.\n";
  std::ostringstream o;
  o << "**Agreement of the families**: their brackets share a point for " << yes << " of " << n
    << " density-quantity-phase cases with two or more comparable families";
  if (!spreads.empty()) {
    std::sort(spreads.begin(), spreads.end());
    o << "; in the " << n - yes << " others the strains at which the families reach 0 differ by "
      << short_pct(spreads[spreads.size() / 2]) << " % in the median and by up to " << short_pct(worst) << " % ("
      << worst_where << ")";
    if (no_reached_all > 0) o << ", " << no_reached_all << " of them because some family never reaches 0";
  }
  o << ". A strain in the matrix is therefore a property of the quantity only where its families agree.\n";
  return o.str();
}

}  // namespace

std::string reaches_zero_section(const Results& r, const PhaseStrain& ps) {
  std::ostringstream o;
  o << "\n## Strain at which H^cs reaches 0\n\nFirst snapshot from which every later 95 % CI of H^cs covers 0. Forward: "
       "eps11 in %; reverse: strain since the reversal, eps11(reversal) - eps11, in % (both count up along the phase's path). "
       "fwd/rev = forward/reverse phase; '<= s' = covered from the first snapshot on; 'not reached' = the last snapshot's CI excludes 0; '-' = estimator not "
       "applied; 'w/o CI' = snapshots skipped for want of H^cs (e.g. KL = inf) or of its CI; 'ref' = reached only inside "
       "the q^cs window (p is part of q^cs there); 'biased' = no CI inside the q^cs window covers 0, where H^cs = 0 in a "
       "stationary state: the family's estimator is biased at this sample size (or the reference drifts), so its strain is "
       "no evidence and it takes no part in the agreement. Families agree when their brackets (last excluding snapshot, first covering "
       "one] share a point or none reaches 0; families missing more than half of their snapshots take no part. Brackets and "
       "the snapshot counts are in [tables/hcs_reaches_zero.csv](tables/hcs_reaches_zero.csv).\n\n"
    << agreement_sentence(r, false, ps);
  for (const char* d : {"dense", "loose"}) o << reaches_zero_matrix(r, d, false, ps);
  bool any_pre = false;
  for (const auto& z : *r.entropy_zero) any_pre = any_pre || z.before.has_value();
  if (any_pre) {
    o << "\n### Before the q^cs window\n\nThe same on the snapshots before the q^cs window only, where H^cs ~ 0 is evidence "
         "of convergence rather than of p being part of q^cs. "
      << agreement_sentence(r, true, ps);
    for (const char* d : {"dense", "loose"}) o << reaches_zero_matrix(r, d, true, ps);
  }
  return o.str();
}

// The same, tidy: one row per density, phase, quantity, estimator and path (whole / before the
// q^cs window); strains in the phase's own measure as in the report.
std::string reaches_zero_csv(const Results& r, const PhaseStrain& ps) {
  std::ostringstream o;
  o << "density,phase,quantity,estimator,path,status,strain_percent,bracket_low_percent,bracket_high_percent,"
       "in_reference_window,snapshots,snapshots_without_ci,reference_snapshots,reference_covered\n";
  auto num = [](double v, const std::string& d, int ph, const PhaseStrain& p) {
    if (!std::isfinite(v)) return std::string();
    std::ostringstream x;
    x.precision(8);
    x << p(d, ph, v);
    return x.str();
  };
  for (bool pre : {false, true})
    for (const auto& z : *r.entropy_zero) {
      const auto b = reach_of(z, pre);
      if (!b) continue;
      const std::string& d = z.density;
      const int ph = z.phase;
      const bool reached = b->z.reached, from_start = reached && !std::isfinite(b->z.last_excluding);
      o << d << "," << (ph == kReverse ? "reverse" : "forward") << "," << z.quantity << "," << z.estimator << ","
        << (pre ? "before_reference" : "whole") << "," << (!reached ? "not_reached" : from_start ? "covered_from_start" : "reached")
        << "," << (reached ? num(b->z.strain, d, ph, ps) : "") << "," << (reached ? num(b->z.last_excluding, d, ph, ps) : "")
        << "," << (reached ? num(b->z.strain, d, ph, ps) : "") << "," << (b->in_reference_window ? 1 : 0) << ","
        << b->z.snapshots << "," << b->z.skipped << "," << b->z.reference_snapshots << "," << b->z.reference_covered << "\n";
    }
  return o.str();
}

std::string stationarity_section(const Results& res) {
  std::ostringstream o;
  const json r = gran::stationarity_file::results_json(res);  // the stats blocks, as libcore/stats wrote them
  for (const char* d : {"dense", "loose"}) {
    if (!r.contains(d)) continue;
    const json& s = r[d]["stationarity"];
    o << "\n### " << d << ": stationarity of q/p (forward phase)\n\n"
      << "Intervals and tests rest on one window mean per specimen (the independent unit); n_eff = the effective sample "
         "size the spread of the specimen means implies, beside the within-specimen estimates (Sokal, batch means).\n\n"
      << "| eps11 interval (%) | specimens | samples | n_eff (specimens) | n_eff (Sokal) | n_eff (batch means) | mean | 95% CI | variance | 95% CI |\n"
         "|---|---|---|---|---|---|---|---|---|---|\n";
    for (auto& i : s["intervals"])
      o << "| " << 100 * i["interval"][0].get<double>() << "-" << 100 * i["interval"][1].get<double>() << " | "
        << i.value("specimens", json()) << " | " << i["n"] << " | " << fmt(i["n_eff"], 3) << " | "
        << fmt(i.value("n_eff_sokal", json()), 3) << " | " << fmt(i.value("n_eff_batch_means", json()), 3) << " | " << fmt(i["mean"])
        << " | " << fmt(i["mean_ci"]) << " | " << fmt(i["variance"]) << " | " << fmt(i["variance_ci"]) << " |\n";
    for (auto& t : s["tests"]) {
      o << "\nEqual means (paired t over specimens): p = " << fmt(t["mean"]["p_value"]) << " -> " << fmt(t["mean"]["equal"])
        << " (the former Welch test on Sokal sizes: p = " << fmt(t.value("mean_p_sokal_welch", json())) << ")";
      if (!t["variance"].is_null())
        o << "; equal within-specimen variances (paired t on log variance): p = " << fmt(t["variance"]["p_value"]) << " -> "
          << fmt(t["variance"]["equal"]);
      o << ".\n";
      if (t.contains("size_synthetic")) {
        const json& z = t["size_synthetic"];
        o << "Size of the " << fmt(t["mean"]["alpha"]) << " test on synthetic stationary series (AR(1), tau_int = "
          << fmt(z["model"]["tau_int"], 3) << ", plus a specimen offset of variance " << fmt(z["model"]["var_between"], 3)
          << "): " << fraction(z["ar1_plus_specimen_offset"]) << " (former test: " << fraction(z["ar1_plus_specimen_offset"]["sokal_welch"])
          << "); without the offset " << fraction(z["ar1_only"]) << " (former: " << fraction(z["ar1_only"]["sokal_welch"]) << ").\n";
      }
    }
    if (s.contains("size_split_data")) {
      const json& z = s["size_split_data"];
      o << "Size on the data split into halves: specimen halves " << fraction(z["specimen_halves"]) << " (former test: "
        << fraction(z["specimen_halves"]["sokal_welch"]) << "); each interval cut at its midpoint " << fraction(z["strain_halves"])
        << " (former: " << fraction(z["strain_halves"]["sokal_welch"]) << ").\n";
    }
    const json& e = r[d]["ergodicity"];
    o << "\n**Ergodicity** (ensemble at eps11 = " << 100 * e["ensemble_strain"].get<double>() << " % vs each specimen over "
      << 100 * e["time_window"][0].get<double>() << "-" << 100 * e["time_window"][1].get<double>() << " %): ensemble mean "
      << fmt(e["ensemble"]["mean"]) << "; paired t of time means vs ensemble values: p = "
      << (e.contains("mean_equal") ? fmt(e["mean_equal"]["p_value"]) : "n/a")
      << "; fraction of specimens whose time mean equals the ensemble mean: " << fmt(e.value("fraction_time_mean_equal", json()))
      << "; variance ratio ensemble/time: " << fmt(e.value("variance_ratio_ensemble_over_time", json())) << ".\n";
  }
  // one table per source: the bulk series (q/p, e, fabric, 2M/N between snapshots) and, with
  // micro files, the snapshots' own measures (the network the micro quantities come from)
  auto convergence_table = [&](const json& conv, bool snapshots) {
    o << "\n| phase | quantity | dense mean [CI] | loose mean [CI] | Welch p | equal | size on halves |\n|---|---|---|---|---|---|---|\n";
    for (const char* ph : {"forward", "reverse"}) {
      const json& c = conv[ph];
      if (c.is_null()) continue;
      for (const char* q : {"stress_ratio", "void_ratio", "fabric_anisotropy", "coordination", "coordination_rattler_free"}) {
        if (!c.contains(q)) continue;
        const json& x = c[q];
        auto side = [&](const json& s) { return s.is_null() ? std::string("n/a") : fmt(s["mean"]) + " " + (s.contains("mean_ci") ? fmt(s["mean_ci"]) : ""); };
        o << "| " << ph << " " << 100 * c["window"][0].get<double>() << "-" << 100 * c["window"][1].get<double>()
          << (snapshots ? " % (snapshots) | " : " % | ") << q << " | " << side(x["dense"]) << " | " << side(x["loose"]) << " | "
          << (x.contains("equal_means") ? fmt(x["equal_means"]["p_value"]) : "n/a") << " | "
          << (x.contains("equal_means") ? fmt(x["equal_means"]["equal"]) : "n/a") << " | "
          << (x.contains("size_split_data") ? fraction(x["size_split_data"]) : "n/a") << " |\n";
      }
    }
  };
  if (r.contains("convergence") || r.contains("convergence_snapshots"))
    o << "\n### Dense vs loose critical state\n\nSize on halves: the same Welch test between the two halves of one density's "
         "specimens (every balanced split, or 500 at random), rejections at 0.05 over both densities' splits: a null "
         "comparison on the study's own values, to read the p value against (a check, not a binomial estimate: the "
         "splits share specimens).\n";
  if (r.contains("convergence")) {
    o << "\nThe bulk series: each specimen's mean over the window, one value per specimen.\n";
    convergence_table(r["convergence"], false);
  }
  if (r.contains("convergence_snapshots")) {
    o << "\nThe snapshots (extract-micro's bulk measures, the contact network the micro quantities come from; under a "
         "rate schedule the slow rate's, where the series above is the base rate's): each specimen's mean over its "
         "snapshots in the window, ends included; coordination_rattler_free = 2M'/N' of the non-rattlers.\n";
    convergence_table(r["convergence_snapshots"], true);
  }
  return o.str();
}


std::string loading_section(const Loading& l) {
  auto list = [](const auto& set) {
    std::ostringstream o;
    bool first = true;
    for (const auto& v : set) o << (first ? "" : " / ") << v, first = false;
    return set.empty() ? std::string("n/a") : o.str();
  };
  const std::set<double>& snap = l.snapshot_inertial_number.empty() ? l.inertial_number : l.snapshot_inertial_number;
  const bool schedule = !l.slow_strain.empty();
  std::ostringstream o;
  o << "**Loading**: " << list(l.particles) << " disks; inertial number I = " << list(l.inertial_number);
  if (schedule)
    o << " between snapshots and I = " << list(snap) << " over the last " << list(l.slow_strain)
      << " % of eps11 before each snapshot and through its movements (the rate schedule: the contact network at a "
         "snapshot is set by the rate of its last few tenths of a per cent of strain; README, \"Speed against error of the "
         "micro-structure\"; the bulk series between snapshots is the base rate's. Its e matches the snapshots' to "
         "0.001, but its coordination 2M/N and fabric do not, and at 50 + 50 specimens its critical-state q/p is 0.02-0.03 "
         "above the snapshots' (paired over specimens; README, \"The full study, measured\"). The study's contact network "
         "and critical-state values are the snapshots': see the dense vs loose table at the snapshots)";
  o << ", kappa = kn/p0 = " << list(l.kappa) << ", time step " << list(l.dt_fraction)
    << " x the critical step, damping " << list(l.damping) << "/time (biaxial-load). "
    << "The stiffness number kappa is part of the material: the contact network depends on it (2M'/N' about 0.1 "
       "lower per decade stiffer; README, \"Speed against error of the micro-structure\"), q/p and e do not.\n\n";
  const double fastest = snap.empty() ? 0 : *snap.rbegin();
  const double fastest_base = l.inertial_number.empty() ? 0 : *l.inertial_number.rbegin();
  if (fastest > kConvergedInertialNumber * (1 + 1e-9))
    o << "> **Preview.** I = " << fastest << (schedule ? " at the snapshots" : "") << " is faster than I = "
      << kConvergedInertialNumber
      << ", the rate of the study's micro-structure (README, \"Speed against error of the micro-structure\": "
         "faster rates move it by more than the specimen noise): "
      << (fastest_base <= kBulkQuasiStaticInertialNumber * (1 + 1e-9)
              ? "the bulk curves (q/p, e) are quasi-static at this rate, but "
              : "this rate is not quasi-static even for the bulk curves (q/p, e), and ")
      << "the rattler fraction, the coordination of the non-rattlers, the numbers of voids and contacts and the "
         "entropies of the micro quantities are biased. `make study SCALE=full` loads at the converged rate.\n\n";
  else if (schedule && *l.slow_strain.begin() < kScheduleSlowStrainPercent * (1 - 1e-9))
    o << "> **Preview.** A slow stretch of " << *l.slow_strain.begin() << " % before each snapshot is shorter than the "
      << kScheduleSlowStrainPercent << " % measured to bring the contact network to the converged rate's (README, \"Speed "
         "against error of the micro-structure\"): the micro-structure at the snapshots may still carry the faster "
         "rate of the stretches between them.\n\n";
  else if (fastest_base > kBulkQuasiStaticInertialNumber * (1 + 1e-9))
    o << "> **Bulk curves.** Between snapshots the specimens are loaded at I = " << fastest_base << ", faster than I = "
      << kBulkQuasiStaticInertialNumber << ", from which the bulk curves (q/p, e) are quasi-static: the bulk series "
         "sampled there are biased; the snapshots are not.\n\n";
  if (!l.particles.empty() && *l.particles.rbegin() > kRateMeasuredParticles)
    o << "> **Size.** The converged rate was measured at " << kRateMeasuredParticles << " disks; a larger cell is "
      << "further from quasi-static at the same I (README, \"Finite size\": at I = 3e-4 a 10,816-disk cell has 0.23 "
         "rattlers against 0.16 at 676 disks; at I = 1e-4 the two agree).\n\n";
  return o.str();
}

std::string report_markdown(std::size_t dense, std::size_t loose, const std::string& loading_text, const std::string& st_text,
                            const std::string& zero_text) {
  std::ostringstream md;
  md << "# Critical state of a 2D granular assembly: convergence, stationarity and disorder\n\n"
     << "Reproduction of Kuhn (2016, Geotechnique 66(11)) with this toolkit. " << dense << " dense and "
     << loose << " loose specimens. Reduced units (d_s = 1, rho = 1, p0 = 1); stress and strain compression positive; "
     << "eps11 in percent. Tables behind the figures: [tables/](tables/README.md); provenance of every step "
        "(tools, versions, options, inputs): [provenance.json](provenance.json).\n\n"
     << loading_text << "**Contents**: [Bulk response](#bulk-response) · [Entropies](#entropies) · "
        "[Stationarity, ergodicity, convergence](#stationarity-ergodicity-convergence) · "
     << (zero_text.empty() ? "" : "[Strain at which H^cs reaches 0](#strain-at-which-hcs-reaches-0) · ")
     << "[Assembly](#assembly)\n\n"
     << "## Bulk response\n\n"
     << "![stress ratio](figures/bulk_means.png)\n\n*Mean over specimens of q/p, void ratio e, fabric anisotropy F11-F22 and "
        "coordination 2M/N against eps11, forward (solid) and reversal (dashed); points: the same measures at the snapshots "
        "(extract-micro), mean +- sd over specimens. Under a rate schedule the lines are the base rate's and the points the "
        "slow rate's: the contact network of the micro quantities is the points'.*\n\n"
     << "![contact network at the snapshots](figures/network_snapshots.png)\n\n*The contact network the micro quantities "
        "come from: coordination 2M'/N' of the non-rattlers and rattler fraction (N - N')/N at every snapshot, mean +- sd "
        "over specimens (table snapshot_bulk.csv).*\n\n"
     << "![q/p of every specimen](figures/qp_all.png)\n\n*q/p of every specimen against eps11.*\n\n"
     << "## Entropies\n\n"
     << "![H^cs grid](figures/hcs_grid.png)\n\n*H^cs = -KL(p || q^cs) of every micro quantity against eps11 (0 = the critical-state distribution).*\n\n"
     << "![H^cs particle deviator stress](figures/hcs_particle_deviator.png)\n\n"
     << "![H^u of the joint particle velocity](figures/hu_particle_velocity.png)\n\n"
     << "![densities](figures/density_particle_pressure.png) ![densities](figures/density_void_rotation.png)\n\n"
     << "## Stationarity, ergodicity, convergence\n"
     << st_text << zero_text
     << "\n## Assembly\n\n![assembly](figures/assembly_dense.svg)\n\n*Final dense specimen: disks by species, force chains (width ~ normal force), voids.*\n";
  return md.str();
}

}  // namespace gran::report

// study-report: plot-ready tables (CSV) and the Markdown report of a study run (study.md 7).
// Figures are drawn from the tables by scripts/figures.sh (gnuplot); the report embeds them with
// the stationarity tables and the provenance of the run.
#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "io/atomic_file.hpp"
#include "formats/entropy_file.hpp"
#include "formats/stationarity_file.hpp"
#include "report.hpp"
#include "study/bulk_series.hpp"

using json = nlohmann::json;
using gran::DataError;
using gran::stationarity_file::Results;
using gran::stationarity_file::ZeroRow;
using gran::kForward;
using gran::kReverse;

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

// Strain measure of each phase in the reaches-zero matrix (issue 17): forward = eps11 (%);
// reverse = strain since the reversal, eps11_rev - eps11 (%), so the reverse phase also counts
// up from 0 (the former "29.9" is 0.1 % after the reversal at 30 %).
struct PhaseStrain {
  std::map<std::string, double> reversal;  // density -> eps11 at the reversal (fraction)
  double operator()(const std::string& d, int phase, double eps) const {
    if (phase != kReverse) return 100 * eps;
    auto it = reversal.find(d);
    return 100 * ((it == reversal.end() ? 0.0 : it->second) - eps);
  }
};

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

std::string reaches_zero_section(const Results& r, const PhaseStrain& ps) {
  std::ostringstream o;
  o << "\n## Strain at which H^cs reaches 0\n\nFirst snapshot from which every later 95 % CI of H^cs covers 0. Forward: "
       "eps11 in %; reverse: strain since the reversal, eps11(reversal) - eps11, in % (both count up along the phase's path). "
       "fwd/rev = forward/reverse phase; '<= s' = covered from the first snapshot on; 'not reached' = the last snapshot's CI excludes 0; '-' = estimator not "
       "applied; 'w/o CI' = snapshots skipped for want of H^cs (e.g. KL = inf) or of its CI; 'ref' = reached only inside "
       "the q^cs window (p is part of q^cs there). Families agree when their brackets (last excluding snapshot, first covering "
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
       "in_reference_window,snapshots,snapshots_without_ci\n";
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
        << b->z.snapshots << "," << b->z.skipped << "\n";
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
  if (r.contains("convergence")) {
    o << "\n### Dense vs loose critical state\n\n| phase | quantity | dense mean [CI] | loose mean [CI] | Welch p | equal |\n|---|---|---|---|---|---|\n";
    for (const char* ph : {"forward", "reverse"}) {
      const json& c = r["convergence"][ph];
      if (c.is_null()) continue;
      for (const char* q : {"stress_ratio", "void_ratio", "fabric_anisotropy", "coordination"}) {
        const json& x = c[q];
        auto side = [&](const json& s) { return s.is_null() ? std::string("n/a") : fmt(s["mean"]) + " " + (s.contains("mean_ci") ? fmt(s["mean_ci"]) : ""); };
        o << "| " << ph << " " << 100 * c["window"][0].get<double>() << "-" << 100 * c["window"][1].get<double>() << " % | " << q << " | "
          << side(x["dense"]) << " | " << side(x["loose"]) << " | "
          << (x.contains("equal_means") ? fmt(x["equal_means"]["p_value"]) : "n/a") << " | "
          << (x.contains("equal_means") ? fmt(x["equal_means"]["equal"]) : "n/a") << " |\n";
      }
    }
  }
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> dense, loose, dense_micro, loose_micro, entropy;
  std::string stationarity, out_dir;
  double bin = 0.25;
  std::vector<double> density_strains{0, 2, 10, 30};  // percent
  return gran::cli::run(argc, argv, "study-report",
      "Tables (CSV) and the Markdown report of a study run; figures come from scripts/figures.sh",
      [&](CLI::App& app) {
        app.add_option("--dense", dense, "dense trajectories (biaxial-load)");
        app.add_option("--loose", loose, "loose trajectories (biaxial-load)");
        app.add_option("--dense-micro", dense_micro, "dense micro files (extract-micro), for density plots");
        app.add_option("--loose-micro", loose_micro, "loose micro files (extract-micro), for density plots");
        app.add_option("--entropy", entropy, "entropy-estimate JSON files ([DENSITY=]FILE; default density: the file's folder name)");
        app.add_option("--stationarity", stationarity, "stationarity-test JSON");
        app.add_option("--bin", bin, "eps11 bin width (%) of the mean curves")->check(gran::cli::Real(0.01, 10.0));
        app.add_option("--density-strains", density_strains, "forward eps11 (%) of the density plots")->check(gran::cli::Real(-90, 90));
        app.add_option("--out-dir", out_dir, "study output folder (writes tables/ and report.md)")->required()
            ->group(gran::cli::kOutputGroup);
      },
      [&](gran::cli::Context& ctx) {
        namespace fs = std::filesystem;
        // Every input is read and checked, every table made, before the output folder is touched:
        // a bad input leaves existing tables and report as they were.
        std::vector<gran::report::SeriesRow> rows;
        auto load = [&](const std::vector<std::string>& files, const std::string& d) {
          int k = 0;
          for (auto& f : files) {
            ctx.add_input(f);
            auto r = gran::report::series_rows(gran::study::read_bulk_series(f), d, ++k);
            rows.insert(rows.end(), r.begin(), r.end());
          }
        };
        load(dense, "dense");
        load(loose, "loose");
        std::vector<std::pair<std::string, std::string>> tables;  // file under tables/, content
        tables.emplace_back("qp_all.csv", gran::report::all_specimens_csv(rows));
        tables.emplace_back("series_mean.csv", gran::report::mean_series_csv(rows, bin / 100));
        PhaseStrain ps;  // reversal strain per density: the largest forward eps11 of its specimens
        for (auto& r : rows)
          if (r.phase == kForward) ps.reversal[r.density] = std::max(ps.reversal[r.density], r.strain);
        std::string st_text = "\n(no stationarity-test output given)\n", zero_text;
        if (!stationarity.empty()) {
          ctx.add_input(stationarity);
          const gran::stationarity_file::Document st = gran::stationarity_file::read(stationarity);
          try {
            st_text = stationarity_section(st.results);
            if (st.results.entropy_zero && !st.results.entropy_zero->empty()) {
              zero_text = reaches_zero_section(st.results, ps);
              tables.emplace_back("hcs_reaches_zero.csv", reaches_zero_csv(st.results, ps));
            }
          } catch (const json::exception& e) {
            throw DataError(stationarity, std::string("unexpected structure (") + e.what() + ")");
          }
        }
        std::string entropy_rows;
        for (auto& arg : entropy) {  // [DENSITY=]FILE; without a label the file's folder names the density
          const auto eq = arg.find('=');
          const std::string f = eq == std::string::npos ? arg : arg.substr(eq + 1);
          std::string d = eq == std::string::npos ? fs::absolute(f).parent_path().filename().string() : arg.substr(0, eq);
          ctx.add_input(f);
          entropy_rows += gran::report::entropy_csv(d, gran::entropy_file::read(f).results);
        }
        if (!entropy_rows.empty()) tables.emplace_back("entropy.csv", gran::report::entropy_csv_header() + entropy_rows);
        for (auto& f : dense_micro) ctx.add_input(f);
        for (auto& f : loose_micro) ctx.add_input(f);
        // densities of two quantities at several forward strains (study.md 7)
        for (const char* q : {"particles/stress_pressure", "voids/rotation"}) {
          std::string csv;  // both densities in one table, one header
          for (auto [d, files] : {std::pair{"dense", &dense_micro}, std::pair{"loose", &loose_micro}}) {
            if (files->empty()) continue;
            std::vector<gran::micro_file::QuantityFrames> m;
            for (auto& f : *files) m.push_back(gran::micro_file::read_quantity(f, q));
            std::vector<double> fr;
            for (double e : density_strains) fr.push_back(e / 100);
            csv += gran::report::density_csv(d, q, m, fr, 60);
          }
          std::string name = std::string(q);
          std::replace(name.begin(), name.end(), '/', '_');
          if (!csv.empty()) tables.emplace_back("density_" + name + ".csv", "density,quantity,strain_percent,x,pdf,bin_width\n" + csv);
        }
        tables.emplace_back("README.md", gran::report::tables_readme(bin / 100));
        for (auto& [name, text] : tables) ctx.check_output(out_dir + "/tables/" + name);
        ctx.check_output(out_dir + "/report.md");
        ctx.check_output(out_dir + "/provenance.json");
        std::error_code ec;
        fs::create_directories(out_dir + "/tables", ec);
        if (ec) throw DataError(out_dir, "cannot create tables/: " + ec.message());
        for (auto& [name, text] : tables) ctx.add_output(out_dir + "/tables/" + name);
        ctx.add_output(out_dir + "/report.md");
        ctx.add_output(out_dir + "/provenance.json");
        for (auto& [name, text] : tables) gran::io::write_text_atomic(out_dir + "/tables/" + name, text);

        std::ostringstream md;
        md << "# Critical state of a 2D granular assembly: convergence, stationarity and disorder\n\n"
           << "Reproduction of Kuhn (2016, Geotechnique 66(11)) with this toolkit. " << dense.size() << " dense and "
           << loose.size() << " loose specimens. Reduced units (d_s = 1, rho = 1, p0 = 1); stress and strain compression positive; "
           << "eps11 in percent. Tables behind the figures: [tables/](tables/README.md); provenance of every step "
              "(tools, versions, options, inputs): [provenance.json](provenance.json).\n\n"
           << "**Contents**: [Bulk response](#bulk-response) · [Entropies](#entropies) · "
              "[Stationarity, ergodicity, convergence](#stationarity-ergodicity-convergence) · "
           << (zero_text.empty() ? "" : "[Strain at which H^cs reaches 0](#strain-at-which-hcs-reaches-0) · ")
           << "[Assembly](#assembly)\n\n"
           << "## Bulk response\n\n"
           << "![stress ratio](figures/bulk_means.png)\n\n*Mean over specimens of q/p, void ratio e, fabric anisotropy F11-F22 and "
              "coordination 2M/N against eps11, forward (solid) and reversal (dashed).*\n\n"
           << "![q/p of every specimen](figures/qp_all.png)\n\n*q/p of every specimen against eps11.*\n\n"
           << "## Entropies\n\n"
           << "![H^cs grid](figures/hcs_grid.png)\n\n*H^cs = -KL(p || q^cs) of every micro quantity against eps11 (0 = the critical-state distribution).*\n\n"
           << "![H^cs particle deviator stress](figures/hcs_particle_deviator.png)\n\n"
           << "![H^u of the joint particle velocity](figures/hu_particle_velocity.png)\n\n"
           << "![densities](figures/density_particle_pressure.png) ![densities](figures/density_void_rotation.png)\n\n"
           << "## Stationarity, ergodicity, convergence\n"
           << st_text << zero_text
           << "\n## Assembly\n\n![assembly](figures/assembly_dense.svg)\n\n*Final dense specimen: disks by species, force chains (width ~ normal force), voids.*\n";
        gran::io::write_text_atomic(out_dir + "/report.md", md.str());
        gran::io::write_text_atomic(out_dir + "/provenance.json", ctx.provenance().dump(1) + "\n");
        ctx.progress("wrote " + out_dir + "/report.md and tables/");
        return 0;
      });
}

// stationarity-test: bulk stationarity, ergodicity and dense-vs-loose convergence of the critical
// state (study.md section 6) from the bulk series of biaxial-load trajectories, plus the strain
// at which each micro quantity's H^cs reaches zero (from entropy-estimate JSON). Verdicts are
// data (exit 0); --fail-on-reject turns a rejected equality into exit 3.
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <tuple>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "formats/h5md.hpp"
#include "geometry/bulk.hpp"
#include "io/atomic_file.hpp"
#include "stats/stationarity.hpp"

using gran::DataError;
using gran::UsageError;
using json = nlohmann::json;

namespace {

std::pair<double, double> parse_window(const std::string& s, const std::string& opt) {
  auto k = s.find(':');
  try {
    if (k == std::string::npos) throw std::invalid_argument("");
    double a = std::stod(s.substr(0, k)), b = std::stod(s.substr(k + 1));
    if (!(b > a) || !std::isfinite(a) || !std::isfinite(b)) throw std::invalid_argument("");
    return {a / 100, b / 100};
  } catch (const std::exception&) {
    throw UsageError(opt + ": expected LO:HI in percent with LO < HI, got '" + s + "'");
  }
}

gran::stats::SpecimenSeries load_series(const std::string& path) {
  auto t = gran::h5md::read_trajectory(path);
  if (t.series.empty()) throw DataError(path, "no bulk series (/observables): not a biaxial-load trajectory?");
  gran::stats::SpecimenSeries s;
  s.name = path;
  for (auto& b : t.series) {
    const double p = gran::geometry::mean_stress(b.stress);
    if (!(p > 0)) continue;  // a sample with no contact stress carries no stress ratio
    s.strain.push_back(b.strain.x());
    s.phase.push_back(b.phase);
    s.stress_ratio.push_back(gran::geometry::deviator_stress(b.stress) / p);
    s.void_ratio.push_back(b.void_ratio);
    s.fabric_anisotropy.push_back(b.fabric(0, 0) - b.fabric(1, 1));
    s.coordination.push_back(b.coordination);
  }
  return s;
}

// Entropy tables: rows with quantity, estimator, phase, strain, H_cs and its CI -> the strain at
// which H^cs reaches 0 (with its bracket) per curve, and the agreement between families per
// density, quantity and phase. An --entropy argument LABEL=FILE names the density (default: the
// file); several files may share a label (e.g. one per family), a family only once per label.
json entropy_zero_strains(const std::vector<std::string>& args, json& agreement) {
  struct Curve {
    std::string file;
    std::vector<std::array<double, 3>> rows;  // strain, lo, hi
    int without_ci = 0;
    std::vector<double> ref;  // recorded strains of the q^cs frames of this phase, sorted
  };
  // (label, quantity, phase) -> estimator -> curve
  std::map<std::tuple<std::string, std::string, int>, std::map<std::string, Curve>> curves;
  for (auto& arg : args) {
    const auto eq = arg.find('=');
    const std::string label = eq == std::string::npos ? arg : arg.substr(0, eq);
    const std::string f = eq == std::string::npos ? arg : arg.substr(eq + 1);
    json j = json::parse(gran::io::read_text(f), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("results") || !j["results"].is_array())
      throw DataError(f, "not an entropy-estimate JSON file (no results)");
    // recorded strains of the q^cs frames per phase (parameters[.resolved].q_cs_frames)
    std::vector<double> ref[3];
    const json* qcs = nullptr;
    if (j.contains("parameters") && j["parameters"].is_object()) {
      const json& p = j["parameters"];
      if (p.contains("q_cs_frames")) qcs = &p["q_cs_frames"];
      else if (p.contains("resolved") && p["resolved"].is_object() && p["resolved"].contains("q_cs_frames"))
        qcs = &p["resolved"]["q_cs_frames"];
    }
    if (qcs && qcs->is_object())
      for (int ph : {1, 2}) {
        const char* key = ph == 1 ? "forward" : "reverse";
        if (!qcs->contains(key) || !(*qcs)[key].is_object() || !(*qcs)[key].contains("frames")) continue;
        for (auto& fr : (*qcs)[key]["frames"])
          if (fr.is_object() && fr.contains("recorded_strain_pct") && fr["recorded_strain_pct"].is_number())
            ref[ph].push_back(fr["recorded_strain_pct"].get<double>() / 100);
        std::sort(ref[ph].begin(), ref[ph].end());
      }
    for (auto& r : j["results"]) {
      if (!r.is_object() || !r.contains("H_cs")) continue;
      if (!r.contains("phase") || !r["phase"].is_number_integer()) continue;
      std::string q = r.value("quantity", "?"), est = r.value("estimator", "?");
      int ph = r["phase"];
      if (ph != 1 && ph != 2) continue;  // preparation frames are not on the loading path
      double e = r.contains("strain") && r["strain"].is_number() ? r["strain"].get<double>() : NAN;
      if (!std::isfinite(e)) continue;
      double lo = NAN, hi = NAN;
      if (r["H_cs"].is_number() && r.contains("H_cs_ci") && r["H_cs_ci"].is_array() && r["H_cs_ci"].size() == 2 &&
          r["H_cs_ci"][0].is_number() && r["H_cs_ci"][1].is_number()) {
        lo = r["H_cs_ci"][0]; hi = r["H_cs_ci"][1];
      }
      auto& c = curves[{label, q, ph}][est];  // a curve with no usable snapshot still gets its row
      if (c.file.empty()) { c.file = f; c.ref = ref[ph]; }
      else if (c.file != f)
        throw DataError(f, "family " + est + " of " + q + " is also in " + c.file + " under the label " + label);
      if (std::isfinite(lo) && std::isfinite(hi)) c.rows.push_back({e, lo, hi});
      else ++c.without_ci;  // skipped: a snapshot without H^cs or its CI cannot say whether it covers 0
    }
  }
  json out = json::array();
  agreement = json::array();
  for (auto& [key, by_est] : curves) {
    auto& [label, q, ph] = key;
    std::vector<std::pair<std::string, gran::stats::ZeroReach>> fam, fam_pre;
    bool have_ref = false;
    for (auto& [est, c] : by_est) {
      // order along the loading path: forward by increasing eps11, reverse by decreasing eps11
      const bool rev = ph == 2;
      std::sort(c.rows.begin(), c.rows.end(), [rev](auto& a, auto& b) { return rev ? a[0] > b[0] : a[0] < b[0]; });
      std::vector<double> e, lo, hi;
      for (auto& r : c.rows) { e.push_back(r[0]); lo.push_back(r[1]); hi.push_back(r[2]); }
      auto z = gran::stats::reach_zero(e, lo, hi);
      z.skipped = static_cast<std::size_t>(c.without_ci);
      fam.emplace_back(est, z);
      json row = {{"file", c.file}, {"density", label}, {"quantity", q}, {"estimator", est}, {"phase", ph}};
      row["strain_H_cs_zero"] = z.reached ? json(z.strain) : json(nullptr);
      row["reach"] = gran::stats::zero_reach_json(z);
      // reached only inside the q^cs window: H^cs ~ 0 there by construction (p is part of q^cs)
      row["reach"]["in_reference_window"] =
          z.reached && !c.ref.empty() && z.strain >= c.ref.front() - 1e-9 && z.strain <= c.ref.back() + 1e-9;
      // the same on the snapshots before the q^cs window only (along the path), where H^cs ~ 0
      // is evidence of convergence and not of p being part of q^cs
      if (!c.ref.empty()) {
        have_ref = true;
        std::vector<double> e2, lo2, hi2;
        for (std::size_t k = 0; k < e.size(); ++k)
          if (rev ? e[k] > c.ref.back() + 1e-9 : e[k] < c.ref.front() - 1e-9) {
            e2.push_back(e[k]); lo2.push_back(lo[k]); hi2.push_back(hi[k]);
          }
        auto zp = gran::stats::reach_zero(e2, lo2, hi2);
        zp.skipped = z.skipped;  // an upper bound: the skipped snapshots are not split by window
        row["reach_before_reference"] = gran::stats::zero_reach_json(zp);
        fam_pre.emplace_back(est, zp);
      } else {
        row["reach_before_reference"] = nullptr;
      }
      out.push_back(row);
    }
    json a = gran::stats::family_agreement(fam, ph == 2);
    a["before_reference"] = have_ref ? gran::stats::family_agreement(fam_pre, ph == 2) : json(nullptr);
    a["density"] = label;
    a["quantity"] = q;
    a["phase"] = ph;
    agreement.push_back(a);
  }
  return out;
}

void collect_rejections(const json& j, std::vector<std::string>& out, const std::string& where) {
  if (j.is_object()) {
    if (j.contains("equal") && j["equal"].is_boolean() && !j["equal"].get<bool>()) out.push_back(where);
    for (auto& [k, v] : j.items()) collect_rejections(v, out, where + "/" + k);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) collect_rejections(j[i], out, where + "/" + std::to_string(i));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> dense, loose, entropy, intervals{"20:25", "25:30"};
  std::string out = "-", time_window = "20:30", fwd = "25:30", rev = "1:5";
  gran::stats::StationarityOptions o;
  double ens_pct = 25;
  bool fail_on_reject = false;
  return gran::cli::run(argc, argv, "stationarity-test",
      "Bulk stationarity, ergodicity and dense/loose convergence of the critical state (study.md 6).\n"
      "Strains on the command line are in percent of eps11 (compression positive).",
      [&](CLI::App& app) {
        app.add_option("--dense", dense, "biaxial-load trajectories of the dense specimens");
        app.add_option("--loose", loose, "biaxial-load trajectories of the loose specimens");
        app.add_option("--entropy", entropy, "entropy-estimate JSON files ([LABEL=]FILE): strain where H^cs reaches 0 within its CI");
        app.add_option("-o,--output", out, "output JSON ('-' = stdout)")->group(gran::cli::kOutputGroup);
        app.add_option("--intervals", intervals, "forward strain intervals LO:HI (%) compared for stationarity");
        app.add_option("--ensemble-strain", ens_pct, "eps11 (%) of the ensemble statistics (ergodicity)")->check(gran::cli::Real(-90, 90));
        app.add_option("--time-window", time_window, "eps11 window LO:HI (%) of the time statistics (ergodicity)");
        app.add_option("--forward-window", fwd, "forward critical-state window LO:HI (%) for dense vs loose");
        app.add_option("--reverse-window", rev, "critical-state window LO:HI (%) at the end of the reversal");
        app.add_option("--alpha", o.alpha, "significance level of the equality tests")->check(gran::cli::Real(1e-6, 0.5));
        app.add_option("--level", o.level, "confidence level of intervals")->check(gran::cli::Real(0.5, 0.9999));
        app.add_option("--bootstrap", o.bootstrap_reps, "bootstrap resamples")->check(gran::cli::Integer(100, 1000000));
        app.add_option("--seed", o.seed, "bootstrap and synthetic-series seed, 0 .. 2^63-1")->check(gran::cli::Seed());
        app.add_option("--batches", o.batches, "batches per specimen window of the batch-means cross-check")->check(gran::cli::Integer(2, 1000));
        app.add_option("--size-reps", o.size_reps, "replicates of the synthetic size check of the equal-means test (0 = skip)")
            ->check(gran::cli::Integer(0, 1000000));
        app.add_option("--max-splits", o.max_splits, "specimen-halves splits of the size check on the data (all if fewer)")
            ->check(gran::cli::Integer(1, 1000000));
        app.add_flag("--fail-on-reject", fail_on_reject, "exit 3 when any equality test rejects at alpha");
      },
      [&](gran::cli::Context& ctx) {
        ctx.add_output(out);
        if (dense.empty() && loose.empty() && entropy.empty())
          throw UsageError("give trajectories with --dense and/or --loose (and/or entropy tables with --entropy)");
        o.intervals.clear();
        for (auto& s : intervals) o.intervals.push_back(parse_window(s, "--intervals"));
        o.time_window = parse_window(time_window, "--time-window");
        o.forward_cs_window = parse_window(fwd, "--forward-window");
        o.reverse_cs_window = parse_window(rev, "--reverse-window");
        o.ensemble_strain = ens_pct / 100;
        ctx.set_seed(o.seed);
        json results;
        std::vector<gran::stats::SpecimenSeries> D, L;
        for (auto& f : dense) { ctx.add_input(f); D.push_back(load_series(f)); }
        for (auto& f : loose) { ctx.add_input(f); L.push_back(load_series(f)); }
        for (auto& f : entropy) ctx.add_input(f.find('=') == std::string::npos ? f : f.substr(f.find('=') + 1));
        try {
          if (!D.empty()) results["dense"] = gran::stats::stationarity_and_ergodicity(D, o);
          if (!L.empty()) results["loose"] = gran::stats::stationarity_and_ergodicity(L, o);
          if (!D.empty() || !L.empty()) results["convergence"] = gran::stats::convergence(D, L, o);
        } catch (const std::invalid_argument& e) {
          throw DataError(e.what());
        }
        if (!entropy.empty()) {
          json agreement;
          results["entropy_zero"] = entropy_zero_strains(entropy, agreement);
          results["entropy_zero_agreement"] = agreement;
        }
        std::vector<std::string> rejected;
        collect_rejections(results, rejected, "");
        results["rejected"] = rejected;
        json doc = {{"schema", "stationarity-test/2"},
                    {"provenance", ctx.provenance()},
                    {"parameters", ctx.options()},
                    {"units", "strains are fractions of eps11 (compression positive); q/p dimensionless; "
                              "q = s11 - s22, p = (s11 + s22)/2; null = not computable (see README)"},
                    {"results", results}};
        gran::io::write_text_atomic(out, doc.dump(1) + "\n");
        ctx.progress(std::to_string(rejected.size()) + " equality test(s) rejected at alpha = " + std::to_string(o.alpha));
        return (fail_on_reject && !rejected.empty()) ? 3 : 0;
      });
}

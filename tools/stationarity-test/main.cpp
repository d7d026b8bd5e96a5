// stationarity-test: bulk stationarity, ergodicity and dense-vs-loose convergence of the critical
// state (study.md section 6) from the bulk series of biaxial-load trajectories, plus the strain
// at which each micro quantity's H^cs reaches zero (from entropy-estimate JSON). Verdicts are
// data (exit 0); --fail-on-reject turns a rejected equality into exit 3.
// parse -> read (study::read_bulk_series, entropy_file::read) -> stats / study::hcs_reaches_zero
// -> write (stationarity_file).
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "formats/entropy_file.hpp"
#include "formats/micro_file.hpp"
#include "formats/stationarity_file.hpp"
#include "stats/stationarity.hpp"
#include "study/bulk_series.hpp"
#include "study/hcs_zero.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> dense, loose, dense_micro, loose_micro, entropy, intervals{"20:25", "25:30"};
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
        app.add_option("--dense-micro", dense_micro,
                       "extract-micro files of the dense specimens: dense vs loose also on the snapshots' own bulk measures "
                       "(convergence_snapshots; the network the micro quantities come from, e.g. under a rate schedule)");
        app.add_option("--loose-micro", loose_micro, "extract-micro files of the loose specimens (see --dense-micro)");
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
        if (dense.empty() && loose.empty() && dense_micro.empty() && loose_micro.empty() && entropy.empty())
          throw UsageError(
              "give trajectories with --dense and/or --loose (and/or micro files with --dense-micro/--loose-micro, entropy "
              "tables with --entropy)");
        o.intervals.clear();
        for (auto& s : intervals) o.intervals.push_back(parse_window(s, "--intervals"));
        o.time_window = parse_window(time_window, "--time-window");
        o.forward_cs_window = parse_window(fwd, "--forward-window");
        o.reverse_cs_window = parse_window(rev, "--reverse-window");
        o.ensemble_strain = ens_pct / 100;
        ctx.set_seed(o.seed);
        gran::stationarity_file::Document doc;
        auto& results = doc.results;
        std::vector<gran::stats::SpecimenSeries> D, L;
        for (auto& f : dense) { ctx.add_input(f); D.push_back(gran::study::specimen_series(f, gran::study::read_bulk_series(f))); }
        for (auto& f : loose) { ctx.add_input(f); L.push_back(gran::study::specimen_series(f, gran::study::read_bulk_series(f))); }
        // the snapshots' own bulk measures (extract-micro): one "series" of a few samples per specimen
        auto snapshot_series = [&](const std::string& f) {
          ctx.add_input(f);
          gran::stats::SpecimenSeries s;
          s.name = f;
          const gran::micro_file::MicroFile file = gran::micro_file::open(f);
          s.strain = file.eps11;
          s.phase = file.phase;
          const auto m = [&](const char* q) {
            const auto fr = gran::micro_file::read_bulk_measure(file, q);
            std::vector<double> v;
            for (const auto& x : fr.values) v.push_back(x.at(0));
            return v;
          };
          s.stress_ratio = m("q_over_p");
          s.void_ratio = m("void_ratio");
          s.fabric_anisotropy = m("fabric_anisotropy");
          s.coordination = m("coordination");
          s.coordination_rattler_free = m("coordination_rattler_free");
          return s;
        };
        std::vector<gran::stats::SpecimenSeries> Dm, Lm;
        for (auto& f : dense_micro) Dm.push_back(snapshot_series(f));
        for (auto& f : loose_micro) Lm.push_back(snapshot_series(f));
        // an --entropy argument LABEL=FILE names the density (default: the file)
        std::vector<gran::study::EntropyInput> tables;
        for (auto& arg : entropy) {
          const auto eq = arg.find('=');
          const std::string f = eq == std::string::npos ? arg : arg.substr(eq + 1);
          ctx.add_input(f);
          tables.push_back({eq == std::string::npos ? arg : arg.substr(0, eq), f, {}});
        }
        try {
          if (!D.empty()) results.dense = gran::stats::stationarity_and_ergodicity(D, o);
          if (!L.empty()) results.loose = gran::stats::stationarity_and_ergodicity(L, o);
          if (!D.empty() || !L.empty()) results.convergence = gran::stats::convergence(D, L, o);
          if (!Dm.empty() || !Lm.empty()) results.convergence_snapshots = gran::stats::convergence(Dm, Lm, o, true);
        } catch (const std::invalid_argument& e) {
          throw DataError(e.what());
        }
        if (!tables.empty()) {
          for (auto& t : tables) t.doc = gran::entropy_file::read(t.file);
          auto z = gran::study::hcs_reaches_zero(tables);
          results.entropy_zero = std::move(z.rows);
          results.agreement = std::move(z.agreement);
        }
        gran::stationarity_file::collect_rejections(gran::stationarity_file::results_json(results), results.rejected);
        doc.provenance = ctx.provenance();
        doc.parameters = ctx.options();
        doc.units = "strains are fractions of eps11 (compression positive); q/p dimensionless; "
                    "q = s11 - s22, p = (s11 + s22)/2; null = not computable (see README)";
        gran::stationarity_file::write(out, doc);
        const auto& rejected = results.rejected;
        ctx.progress(std::to_string(rejected.size()) + " equality test(s) rejected at alpha = " + std::to_string(o.alpha));
        return (fail_on_reject && !rejected.empty()) ? 3 : 0;
      });
}

// study-report: plot-ready tables (CSV) and the Markdown report of a study run (study.md 7).
// Figures are drawn from the tables by scripts/figures.sh (gnuplot); the report embeds them with
// the stationarity tables and the provenance of the run.
// parse -> read (study::read_bulk_series, micro_file, entropy_file, stationarity_file) ->
// tabulate and render (study/report_tables, study/report_markdown) -> write (atomic).
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "formats/entropy_file.hpp"
#include "formats/h5md.hpp"
#include "formats/stationarity_file.hpp"
#include "io/atomic_file.hpp"
#include "study/bulk_series.hpp"
#include "study/report_markdown.hpp"
#include "study/report_tables.hpp"

using json = nlohmann::json;
using gran::DataError;
using gran::kForward;
using gran::kReverse;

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
        gran::report::Loading loading;
        auto load = [&](const std::vector<std::string>& files, const std::string& d) {
          int k = 0;
          for (auto& f : files) {
            ctx.add_input(f);
            auto r = gran::report::series_rows(gran::study::read_bulk_series(f), d, ++k);
            rows.insert(rows.end(), r.begin(), r.end());
            const gran::h5md::Trajectory t = gran::h5md::read_frame(f, 0);
            const nlohmann::json& b = t.parameters.value("biaxial-load", nlohmann::json::object());
            auto put = [&](std::set<double>& set, const char* key) {
              if (b.contains(key) && b[key].is_number()) set.insert(b[key].get<double>());
            };
            put(loading.inertial_number, "inertial-number");
            // under a rate schedule the snapshots are taken at the slow rate
            const bool schedule = gran::study::has_rate_schedule(b);
            put(loading.snapshot_inertial_number, schedule ? "slow-inertial-number" : "inertial-number");
            if (schedule) put(loading.slow_strain, "slow-strain");
            put(loading.kappa, "kappa");
            put(loading.dt_fraction, "dt-fraction");
            put(loading.damping, "damping");
            if (!t.frames.empty()) loading.particles.insert(t.frames[0].assembly.size());
          }
        };
        load(dense, "dense");
        load(loose, "loose");
        const std::string loading_text = gran::report::loading_section(loading);
        std::vector<std::pair<std::string, std::string>> tables;  // file under tables/, content
        tables.emplace_back("qp_all.csv", gran::report::all_specimens_csv(rows));
        tables.emplace_back("series_mean.csv", gran::report::mean_series_csv(rows, bin / 100));
        gran::report::PhaseStrain ps;  // reversal strain per density: the largest forward eps11 of its specimens
        for (auto& r : rows)
          if (r.phase == kForward) ps.reversal[r.density] = std::max(ps.reversal[r.density], r.strain);
        std::string st_text = "\n(no stationarity-test output given)\n", zero_text;
        if (!stationarity.empty()) {
          ctx.add_input(stationarity);
          const gran::stationarity_file::Document st = gran::stationarity_file::read(stationarity);
          try {
            st_text = gran::report::stationarity_section(st.results);
            if (st.results.entropy_zero && !st.results.entropy_zero->empty()) {
              zero_text = gran::report::reaches_zero_section(st.results, ps);
              tables.emplace_back("hcs_reaches_zero.csv", gran::report::reaches_zero_csv(st.results, ps));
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
        // the snapshots' own bulk measures (the network the micro quantities come from)
        {
          std::string csv;
          for (auto [d, files] : {std::pair{"dense", &dense_micro}, std::pair{"loose", &loose_micro}}) {
            if (files->empty()) continue;
            std::vector<std::pair<std::string, std::vector<gran::micro_file::QuantityFrames>>> m;
            for (const auto& q : gran::report::snapshot_bulk_measures()) m.emplace_back(q, std::vector<gran::micro_file::QuantityFrames>{});
            for (auto& path : *files) {  // each file opened once for all its measures
              const gran::micro_file::MicroFile f = gran::micro_file::open(path);
              for (auto& [q, frames] : m) frames.push_back(gran::micro_file::read_bulk_measure(f, q));
            }
            csv += gran::report::snapshot_bulk_csv(d, m);
          }
          if (!csv.empty()) tables.emplace_back("snapshot_bulk.csv", "density,phase,strain_percent,quantity,n,mean,sd\n" + csv);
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

        gran::io::write_text_atomic(out_dir + "/report.md",
                                    gran::report::report_markdown(dense.size(), loose.size(), loading_text, st_text, zero_text));
        gran::io::write_text_atomic(out_dir + "/provenance.json", ctx.provenance().dump(1) + "\n");
        ctx.progress("wrote " + out_dir + "/report.md and tables/");
        return 0;
      });
}

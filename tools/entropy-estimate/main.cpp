// entropy-estimate: H, H^u = -KL(p||q^u) and H^cs = -KL(p||q^cs) (study.md section 5) by the
// discrete plug-in, binning, kernel density, m-spacing, Voronoi and kNN families (libcore/entropy,
// formulas and sources in libcore/entropy/ESTIMATORS.md), with seeded confidence intervals.
// Two modes: plain samples (--samples, text or HDF5 dataset) or the study (--study micro files of
// one density, pooled per snapshot, q^cs pooled over the critical-state windows); a study can be
// fanned out (--piece K/N per process, then --merge of the pieces; study/entropy_pieces.hpp).
// parse -> read (formats: samples, micro_file, boxes_file) -> gran::entropy::estimate_all or the
// study driver gran::study::run_study -> write (entropy_file JSON + CSV, boxes_file; atomic).
#include <cmath>
#include <limits>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "entropy/estimate.hpp"
#include "formats/boxes_file.hpp"
#include "formats/entropy_file.hpp"
#include "formats/micro_file.hpp"
#include "formats/samples.hpp"
#include "io/atomic_file.hpp"
#include "study/boxes.hpp"
#include "study/entropy_pieces.hpp"
#include "study/entropy_study.hpp"

using gran::DataError;
using gran::UsageError;
using gran::entropy::Axis;
using gran::entropy::Box;
using gran::entropy::Samples;
using json = nlohmann::json;

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string t;
  std::istringstream in(s);
  while (std::getline(in, t, sep))
    if (!t.empty()) out.push_back(t);
  return out;
}

std::pair<double, double> parse_range(const std::string& s, const std::string& what) {
  const auto k = s.find(':');
  try {
    if (k == std::string::npos) throw std::invalid_argument("");
    const std::string a = s.substr(0, k), b = s.substr(k + 1);
    auto full = [](const std::string& t) -> double {
      const double inf = std::numeric_limits<double>::infinity();
      if (t == "-inf") return -inf;
      if (t == "inf" || t == "+inf") return inf;
      if (t == "pi") return M_PI;
      std::size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size()) throw std::invalid_argument(t);
      return v;
    };
    const double lo = full(a), hi = full(b);
    if (!(hi > lo)) throw std::invalid_argument("");
    return {lo, hi};
  } catch (const std::exception&) {
    throw UsageError(what + ": expected LO:HI with LO < HI, got '" + s + "'");
  }
}

// --boxes-from: each quantity's Omega from the pooled range of all frames of all files
// (study/boxes.hpp, choose_axis), written as a boxes file for --boxes.
int write_boxes(gran::cli::Context& ctx, const std::vector<std::string>& paths, const std::string& out) {
  std::vector<gran::micro_file::MicroFile> files;
  for (const auto& p : paths) { ctx.add_input(p); files.push_back(gran::micro_file::open(p)); }
  gran::boxes_file::Document doc;
  for (const auto& q : gran::study::data_ranges(files)) {
    std::vector<gran::boxes_file::Entry> axes;
    for (const auto& r : q.range) {
      gran::boxes_file::Entry e;
      e.axis = gran::study::choose_axis(q.stated, r, gran::study::kBoxPad);
      if (r.n) { e.data_min = r.min; e.data_max = r.max; }
      e.n = r.n;
      e.stated = q.stated.axis;
      axes.push_back(e);
    }
    if (!axes.empty()) doc.boxes[q.quantity] = axes;
  }
  if (doc.boxes.empty()) throw DataError(paths[0], "no micro quantity found in the --boxes-from files");
  doc.rule =
      "open axes: pooled range of all frames of all files, padded by pad x width each side; bounded axes: "
      "stated lower end, upper end max(stated, padded data max); discrete: stated integer box widened to the "
      "observed states; periodic: the period";
  doc.pad = gran::study::kBoxPad;
  doc.files = paths.size();
  doc.provenance = ctx.provenance();
  doc.parameters = ctx.options();
  gran::boxes_file::write(out, doc);
  ctx.progress("wrote " + out + " (" + std::to_string(doc.boxes.size()) + " quantities)");
  return 0;
}

// --merge: the pieces of one fanned-out study run put back together (entropy_pieces.hpp); the
// output is what the run writes in one process, with this merge's provenance (pieces as inputs).
int write_merge(gran::cli::Context& ctx, const std::vector<std::string>& parts, const std::string& out,
                const std::string& csv) {
  std::vector<gran::study::PieceFile> pieces;
  for (const auto& p : parts) {
    ctx.add_input(p);
    pieces.push_back({p, gran::entropy_file::read(p)});
  }
  gran::entropy_file::Document doc = gran::study::merge_pieces(pieces, gran::toolkit_version());
  gran::study::require_a_value(doc.results, parts[0]);
  if (doc.parameters.contains("seed") && doc.parameters["seed"].is_number_unsigned())
    ctx.set_seed(doc.parameters["seed"].get<unsigned long long>());
  bool timings = false;
  for (const auto& r : doc.results) timings |= r.time_s.has_value();
  doc.provenance = ctx.provenance();
  gran::entropy_file::write(out, doc);
  if (!csv.empty()) gran::io::write_text_atomic(csv, gran::entropy_file::csv(doc.results, timings));
  ctx.progress("merged " + std::to_string(parts.size()) + " pieces: " + std::to_string(doc.results.size()) + " records");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string samples, reference, out = "-", csv, piece, piece_snapshots;
  std::vector<std::string> study, boxes, quantities, boxes_from, merge;
  std::string boxes_file, ci_resampling = "specimens";
  std::string estimators = "plugin,binning,kde,spacing,voronoi,knn", periodic, bounded, open_cols, snapshots;
  std::string cs_forward = "25:30", cs_reverse = "1:5", dequantise, ci_kind = "normal";
  bool discrete = false, no_joints = false, timings = false, pooled_neighbours = false;
  gran::entropy::EstimateSpec spec;
  spec.bootstrap = 20;
  unsigned long long seed = 1;
  CLI::Option* estimators_opt = nullptr;
  const CLI::App* cli = nullptr;
  return gran::cli::run(
      argc, argv, "entropy-estimate",
      "Entropies H, H^u = H - ln vol(Omega) and H^cs = -KL(p||q^cs) (nats) of plain samples or of the "
      "study's micro quantities pooled over specimens per snapshot, by the plugin (discrete: Chao-Shen reported; plug-in, Miller-Madow and NSB in the note), "
      "binning (Freedman-Diaconis, Miller-Madow), kde (plug-in bandwidth, LOO), spacing (m-spacings), "
      "voronoi (CGAL cells clipped to Omega) and knn (Kozachenko-Leonenko / Wang-Kulkarni-Verdu) "
      "estimators, with seeded confidence intervals. JSON (schema entropy-estimate/1) and tidy CSV. "
      "NaN/undefined values are written as null with a reason in 'flags'.",
      [&](CLI::App& app) {
        cli = &app;
        app.add_option("--samples", samples, "plain sample: text (whitespace/CSV, one row per observation, '-' = stdin) or FILE.h5:/dataset");
        app.add_option("--reference", reference, "plain q^cs reference sample (same formats)");
        app.add_option("--study", study, "micro files (extract-micro) of all specimens of one density");
        app.add_option("--quantities", quantities, "study: quantities/joints (group/name); default the twenty and the joints")->delimiter(',');
        app.add_flag("--no-joints", no_joints, "study: skip the joint quantities");
        app.add_option("--snapshots", snapshots, "study: frame indices (comma list, A-B ranges); default all");
        app.add_option("--cs-forward", cs_forward,
                       "study: q^cs of forward frames (phase 1) pooled over eps11 in LO:HI percent (comma list of "
                       "windows allowed; a snapshot matches by its nominal strain: tolerance a tenth of the snapshot spacing)");
        app.add_option("--cs-reverse", cs_reverse, "study: q^cs of reverse frames (phase 2), as --cs-forward");
        app.add_option("--ci-resampling", ci_resampling,
                       "study: CI resampling unit: specimens = whole specimens (p and q^cs together; rows of one "
                       "snapshot are dependent), rows = rows as independent (the plain-sample scheme); specimens "
                       "needs >= 6 specimens, else rows with a flag")
            ->check(CLI::IsMember({"specimens", "rows"}));
        app.add_option("--boxes", boxes_file, "study: Omega of every quantity from a boxes file (--boxes-from); --box wins");
        app.add_option("--boxes-from", boxes_from,
                       "mode: choose each quantity's Omega from these micro files (all snapshots of both densities): "
                       "open axes the pooled range padded by 5 % each side, bounded/discrete axes widened to the data; "
                       "writes a boxes file (-o) for --boxes");
        estimators_opt = app.add_option("--estimators", estimators, "comma list of plugin, binning, kde, spacing, voronoi, knn");
        app.add_option("--box", boxes,
                       "Omega: plain mode LO:HI[,LO:HI...] (one per column); study NAME=LO:HI[,...]. Study defaults: "
                       "coordination 2:12, valence 3:40, journal 0:40 (discrete); orientation 0:pi periodic; "
                       "void_ratio, stress_pressure, normal_force 0:20 bounded below; deviator, shear, tangential "
                       "-20:20; movements -100:100");
        app.add_option("--periodic", periodic, "plain: comma list of periodic columns (0-based; period = box)");
        app.add_option("--bounded", bounded, "plain: comma list of bounded columns (support = box, KDE reflects); "
                       "with --box every column is bounded unless --periodic or --open");
        app.add_option("--open", open_cols, "plain: comma list of columns whose support is unbounded although --box "
                       "gives a range (the range is then Omega of H^u only; ESTIMATORS.md)");
        app.add_flag("--discrete", discrete, "plain: integer data; only the plugin estimator");
        app.add_option("--dequantise", dequantise, "plain: add U(-w/2,w/2) noise (w per column, comma list) to integer data, seeded");
        app.add_option("--bootstrap", spec.bootstrap, "CI replicates (0 = none)")->check(gran::cli::Integer(0, 1000000));
        app.add_option("--level", spec.level, "CI level")->check(gran::cli::Real(0.5, 0.999));
        app.add_option("--ci", ci_kind,
                       "CI from the replicates: normal = estimate +- Student-t quantile x the replicates' sd "
                       "(holds its level with the default 20 replicates); quantile = basic-bootstrap / "
                       "subsampling quantiles (needs a few hundred replicates); ESTIMATORS.md")
            ->check(CLI::IsMember({"normal", "quantile"}));
        app.add_option("--seed", seed, "seed of the CIs and of --dequantise, 0 .. 2^63-1")->check(gran::cli::Seed());
        app.add_option("--knn-k", spec.knn_k, "k of the kNN estimators")->check(gran::cli::Integer(1, 1000000));
        app.add_flag("--knn-pooled-neighbours", pooled_neighbours,
                     "study: kNN neighbours among all rows of a snapshot (default: among the other specimens' rows "
                     "only, since rows of one specimen are dependent; ESTIMATORS.md)");
        app.add_flag("--voronoi-q-map", spec.voronoi_reuse_reference,
                     "Voronoi H^cs: map p and q^cs to the box by q^cs's map (its cells prepared once, reused for every "
                     "snapshot: 1.6x faster study Voronoi) instead of p's; less accurate on heavy tails (ESTIMATORS.md)");
        app.add_option("--voronoi-max-n-dd", spec.voronoi_max_n_dd,
                       "Voronoi in 3-D/4-D: above this many rows of p or q^cs, the mean over disjoint random "
                       "subsamples of at most this size (seeded; the record's note says so); a memory bound "
                       "(4-D ~4.3 kB a row), the default keeps the study's samples at full N (ESTIMATORS.md)")
            ->check(gran::cli::Integer(6, 100000000));
        app.add_option("--pseudo-count", spec.pseudo_count, "stated pseudo-count smoothing q^cs (discrete/binned KL); 0 = flag +inf")
            ->check(gran::cli::Real(0, 1e6));
        app.add_flag("--kde-ci-reselect", spec.kde_ci_reselect,
                     "KDE CIs: re-select the plug-in bandwidth on every replicate (default: the full-sample "
                     "bandwidths rescaled by (b/N)^(-1/(d+4)); ESTIMATORS.md)");
        app.add_flag("--kde-hpi", spec.kde_hpi,
                     "KDE: ks' unconstrained plug-in bandwidth matrix Hpi on open multi-D samples (default: the "
                     "sphered plug-in H = h^2 S, better entropies in our checks; ESTIMATORS.md)");
        app.add_flag("--kde-exact", spec.kde_exact,
                     "KDE: densities by exact kernel sums only, no grid (default: binned where the grid, or a core "
                     "grid with exact tails, is cheaper; for checks and benchmarks; ESTIMATORS.md)");
        app.add_flag("--timings", timings,
                     "add each estimate's wall time time_s (JSON key, CSV column before 'flag'); off by default so "
                     "that the same inputs and seed give the same bytes");
        app.add_option("--piece", piece,
                       "study: compute piece K of N only, the quantities at positions K, K+N, K+2N ... of the "
                       "selection, and write them with a \"piece\" key for --merge (the records are those of the "
                       "whole run; a piece past the selection's end writes none)")
            ->group(gran::cli::kFanOutGroup);
        app.add_option("--piece-snapshots", piece_snapshots,
                       "study: of those quantities, only block J of M of the snapshots (contiguous, in frame "
                       "order), for quantities too costly for one process; the merge takes all N x M pieces")
            ->group(gran::cli::kFanOutGroup);
        app.add_option("--merge", merge,
                       "mode: merge all N pieces (--piece K/N, any order) of one --study run into the output that "
                       "run writes in one process (byte-identical outside provenance); refuses pieces of other "
                       "inputs, options, toolkit versions or splits, and a piece missing or given twice")
            ->group(gran::cli::kFanOutGroup);
        app.add_option("-o,--output", out, "JSON output ('-' = stdout)")->group(gran::cli::kOutputGroup);
        app.add_option("--csv", csv, "tidy CSV output")->group(gran::cli::kOutputGroup);
      },
      [&](gran::cli::Context& ctx) {
        ctx.add_output(out);
        if (!csv.empty()) ctx.add_output(csv);
        spec.seed = seed;
        spec.knn_leave_specimen_out = !pooled_neighbours;
        spec.ci_kind = ci_kind == "quantile" ? gran::entropy::CiKind::quantile : gran::entropy::CiKind::normal;
        ctx.set_seed(seed);
        spec.estimators = split(estimators, ',');
        if (spec.estimators.empty()) throw UsageError("--estimators: empty list");
        try { gran::entropy::check_estimator_names(spec.estimators); }
        catch (const gran::entropy::EntropyError& e) { throw UsageError(std::string("--estimators: ") + e.what()); }
        if (discrete && estimators_opt->count() > 0)
          for (const auto& e : spec.estimators)
            if (e != "plugin")
              throw UsageError("--discrete runs the discrete plugin estimator only, --estimators asks for '" + e +
                               "': drop --discrete for a continuous family, or give --estimators plugin");
        if (int(!samples.empty()) + int(!study.empty()) + int(!boxes_from.empty()) + int(!merge.empty()) != 1)
          throw UsageError("give exactly one of --samples, --study, --boxes-from or --merge");
        if ((!piece.empty() || !piece_snapshots.empty()) && study.empty())
          throw UsageError("--piece and --piece-snapshots split a --study run: give --study");
        if (!merge.empty()) {
          // the pieces carry the run's options: any other given here would be silently unused
          for (const CLI::Option* opt : cli->get_options())
            if (opt->count() > 0 && opt->get_group() != gran::cli::kOutputGroup && opt->get_group() != gran::cli::kFanOutGroup) {
              const std::string name = opt->get_lnames().empty() ? opt->get_name() : opt->get_lnames()[0];
              if (name != "verbose" && name != "quiet" && name != "config")
                throw UsageError("--merge takes the options of its pieces; --" + name + " is not allowed with it");
            }
          return write_merge(ctx, merge, out, csv);
        }
        if (!boxes_from.empty()) return write_boxes(ctx, boxes_from, out);
        std::vector<gran::study::EstimateRow> rows;
        nlohmann::json piece_key = nullptr;  // --piece: the output's "piece" key
        auto run_one = [&](const Samples& X, const Samples* Y, const Box& box, gran::study::EstimateRow base) {
          for (auto& r : gran::entropy::estimate_all(X, Y, box, spec)) {
            gran::study::EstimateRow w = base;
            w.r = r;
            if (!r.error.empty()) ctx.debug(w.quantity + " " + r.estimator + ": " + r.error);
            rows.push_back(w);
          }
        };
        if (!samples.empty()) {
          // ------------------------------------------------------------- plain samples
          if (samples != "-") ctx.add_input(gran::samples::file_of(samples));
          Samples X = gran::samples::read(samples);
          Samples Y;
          if (!reference.empty()) {
            Y = gran::samples::read(reference);
            if (Y.cols() != X.cols()) throw DataError(reference, "has " + std::to_string(Y.cols()) + " columns, the sample " + std::to_string(X.cols()));
          }
          const std::size_t d = std::size_t(X.cols());
          Box box = Box::open(d);
          if (boxes.size() > 1) throw UsageError("plain mode: one --box LO:HI[,LO:HI...]");
          if (!boxes.empty()) {
            const auto parts = split(boxes[0], ',');
            if (parts.size() != d) throw UsageError("--box: " + std::to_string(parts.size()) + " ranges for " + std::to_string(d) + " columns");
            for (std::size_t j = 0; j < d; ++j) {
              const auto [lo, hi] = parse_range(parts[j], "--box");
              box.axes[j].lo = lo; box.axes[j].hi = hi;
              box.axes[j].kind = Axis::Kind::bounded;  // a given box is the support (unless --open)
            }
          }
          auto mark = [&](const std::string& list, Axis::Kind k, const char* opt) {
            for (const auto& t : split(list, ',')) {
              std::size_t j;
              try { j = std::stoul(t); } catch (...) { throw UsageError(std::string(opt) + ": not a column index: " + t); }
              if (j >= d) throw UsageError(std::string(opt) + ": column " + t + " out of range");
              if (!std::isfinite(box.axes[j].lo) || !std::isfinite(box.axes[j].hi)) throw UsageError(std::string(opt) + ": column " + t + " needs a finite --box range");
              box.axes[j].kind = k;
            }
          };
          mark(bounded, Axis::Kind::bounded, "--bounded");
          mark(periodic, Axis::Kind::periodic, "--periodic");
          mark(open_cols, Axis::Kind::open, "--open");
          {
            std::vector<int> seen(d, 0);
            for (const auto* l : {&bounded, &periodic, &open_cols})
              for (const auto& t : split(*l, ',')) if (++seen[std::stoul(t)] > 1)
                throw UsageError("column " + t + " is given more than one of --bounded, --periodic, --open");
          }
          if (discrete) spec.estimators = {"plugin"};
          if (!dequantise.empty()) {
            std::vector<double> w;
            for (const auto& t : split(dequantise, ',')) w.push_back(gran::cli::parse_real("--dequantise", t, 0, 1e6, gran::cli::kOpenLow));
            if (w.size() == 1) w.assign(d, w[0]);
            if (w.size() != d) throw UsageError("--dequantise: one width or one per column");
            X = gran::entropy::dequantise(X, w, seed);
            if (Y.size()) Y = gran::entropy::dequantise(Y, w, seed + 1);
            ctx.progress("dequantised with U(-w/2, w/2): h = H_discrete + sum ln w");
          }
          if (!reference.empty() && reference != "-") ctx.add_input(gran::samples::file_of(reference));
          gran::study::EstimateRow base;
          base.quantity = samples;
          base.reference = reference;
          run_one(X, reference.empty() ? nullptr : &Y, box, base);
        } else {
          // ------------------------------------------------------------- study
          std::vector<gran::micro_file::MicroFile> files;
          for (const auto& f : study) { ctx.add_input(f); files.push_back(gran::micro_file::open(f)); }
          gran::study::StudyOptions so;
          so.quantities = quantities;
          so.no_joints = no_joints;
          if (!snapshots.empty()) so.frames = gran::cli::parse_index_list("--snapshots", snapshots, files[0].frames());
          so.cs_forward = cs_forward;
          so.cs_reverse = cs_reverse;
          so.resample_specimens = ci_resampling == "specimens";
          // boxes: a boxes file (--boxes-from) or the stated defaults; --box NAME=LO:HI wins
          if (!boxes_file.empty()) { ctx.add_input(boxes_file); so.boxes = gran::boxes_file::read(boxes_file); }
          so.boxes_file = boxes_file;
          for (const auto& b : boxes) {
            const auto eq = b.find('=');
            if (eq == std::string::npos) throw UsageError("--box in study mode: NAME=LO:HI[,LO:HI]");
            auto& v = so.box_override[b.substr(0, eq)];
            for (const auto& p : split(b.substr(eq + 1), ',')) v.push_back(parse_range(p, "--box " + b));
          }
          so.spec = spec;
          if (!piece.empty()) so.piece = gran::study::parse_piece(piece, "--piece");
          if (!piece_snapshots.empty()) {
            so.snapshot_piece = gran::study::parse_piece(piece_snapshots, "--piece-snapshots");
            if (!so.piece) so.piece = gran::study::Piece{};  // all quantities, one block of snapshots
          }
          gran::study::Reporter rep;
          rep.progress = [&](const std::string& m) { ctx.progress(m); };
          rep.warning = [&](const std::string& m) { ctx.meter().message("warning: " + m); };  // shown even with -q
          rep.debug = [&](const std::string& m) { ctx.debug(m); };
          bool started = false;
          rep.tasks = [&](std::size_t done, std::size_t total, const std::string& where) {
            if (!started) ctx.meter().stage("estimates", double(total), "estimates");
            started = true;
            ctx.meter().update(double(done), where);
          };
          auto run = gran::study::run_study(files, so, rep);
          rows = std::move(run.rows);
          piece_key = run.piece;
          for (auto& [k, v] : run.resolved.items()) ctx.extra_parameters()[k] = v;
          ctx.meter().finish(std::to_string(rows.size()) + " records");
        }
        gran::entropy_file::Document doc;
        for (const auto& w : rows) doc.results.push_back(gran::study::record_of(w, timings));
        // a piece may hold only quantities without a value: its merge checks the whole run
        if (piece_key.is_null()) gran::study::require_a_value(doc.results, samples.empty() ? study[0] : samples);
        doc.piece = piece_key;
        doc.provenance = ctx.provenance();
        doc.parameters = ctx.options();
        doc.parameters["resolved"] = ctx.extra_parameters();
        gran::entropy_file::write(out, doc);
        if (!csv.empty()) gran::io::write_text_atomic(csv, gran::entropy_file::csv(doc.results, timings));
        for (const auto& w : rows)
          if (w.r.outside_omega > 0) {
            ctx.progress(w.quantity + ": " + std::to_string(w.r.outside_omega) + " rows outside Omega (reported, not dropped)");
            break;
          }
        return 0;
      });
}

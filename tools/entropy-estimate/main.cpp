// entropy-estimate: H, H^u = -KL(p||q^u) and H^cs = -KL(p||q^cs) (study.md section 5) by the
// discrete plug-in, binning, kernel density, m-spacing, Voronoi and kNN families (libcore/entropy,
// formulas and sources in libcore/entropy/ESTIMATORS.md), with seeded confidence intervals.
// Two modes: plain samples (--samples, text or HDF5 dataset) or the study (--study micro files of
// one density, pooled per snapshot, q^cs pooled over the critical-state windows).
// parse -> read -> gran::entropy::estimate_all -> JSON + CSV (atomic).
#include <algorithm>
#include <chrono>
#include <iostream>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "cli/runner.hpp"
#include "cli/validators.hpp"
#include "entropy/estimate.hpp"
#include "formats/entropy_file.hpp"
#include "formats/micro_file.hpp"
#include "formats/samples.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "micro/quantities.hpp"
#include "study.hpp"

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

// The quantities of a study run: the twenty (non-auxiliary) and the joints, or the --quantities
// list; each with its joint members (empty = a single quantity).
std::vector<std::pair<std::string, std::vector<std::string>>> study_selection(
    const gran::micro_file::MicroFile& f, const std::vector<std::string>& quantities, bool no_joints) {
  std::vector<std::pair<std::string, std::vector<std::string>>> sel;
  if (quantities.empty()) {
    for (const auto& q : gran::micro::kQuantities)
      if (q.kind != "auxiliary") sel.push_back({std::string(q.group) + "/" + std::string(q.name), {}});
    if (!no_joints)
      for (const auto& [name, mem] : f.joints) sel.push_back({name, mem});
  } else {
    for (const auto& q : quantities) {
      auto it = f.joints.find(q);
      if (it != f.joints.end()) sel.push_back({q, it->second});
      else sel.push_back({q, {}});
    }
  }
  return sel;
}

// --boxes-from: each quantity's Omega from the pooled range of all frames of all files (study.hpp,
// choose_axis), written as a boxes file for --boxes.
int write_boxes(gran::cli::Context& ctx, const std::vector<std::string>& paths, const std::string& out) {
  using gran::entropy_tool::DataRange;
  std::vector<gran::micro_file::MicroFile> files;
  for (const auto& p : paths) { ctx.add_input(p); files.push_back(gran::micro_file::open(p)); }
  json boxes = json::object();
  for (const auto& q : gran::micro::kQuantities) {
    if (q.kind == "auxiliary") continue;
    const std::string name = std::string(q.group) + "/" + std::string(q.name);
    const auto st = gran::entropy_tool::stated_omega(name);
    std::vector<DataRange> range;
    bool present = false;
    for (const auto& f : files) {
      if (!gran::io::H5Reader(f.path).exists("/micro/" + name)) continue;
      present = true;
      for (std::size_t k = 0; k < f.phase.size(); ++k) {
        if (q.kind == "movement" && !f.has_movements[k]) continue;
        const Samples X = gran::micro_file::frame(f, name, k);
        if (range.size() < std::size_t(X.cols())) range.resize(std::size_t(X.cols()));
        for (Eigen::Index j = 0; j < X.cols(); ++j)
          for (Eigen::Index i = 0; i < X.rows(); ++i) range[std::size_t(j)].add(X(i, j));
      }
    }
    if (!present) continue;
    json axes = json::array();
    for (const auto& r : range) {
      json a = gran::entropy_tool::axis_json(gran::entropy_tool::choose_axis(st, r, gran::entropy_tool::kBoxPad));
      a["data_min"] = r.n ? json(r.min) : json(nullptr);
      a["data_max"] = r.n ? json(r.max) : json(nullptr);
      a["n"] = r.n;
      a["stated"] = gran::entropy_tool::axis_json(st.axis);
      axes.push_back(a);
    }
    if (!axes.empty()) boxes[name] = axes;
  }
  if (boxes.empty()) throw DataError(paths[0], "no micro quantity found in the --boxes-from files");
  const std::string rule =
      "open axes: pooled range of all frames of all files, padded by pad x width each side; bounded axes: "
      "stated lower end, upper end max(stated, padded data max); discrete: stated integer box widened to the "
      "observed states; periodic: the period";
  json doc = {{"schema", "entropy-boxes/1"}, {"provenance", ctx.provenance()}, {"parameters", ctx.options()},
              {"results", {{"pad", gran::entropy_tool::kBoxPad}, {"rule", rule}, {"files", paths.size()}, {"boxes", boxes}}}};
  gran::io::write_text_atomic(out, doc.dump(1) + "\n");
  ctx.progress("wrote " + out + " (" + std::to_string(boxes.size()) + " quantities)");
  return 0;
}

struct Row {
  std::string quantity;
  json joint = nullptr;
  long snapshot = -1;
  int phase = -1;
  double strain = NAN;
  std::string reference;
  gran::entropy::EstimateRecord r;
};

// One estimate as the file records it (entropy_file.hpp); wall time only on request, so the
// default output is a pure function of inputs, options and seed.
gran::entropy_file::Record record_of(const Row& w, bool timings) {
  const auto& r = w.r;
  gran::entropy_file::Record o;
  auto value = [](const gran::entropy::Value& v) { return v.ok ? std::optional<double>(v.v) : std::nullopt; };
  o.quantity = w.quantity;
  if (w.joint.is_array()) o.joint = w.joint.get<std::vector<std::string>>();
  if (w.snapshot >= 0) o.snapshot = w.snapshot;
  if (w.phase >= 0) o.phase = w.phase;
  if (std::isfinite(w.strain)) o.strain = w.strain;
  o.N = r.n;
  o.M_cs = r.m;
  o.dim = r.dim;
  o.estimator = r.estimator;
  o.variant = r.variant;
  o.H = value(r.H);
  o.H_u = value(r.Hu);
  o.H_cs = value(r.Hcs);
  if (r.has_ci) o.H_ci = std::array<double, 2>{r.ci_lo, r.ci_hi};
  if (r.has_cs_ci) o.H_cs_ci = std::array<double, 2>{r.cs_ci_lo, r.cs_ci_hi};
  if (r.has_ci) o.ci_method = r.ci_method;
  o.outside_omega = r.outside_omega;
  if (r.cs_unsupported_mass >= 0) o.H_cs_unsupported_mass = r.cs_unsupported_mass;
  if (!w.reference.empty()) o.reference = w.reference;
  // a flag is shown whether or not the value is null (a finite value may carry one)
  if (!r.H.flag.empty()) o.flags["H"] = r.H.flag;
  if (!r.Hu.flag.empty()) o.flags["H_u"] = r.Hu.flag;
  if (!r.Hcs.flag.empty()) o.flags["H_cs"] = r.Hcs.flag;
  if (!r.ci_flag.empty()) o.flags["ci"] = r.ci_flag;
  o.note = r.note;
  if (!r.error.empty()) o.error = r.error;
  if (timings) o.time_s = r.seconds;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  std::string samples, reference, out = "-", csv;
  std::vector<std::string> study, boxes, quantities, boxes_from;
  std::string boxes_file, ci_resampling = "specimens";
  std::string estimators = "plugin,binning,kde,spacing,voronoi,knn", periodic, bounded, open_cols, snapshots;
  std::string cs_forward = "25:30", cs_reverse = "1:5", dequantise, ci_kind = "normal";
  bool discrete = false, no_joints = false, timings = false, pooled_neighbours = false;
  gran::entropy::EstimateSpec spec;
  spec.bootstrap = 20;
  unsigned long long seed = 1;
  CLI::Option* estimators_opt = nullptr;
  return gran::cli::run(
      argc, argv, "entropy-estimate",
      "Entropies H, H^u = H - ln vol(Omega) and H^cs = -KL(p||q^cs) (nats) of plain samples or of the "
      "study's micro quantities pooled over specimens per snapshot, by the plugin (discrete: Chao-Shen reported; plug-in, Miller-Madow and NSB in the note), "
      "binning (Freedman-Diaconis, Miller-Madow), kde (plug-in bandwidth, LOO), spacing (m-spacings), "
      "voronoi (CGAL cells clipped to Omega) and knn (Kozachenko-Leonenko / Wang-Kulkarni-Verdu) "
      "estimators, with seeded confidence intervals. JSON (schema entropy-estimate/1) and tidy CSV. "
      "NaN/undefined values are written as null with a reason in 'flags'.",
      [&](CLI::App& app) {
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
        app.add_option("--pseudo-count", spec.pseudo_count, "stated pseudo-count smoothing q^cs (discrete/binned KL); 0 = flag +inf")
            ->check(gran::cli::Real(0, 1e6));
        app.add_flag("--kde-ci-reselect", spec.kde_ci_reselect,
                     "KDE CIs: re-select the plug-in bandwidth on every replicate (default: the full-sample "
                     "bandwidths rescaled by (b/N)^(-1/(d+4)); ESTIMATORS.md)");
        app.add_flag("--kde-hpi", spec.kde_hpi,
                     "KDE: ks' unconstrained plug-in bandwidth matrix Hpi on open multi-D samples (default: the "
                     "sphered plug-in H = h^2 S, better entropies in our checks; ESTIMATORS.md)");
        app.add_flag("--timings", timings,
                     "add each estimate's wall time time_s (JSON key, CSV column before 'flag'); off by default so "
                     "that the same inputs and seed give the same bytes");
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
        if (int(!samples.empty()) + int(!study.empty()) + int(!boxes_from.empty()) != 1)
          throw UsageError("give exactly one of --samples, --study or --boxes-from");
        if (!boxes_from.empty()) return write_boxes(ctx, boxes_from, out);
        std::vector<Row> rows;
        auto run_one = [&](const Samples& X, const Samples* Y, const Box& box, Row base,
                           const gran::entropy::Clusters* clusters = nullptr) {
          for (auto& r : gran::entropy::estimate_all(X, Y, box, spec, clusters)) {
            Row w = base;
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
          Row base;
          base.quantity = samples;
          base.reference = reference;
          run_one(X, reference.empty() ? nullptr : &Y, box, base);
        } else {
          // ------------------------------------------------------------- study
          std::vector<gran::micro_file::MicroFile> files;
          for (const auto& f : study) { ctx.add_input(f); files.push_back(gran::micro_file::open(f)); }
          const std::size_t T = files[0].phase.size();
          for (const auto& f : files) {
            if (f.phase.size() != T) throw DataError(f.path, "has " + std::to_string(f.phase.size()) + " frames, " + files[0].path + " has " + std::to_string(T));
            for (std::size_t k = 0; k < T; ++k)
              if (std::fabs(f.eps11[k] - files[0].eps11[k]) > 1e-6 || f.phase[k] != files[0].phase[k])
                ctx.progress(f.path + ": frame " + std::to_string(k) + " strain/phase differs from " + files[0].path + " (pooled by frame index)");
          }
          const auto sel = study_selection(files[0], quantities, no_joints);
          std::vector<std::size_t> frames;
          if (snapshots.empty()) { for (std::size_t k = 0; k < T; ++k) frames.push_back(k); }
          else frames = gran::cli::parse_index_list("--snapshots", snapshots, T);
          // q^cs: each specimen's own frames in the windows, matched by nominal strain (study.hpp)
          const std::string window_text[3] = {"", cs_forward, cs_reverse};
          const std::vector<gran::entropy_tool::StrainWindow> windows[3] = {
              {}, gran::entropy_tool::parse_windows(cs_forward, "--cs-forward"),
              gran::entropy_tool::parse_windows(cs_reverse, "--cs-reverse")};
          std::vector<std::vector<std::size_t>> cs_frames[3];  // [phase][file] -> frames
          json cs_json = json::object();
          for (int ph = 1; ph <= 2; ++ph) {
            json list = json::array();
            double tol = 0;
            std::size_t fewest = T, in_phase = 0;
            for (std::size_t i = 0; i < files.size(); ++i) {
              in_phase += std::size_t(std::count(files[i].phase.begin(), files[i].phase.end(), ph));
              const auto w = gran::entropy_tool::select_window(files[i].eps11, files[i].phase, ph, windows[ph], &tol);
              std::vector<std::size_t> ks;
              for (const auto& m : w) {
                ks.push_back(m.frame);
                list.push_back({{"specimen", i}, {"file", files[i].path}, {"frame", m.frame},
                                {"nominal_strain_pct", m.nominal}, {"recorded_strain_pct", m.recorded}});
              }
              fewest = std::min(fewest, ks.size());
              cs_frames[ph].push_back(ks);
            }
            const char* key = ph == 1 ? "forward" : "reverse";
            json rec = {{"window_pct", window_text[ph]}, {"tolerance_pct", tol}, {"frames", list}};
            if (fewest < 2 && in_phase > 0) {
              const std::string msg = std::string("--cs-") + key + " " + window_text[ph] + " selects " +
                                      std::to_string(fewest) + " snapshot" + (fewest == 1 ? "" : "s") +
                                      " of some specimen (q^cs needs >= 2 to pool the critical state)";
              rec["warning"] = msg;
              std::cerr << "entropy-estimate: warning: " << msg << "\n";  // shown even with -q
            }
            cs_json[key] = rec;
          }
          cs_frames[0] = cs_frames[1];  // preparation frames compare with the forward critical state
          ctx.extra_parameters()["q_cs_frames"] = cs_json;
          // CI resampling unit: whole specimens (the independent units) unless asked for rows
          const bool by_specimen = ci_resampling == "specimens";
          ctx.extra_parameters()["ci_resampling"] = {
              {"unit", by_specimen ? (files.size() >= gran::entropy::kMinClusters ? "specimens" : "rows (fallback)") : "rows"},
              {"specimens", files.size()}, {"min_specimens", gran::entropy::kMinClusters}};
          if (by_specimen && files.size() < gran::entropy::kMinClusters)
            ctx.progress("CIs resample rows: " + std::to_string(files.size()) + " specimens < " +
                         std::to_string(gran::entropy::kMinClusters) + " (flagged 'ci' in every record)");
          // boxes: a boxes file (--boxes-from) or the stated defaults; --box NAME=LO:HI wins
          std::map<std::string, std::vector<Axis>> box_file;
          if (!boxes_file.empty()) { ctx.add_input(boxes_file); box_file = gran::entropy_tool::read_boxes(boxes_file); }
          std::map<std::string, std::vector<std::pair<double, double>>> box_over;
          for (const auto& b : boxes) {
            const auto eq = b.find('=');
            if (eq == std::string::npos) throw UsageError("--box in study mode: NAME=LO:HI[,LO:HI]");
            auto& v = box_over[b.substr(0, eq)];
            for (const auto& p : split(b.substr(eq + 1), ',')) v.push_back(parse_range(p, "--box " + b));
          }
          json boxes_json = json::object();
          // rows of the given frames of each file, pooled; label = the file (specimen) of each row
          auto pooled = [&](const std::vector<std::string>& cols, const std::vector<std::vector<std::size_t>>& ks,
                            bool movement, std::vector<std::uint32_t>* label) {
            std::vector<Samples> parts;
            Eigen::Index n = 0, d = 0;
            for (std::size_t i = 0; i < files.size(); ++i)
              for (std::size_t k : ks[i]) {
                const auto& f = files[i];
                if (movement && !f.has_movements[k]) continue;
                Samples P;
                for (std::size_t c = 0; c < cols.size(); ++c) {
                  Samples S = gran::micro_file::frame(f, cols[c], k);
                  if (c == 0) P = S;
                  else {
                    if (S.rows() != P.rows()) throw DataError(f.path, "joint members differ in rows");
                    Samples Q(P.rows(), P.cols() + S.cols());
                    Q << P, S;
                    P = Q;
                  }
                }
                n += P.rows(); d = P.cols();
                if (label) label->insert(label->end(), std::size_t(P.rows()), std::uint32_t(i));
                parts.push_back(P);
              }
            Samples X(n, d);
            Eigen::Index r = 0;
            for (const auto& p : parts) { X.middleRows(r, p.rows()) = p; r += p.rows(); }
            return X;
          };
          const auto t0 = std::chrono::steady_clock::now();
          std::size_t done = 0;
          for (const auto& [name, members] : sel) {
            const std::string group = name.substr(0, name.find('/'));
            std::vector<std::string> cols;
            if (members.empty()) cols = {name};
            else for (const auto& m : members) cols.push_back(group + "/" + m);
            bool movement = false, disc = true;
            Box box;
            for (const auto& c : cols) {
              const auto* info = gran::micro::find_quantity(group, c.substr(c.find('/') + 1));
              if (info && info->kind == "movement") movement = true;
              const auto st = gran::entropy_tool::stated_omega(c);
              disc &= st.discrete;
              const std::size_t ncol = c == "contacts/journal" ? 2 : 1;
              if (!boxes_file.empty()) {
                auto it = box_file.find(c);
                if (it == box_file.end() || it->second.size() != ncol)
                  throw DataError(boxes_file, "no box (of " + std::to_string(ncol) + " axes) for " + c);
                for (const auto& a : it->second) box.axes.push_back(a);
              } else
                for (std::size_t j = 0; j < ncol; ++j) box.axes.push_back(st.axis);
            }
            auto ov = box_over.find(name);
            if (ov != box_over.end()) {
              if (ov->second.size() != box.dim()) throw UsageError("--box " + name + ": need " + std::to_string(box.dim()) + " ranges");
              for (std::size_t j = 0; j < box.dim(); ++j) { box.axes[j].lo = ov->second[j].first; box.axes[j].hi = ov->second[j].second; }
            }
            json bj = json::array();
            for (const auto& a : box.axes) bj.push_back(gran::entropy_tool::axis_json(a));
            boxes_json[name] = bj;
            gran::entropy::EstimateSpec s2 = spec;
            s2.estimators.clear();
            for (const auto& e : spec.estimators)
              if ((e == "plugin") == disc) s2.estimators.push_back(e);
            if (s2.estimators.empty()) continue;
            Samples Q[3];
            std::vector<std::uint32_t> q_label[3];
            bool have_q[3] = {false, false, false};
            for (int ph = 1; ph <= 2; ++ph) {
              Q[ph] = pooled(cols, cs_frames[ph], movement, &q_label[ph]);
              have_q[ph] = Q[ph].rows() > 0;
            }
            Q[0] = Q[1]; q_label[0] = q_label[1]; have_q[0] = have_q[1];
            for (std::size_t k : frames) {
              Row base;
              base.quantity = name;
              base.joint = members.empty() ? json(nullptr) : json(members);
              base.snapshot = long(k);
              base.phase = files[0].phase[k];
              base.strain = files[0].eps11[k];
              const int ph = std::clamp(base.phase, 0, 2);
              gran::entropy::Clusters cl;
              const Samples X = pooled(cols, std::vector<std::vector<std::size_t>>(files.size(), {k}), movement, &cl.x);
              if (X.rows() == 0) continue;
              cl.y = q_label[ph];
              cl.count = files.size();
              std::swap(spec, s2);
              try {
                cl.resample = by_specimen;  // the labels also serve the leave-specimen-out kNN
                run_one(X, have_q[ph] ? &Q[ph] : nullptr, box, base, &cl);
              } catch (const gran::entropy::EntropyError& e) {
                std::swap(spec, s2);
                throw DataError(name + " frame " + std::to_string(k), e.what());
              }
              std::swap(spec, s2);
              ++done;
              std::ostringstream st;
              st << name << " frame " << k << " (" << done << " estimates, "
                 << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s)";
              ctx.status(st.str());
            }
          }
          ctx.extra_parameters()["boxes"] = {{"source", boxes_file.empty() ? json("stated defaults") : json(boxes_file)},
                                             {"omega", boxes_json}};
          ctx.end_status();
        }
        std::size_t okc = 0;
        for (const auto& w : rows) okc += w.r.H.ok;
        if (rows.empty() || okc == 0) {
          std::string why = rows.empty() ? "nothing to estimate" : rows[0].r.error;
          // the first refusal about the data (ties, collinear...), else the first (family/data-type mismatch)
          auto mismatch = [](const std::string& e) { return e.find("needs integer data") != std::string::npos || e.find("integer-valued data") != std::string::npos; };
          for (int pass = 0; pass < 2 && why == (rows.empty() ? "nothing to estimate" : rows[0].r.error); ++pass)
            for (const auto& w : rows)
              if (!w.r.error.empty() && (pass == 1 || !mismatch(w.r.error))) { why = w.r.estimator + ": " + w.r.error; break; }
          throw DataError(samples.empty() ? study[0] : samples, "no estimator produced a value (" + why + ")");
        }
        gran::entropy_file::Document doc;
        for (const auto& w : rows) doc.results.push_back(record_of(w, timings));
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

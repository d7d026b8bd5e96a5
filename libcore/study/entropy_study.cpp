#include "study/entropy_study.hpp"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <set>

#include "base/errors.hpp"
#include "formats/boxes_file.hpp"
#include "micro/quantities.hpp"
#include "study/boxes.hpp"
#include "study/entropy_pieces.hpp"
#include "study/qcs_windows.hpp"

namespace gran::study {

using entropy::Axis;
using entropy::Box;
using entropy::Samples;
using json = nlohmann::json;

namespace {
void say(const std::function<void(const std::string&)>& f, const std::string& s) {
  if (f) f(s);
}
}  // namespace

entropy_file::Record record_of(const EstimateRow& w, bool timings) {
  const auto& r = w.r;
  entropy_file::Record o;
  auto value = [](const entropy::Value& v) { return v.ok ? std::optional<double>(v.v) : std::nullopt; };
  o.quantity = w.quantity;
  if (!w.joint.empty()) o.joint = w.joint;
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

void require_a_value(const std::vector<entropy_file::Record>& records, const std::string& file) {
  std::size_t okc = 0;
  for (const auto& w : records) okc += w.H.has_value();
  if (!records.empty() && okc > 0) return;
  auto error_of = [](const entropy_file::Record& w) { return w.error.value_or(""); };
  std::string why = records.empty() ? "nothing to estimate" : error_of(records[0]);
  // the first refusal about the data (ties, collinear...), else the first (family/data-type mismatch)
  auto mismatch = [](const std::string& e) {
    return e.find("needs integer data") != std::string::npos || e.find("integer-valued data") != std::string::npos;
  };
  for (int pass = 0; pass < 2 && why == (records.empty() ? "nothing to estimate" : error_of(records[0])); ++pass)
    for (const auto& w : records)
      if (!error_of(w).empty() && (pass == 1 || !mismatch(error_of(w)))) {
        why = w.estimator.value_or("") + ": " + error_of(w);
        break;
      }
  throw DataError(file, "no estimator produced a value (" + why + ")");
}

std::vector<Selected> selection(const micro_file::MicroFile& f, const std::vector<std::string>& quantities, bool no_joints) {
  std::vector<Selected> sel;
  if (quantities.empty()) {
    for (const auto& q : micro::kQuantities)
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

StudyRun run_study(const std::vector<micro_file::MicroFile>& files, const StudyOptions& o, const Reporter& rep) {
  StudyRun run;
  entropy::EstimateCache cache;  // what depends on q^cs alone, shared by the snapshots of a phase
  const std::size_t T = files[0].frames();
  for (const auto& f : files) {
    if (f.frames() != T)
      throw DataError(f.path, "has " + std::to_string(f.frames()) + " frames, " + files[0].path + " has " + std::to_string(T));
    for (std::size_t k = 0; k < T; ++k)
      if (std::fabs(f.eps11[k] - files[0].eps11[k]) > 1e-6 || f.phase[k] != files[0].phase[k])
        say(rep.progress, f.path + ": frame " + std::to_string(k) + " strain/phase differs from " + files[0].path +
                              " (pooled by frame index)");
  }
  std::vector<Selected> sel = selection(files[0], o.quantities, o.no_joints);
  if (o.piece) {
    std::set<std::string> seen;
    for (const auto& s : sel)
      if (!seen.insert(s.name).second) throw UsageError("--piece: the selection names " + s.name + " twice");
    run.piece = piece_record(sel, *o.piece);
    const auto& wanted = run.piece["quantities"];
    std::vector<Selected> mine;
    for (const auto& s : sel)
      if (std::find(wanted.begin(), wanted.end(), s.name) != wanted.end()) mine.push_back(s);
    sel = mine;
  }
  std::vector<std::size_t> frames = o.frames;
  if (frames.empty())
    for (std::size_t k = 0; k < T; ++k) frames.push_back(k);
  if (o.piece) {  // a piece of the run's snapshots too (the whole list when not split)
    const Piece sp = o.snapshot_piece.value_or(Piece{});
    const std::vector<std::size_t> block = snapshot_block(frames, sp);
    run.piece["snapshots"] = {{"index", sp.index}, {"count", sp.count}, {"frames", block}, {"all", frames}};
    frames = block;
  }
  // q^cs: each specimen's own frames in the windows, matched by nominal strain (qcs_windows.hpp)
  const std::string window_text[3] = {"", o.cs_forward, o.cs_reverse};
  const std::vector<StrainWindow> windows[3] = {
      {}, parse_windows(o.cs_forward, "--cs-forward"), parse_windows(o.cs_reverse, "--cs-reverse")};
  std::vector<std::vector<std::size_t>> cs_frames[3];  // [phase][file] -> frames
  json cs_json = json::object();
  for (int ph = 1; ph <= 2; ++ph) {
    json list = json::array();
    double tol = 0;
    std::size_t fewest = T, in_phase = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
      in_phase += std::size_t(std::count(files[i].phase.begin(), files[i].phase.end(), ph));
      const auto w = select_window(files[i].eps11, files[i].phase, ph, windows[ph], &tol);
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
      const std::string msg = std::string("--cs-") + key + " " + window_text[ph] + " selects " + std::to_string(fewest) +
                              " snapshot" + (fewest == 1 ? "" : "s") +
                              " of some specimen (q^cs needs >= 2 to pool the critical state)";
      rec["warning"] = msg;
      say(rep.warning, msg);
    }
    cs_json[key] = rec;
  }
  cs_frames[0] = cs_frames[1];  // preparation frames compare with the forward critical state
  run.resolved["q_cs_frames"] = cs_json;
  // CI resampling unit: whole specimens (the independent units) unless asked for rows
  const bool by_specimen = o.resample_specimens;
  run.resolved["ci_resampling"] = {
      {"unit", by_specimen ? (files.size() >= entropy::kMinClusters ? "specimens" : "rows (fallback)") : "rows"},
      {"specimens", files.size()}, {"min_specimens", entropy::kMinClusters}};
  if (by_specimen && files.size() < entropy::kMinClusters)
    say(rep.progress, "CIs resample rows: " + std::to_string(files.size()) + " specimens < " +
                          std::to_string(entropy::kMinClusters) + " (flagged 'ci' in every record)");
  json boxes_json = json::object();
  // rows of the given frames of each file, pooled; label = the file (specimen) of each row
  auto pooled = [&](const std::vector<std::string>& cols, const std::vector<std::vector<std::size_t>>& ks, bool movement,
                    std::vector<std::uint32_t>* label) {
    std::vector<Samples> parts;
    Eigen::Index n = 0, d = 0;
    for (std::size_t i = 0; i < files.size(); ++i)
      for (std::size_t k : ks[i]) {
        const auto& f = files[i];
        if (movement && !f.has_movements[k]) continue;
        Samples P;
        for (std::size_t c = 0; c < cols.size(); ++c) {
          Samples S = micro_file::frame(f, cols[c], k);
          if (c == 0) P = S;
          else {
            if (S.rows() != P.rows()) throw DataError(f.path, "joint members differ in rows");
            Samples Q(P.rows(), P.cols() + S.cols());
            Q << P, S;
            P = Q;
          }
        }
        n += P.rows();
        d = P.cols();
        if (label) label->insert(label->end(), std::size_t(P.rows()), std::uint32_t(i));
        parts.push_back(P);
      }
    Samples X(n, d);
    Eigen::Index r = 0;
    for (const auto& p : parts) { X.middleRows(r, p.rows()) = p; r += p.rows(); }
    return X;
  };
  auto columns_of = [](const std::string& name, const std::vector<std::string>& members) {
    const std::string group = name.substr(0, name.find('/'));
    std::vector<std::string> cols;
    if (members.empty()) cols = {name};
    else for (const auto& m : members) cols.push_back(group + "/" + m);
    return cols;
  };
  // the plugin on discrete quantities, the other families on continuous ones
  auto families_of = [&](const std::vector<std::string>& cols) {
    bool disc = true;
    for (const auto& c : cols) disc &= stated_omega(c).discrete;
    std::vector<std::string> fam;
    for (const auto& e : o.spec.estimators)
      if ((e == "plugin") == disc) fam.push_back(e);
    return fam;
  };
  // progress counts (quantity, snapshot, family) tasks; all known before the first estimate
  std::size_t total = 0, done = 0;
  for (const auto& [name, members] : sel) total += frames.size() * families_of(columns_of(name, members)).size();
  if (rep.tasks) rep.tasks(0, total, "");
  for (const auto& [name, members] : sel) {
    const std::string group = name.substr(0, name.find('/'));
    const std::vector<std::string> cols = columns_of(name, members);
    bool movement = false;
    Box box;
    for (const auto& c : cols) {
      const auto* info = micro::find_quantity(group, c.substr(c.find('/') + 1));
      if (info && info->kind == "movement") movement = true;
      const auto st = stated_omega(c);
      const std::size_t ncol = c == "contacts/journal" ? 2 : 1;
      if (!o.boxes_file.empty()) {
        auto it = o.boxes.find(c);
        if (it == o.boxes.end() || it->second.size() != ncol)
          throw DataError(o.boxes_file, "no box (of " + std::to_string(ncol) + " axes) for " + c);
        for (const auto& a : it->second) box.axes.push_back(a);
      } else
        for (std::size_t j = 0; j < ncol; ++j) box.axes.push_back(st.axis);
    }
    auto ov = o.box_override.find(name);
    if (ov != o.box_override.end()) {
      if (ov->second.size() != box.dim()) throw UsageError("--box " + name + ": need " + std::to_string(box.dim()) + " ranges");
      for (std::size_t j = 0; j < box.dim(); ++j) { box.axes[j].lo = ov->second[j].first; box.axes[j].hi = ov->second[j].second; }
    }
    json bj = json::array();
    for (const auto& a : box.axes) bj.push_back(boxes_file::axis_json(a));
    boxes_json[name] = bj;
    entropy::EstimateSpec s2 = o.spec;
    s2.estimators = families_of(cols);
    if (s2.estimators.empty()) continue;
    Samples Q[3];
    std::vector<std::uint32_t> q_label[3];
    bool have_q[3] = {false, false, false};
    for (int ph = 1; ph <= 2; ++ph) {
      Q[ph] = pooled(cols, cs_frames[ph], movement, &q_label[ph]);
      have_q[ph] = Q[ph].rows() > 0;
    }
    Q[0] = Q[1];
    q_label[0] = q_label[1];
    have_q[0] = have_q[1];
    for (std::size_t k : frames) {
      EstimateRow base;
      base.quantity = name;
      base.joint = members;
      base.snapshot = long(k);
      base.phase = files[0].phase[k];
      base.strain = files[0].eps11[k];
      const int ph = std::clamp(base.phase, 0, 2);
      entropy::Clusters cl;
      const Samples X = pooled(cols, std::vector<std::vector<std::size_t>>(files.size(), {k}), movement, &cl.x);
      done += s2.estimators.size();  // an empty snapshot is done too (no row)
      if (X.rows() == 0) {
        if (rep.tasks) rep.tasks(done, total, name + " frame " + std::to_string(k));
        continue;
      }
      cl.y = q_label[ph];
      cl.count = files.size();
      cl.resample = by_specimen;  // the labels also serve the leave-specimen-out kNN
      std::vector<entropy::EstimateRecord> recs;
      try {
        recs = entropy::estimate_all(X, have_q[ph] ? &Q[ph] : nullptr, box, s2, &cl, &cache);
      } catch (const entropy::EntropyError& e) {
        throw DataError(name + " frame " + std::to_string(k), e.what());
      }
      for (auto& r : recs) {
        EstimateRow w = base;
        w.r = r;
        if (!r.error.empty()) say(rep.debug, w.quantity + " " + r.estimator + ": " + r.error);
        run.rows.push_back(w);
      }
      if (rep.tasks) rep.tasks(done, total, name + " frame " + std::to_string(k));
    }
  }
  run.resolved["boxes"] = {{"source", o.boxes_file.empty() ? json("stated defaults") : json(o.boxes_file)},
                           {"omega", boxes_json}};
  return run;
}

}  // namespace gran::study

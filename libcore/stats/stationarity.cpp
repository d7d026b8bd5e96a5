#include "stats/stationarity.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>

#include "numeric/rng.hpp"
#include "stats/stats.hpp"

namespace gran::stats {
namespace {
using json = nlohmann::json;
using Windows = std::vector<Sample>;  // one window of samples per specimen

double mean_of(const Sample& x) { return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size()); }
double var_of(const Sample& x) {
  double m = mean_of(x), s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}
json fin(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json summary_json(const Summary& s) {
  return {{"n", s.n}, {"n_eff", s.n_eff}, {"mean", s.mean}, {"mean_ci", {s.mean_lo, s.mean_hi}},
          {"variance", s.variance}, {"variance_ci", {s.var_lo, s.var_hi}}};
}
json test_json(const TestResult& t) {
  return {{"test", t.test}, {"statistic", fin(t.statistic)}, {"df1", t.df1}, {"df2", t.df2},
          {"p_value", t.p_value}, {"alpha", t.alpha}, {"equal", t.equal}};
}
// A rejection fraction over `tests` tests with its Wilson 95 % interval (Wilson 1927).
json fraction_json(int rejected, int tests) {
  if (tests == 0) return {{"tests", 0}, {"rejected", 0}, {"fraction", nullptr}, {"fraction_ci", nullptr}};
  const double n = tests, p = rejected / n, z = 1.959963984540054, d = 1 + z * z / n;
  const double c = (p + z * z / (2 * n)) / d, h = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d;
  return {{"tests", tests}, {"rejected", rejected}, {"fraction", p}, {"fraction_ci", {std::max(0.0, c - h), std::min(1.0, c + h)}}};
}

// Values of `v` for samples in phase `ph` with strain in [a, b).
Sample window(const SpecimenSeries& s, const std::vector<double>& v, int ph, double a, double b) {
  Sample out;
  for (std::size_t k = 0; k < v.size() && k < s.strain.size(); ++k) {
    double e = s.strain[k];
    if (s.phase[k] == ph && e >= std::min(a, b) && e < std::max(a, b)) out.push_back(v[k]);
  }
  return out;
}
Windows windows_of(const std::vector<SpecimenSeries>& sp, double a, double b) {
  Windows w;
  for (auto& s : sp) {
    w.push_back(window(s, s.stress_ratio, 1, a, b));
    if (w.back().size() < 2)
      throw std::invalid_argument(s.name + ": fewer than 2 bulk samples of q/p in eps11 [" + std::to_string(a) + ", " +
                                  std::to_string(b) + ")");
  }
  return w;
}
Sample means_of(const Windows& w) {
  Sample m;
  for (auto& x : w) m.push_back(mean_of(x));
  return m;
}

Sample thin(const Sample& x) {
  if (x.size() < 4) return x;
  double neff = effective_sample_size(x);
  auto stride = static_cast<std::size_t>(std::max(1.0, std::ceil(static_cast<double>(x.size()) / neff)));
  Sample t;
  for (std::size_t i = 0; i < x.size(); i += stride) t.push_back(x[i]);
  return t;
}

// The former test: every sample of every specimen pooled, n replaced by the sum of Sokal's n/tau_int.
double sokal_welch_p(const std::vector<const Sample*>& a, const std::vector<const Sample*>& b, double alpha) {
  auto pool = [](const std::vector<const Sample*>& w, Sample& all) {
    double neff = 0;
    for (auto* x : w) { all.insert(all.end(), x->begin(), x->end()); neff += effective_sample_size(*x); }
    return neff;
  };
  Sample pa, pb;
  double na = pool(a, pa), nb = pool(b, pb);
  return welch_t(pa, pb, alpha, na, nb).p_value;
}
std::vector<const Sample*> ptrs(const Windows& w) {
  std::vector<const Sample*> p;
  for (auto& x : w) p.push_back(&x);
  return p;
}

// Interval summary on specimens, with the within-specimen estimates beside it.
json interval_json(const Windows& w, double a, double b, const StationarityOptions& o) {
  const Sample m = means_of(w);
  Sample all;
  double neff_sokal = 0, bm_sum = 0;
  bool bm_ok = true;
  for (auto& x : w) {
    all.insert(all.end(), x.begin(), x.end());
    neff_sokal += effective_sample_size(x);
    if (x.size() >= 2 * static_cast<std::size_t>(o.batches)) bm_sum += batch_means_variance(x, o.batches);
    else bm_ok = false;
  }
  const double k = static_cast<double>(w.size());
  const double pooled_var = var_of(all), var_m = var_of(m);
  const auto sm = summarize(m, o.level);  // Student t over specimens
  const double se2 = var_m / k;
  json j;
  j["interval"] = {a, b};
  j["n"] = all.size();
  j["specimens"] = w.size();
  j["mean"] = sm.mean;
  j["mean_ci"] = {sm.mean_lo, sm.mean_hi};
  j["mean_ci_method"] = "student_t_over_specimen_means";
  auto bmean = bootstrap_mean(m, o.level, o.bootstrap_reps, o.seed);
  j["mean_bootstrap_ci"] = {bmean.lo, bmean.hi};
  // effective sizes: what the spread of the specimen means implies, and the within-specimen estimates
  j["n_eff"] = se2 > 0 ? json(pooled_var / se2) : json(nullptr);
  j["n_eff_sokal"] = neff_sokal;
  const double se2_bm = bm_sum / (k * k);  // var of the mean of k specimen means, from within each
  j["n_eff_batch_means"] = bm_ok && se2_bm > 0 ? json(pooled_var / se2_bm) : json(nullptr);
  j["between_over_batch_means"] = bm_ok && bm_sum > 0 ? json(var_m / (bm_sum / k)) : json(nullptr);
  j["variance"] = pooled_var;
  auto bv = bootstrap_pooled_variance(w, o.level, o.bootstrap_reps, o.seed);
  j["variance_ci"] = {bv.lo, bv.hi};
  j["variance_ci_method"] = "bootstrap_over_specimens";
  j["specimen_means"] = m;
  return j;
}

// Balanced splits of n specimens into halves (membership of half A): every h-subset (h = n/2)
// in lexicographic order if there are at most o.max_splits (for even n those containing
// specimen 0: the other half is the mirror image of the same split), else o.max_splits random
// ones (seeded). None below 4 specimens.
std::vector<std::vector<int>> balanced_splits(std::size_t n, const StationarityOptions& o) {
  const std::size_t h = n / 2;
  std::vector<std::vector<int>> splits;
  if (h < 2) return splits;
  std::vector<int> pick(n, 0);
  std::fill(pick.end() - static_cast<std::ptrdiff_t>(h), pick.end(), 1);
  double count = 1;
  for (std::size_t i = 0; i < h; ++i) count = count * static_cast<double>(n - i) / static_cast<double>(i + 1);
  if (count / (n % 2 == 0 ? 2 : 1) <= o.max_splits) {
    do {
      if (n % 2 == 1 || pick[0] == 1) splits.push_back(pick);
    } while (std::next_permutation(pick.begin(), pick.end()));
  } else {
    numeric::Rng rng(o.seed ^ 0x5eed5eedULL);
    std::vector<int> base(n, 0);
    std::fill(base.begin(), base.begin() + static_cast<std::ptrdiff_t>(h), 1);
    for (int s = 0; s < o.max_splits; ++s) {
      auto p = base;
      for (std::size_t i = n - 1; i > 0; --i) std::swap(p[i], p[rng.below(i + 1)]);  // Fisher-Yates
      splits.push_back(p);
    }
  }
  return splits;
}

// Size on the study's own data: every balanced split of the specimens (or max_splits random
// ones), one Welch test of the two halves' specimen means per split and interval; and each
// interval cut at its midpoint, paired over specimens.
json split_data_size(const std::vector<SpecimenSeries>& sp, const StationarityOptions& o) {
  const std::size_t n = sp.size(), h = n / 2;
  json out;
  const std::vector<std::vector<int>> splits = balanced_splits(n, o);
  int tests = 0, rej = 0, rej_old = 0;
  for (auto [a, b] : o.intervals) {
    Windows w = windows_of(sp, a, b);
    Sample m = means_of(w);
    for (auto& s : splits) {
      Sample ma, mb;
      std::vector<const Sample*> wa, wb;
      for (std::size_t i = 0; i < n; ++i) {
        (s[i] ? ma : mb).push_back(m[i]);
        (s[i] ? wa : wb).push_back(&w[i]);
      }
      ++tests;
      rej += !welch_t(ma, mb, o.alpha).equal;
      rej_old += sokal_welch_p(wa, wb, o.alpha) < o.alpha;
    }
  }
  json sh = fraction_json(rej, tests);
  sh["splits"] = splits.size();
  sh["test"] = "welch_t_over_specimen_means";
  sh["sokal_welch"] = fraction_json(rej_old, tests);
  if (h < 2) sh["note"] = "needs at least 4 specimens";
  out["specimen_halves"] = sh;
  // strain halves
  tests = rej = rej_old = 0;
  for (auto [a, b] : o.intervals) {
    const double mid = 0.5 * (a + b);
    auto c = compare_windows(windows_of(sp, a, mid), windows_of(sp, mid, b), o.alpha);
    ++tests;
    rej += !c.paired.equal;
    rej_old += c.p_sokal_welch < o.alpha;
  }
  json st = fraction_json(rej, tests);
  st["test"] = "paired_t_over_specimens";
  st["sokal_welch"] = fraction_json(rej_old, tests);
  out["strain_halves"] = st;
  return out;
}

// Synthetic size with the autocorrelation and between-specimen spread measured on [a, b) U [c, d).
json synthetic_size_json(const std::vector<SpecimenSeries>& sp, std::pair<double, double> A, std::pair<double, double> B,
                         const StationarityOptions& o) {
  const double lo = std::min(A.first, B.first), hi = std::max(A.second, B.second);
  Windows span = windows_of(sp, lo, hi);
  double tau = 0, var_w = 0, var_mean_within = 0, na = 0, nb = 0;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const double t = integrated_autocorrelation_time(span[i]), v = var_of(span[i]);
    tau += t;
    var_w += v;
    var_mean_within += v * t / static_cast<double>(span[i].size());
    na += static_cast<double>(window(sp[i], sp[i].stress_ratio, 1, A.first, A.second).size());
    nb += static_cast<double>(window(sp[i], sp[i].stress_ratio, 1, B.first, B.second).size());
  }
  const double k = static_cast<double>(sp.size());
  SizeModel m;
  m.specimens = sp.size();
  m.tau = tau / k;
  m.var_within = var_w / k;
  // one-way random effects: spread of the specimen means minus what the within-specimen noise explains
  m.var_between = std::max(0.0, var_of(means_of(span)) - var_mean_within / k);
  m.n_a = static_cast<std::size_t>(std::lround(na / k));
  m.n_b = static_cast<std::size_t>(std::lround(nb / k));
  json j;
  j["model"] = {{"tau_int", m.tau}, {"phi", (m.tau - 1) / (m.tau + 1)}, {"var_within", m.var_within},
                {"var_between", m.var_between}, {"samples_per_window", {m.n_a, m.n_b}}, {"specimens", m.specimens},
                {"measured_on", {lo, hi}}};
  for (int with_offset : {1, 0}) {
    SizeModel mm = m;
    if (!with_offset) mm.var_between = 0;
    auto r = synthetic_size(mm, o.alpha, o.size_reps, o.seed);
    const int reps = r.reps;
    json x = fraction_json(static_cast<int>(std::lround(r.rejected_paired * reps)), reps);
    x["sokal_welch"] = fraction_json(static_cast<int>(std::lround(r.rejected_sokal_welch * reps)), reps);
    x["mean_ci_miss"] = fraction_json(static_cast<int>(std::lround(r.ci_miss_specimens * reps)), reps);
    x["mean_ci_miss_sokal"] = fraction_json(static_cast<int>(std::lround(r.ci_miss_sokal * reps)), reps);
    j[with_offset ? "ar1_plus_specimen_offset" : "ar1_only"] = x;
  }
  return j;
}

// q/p at a given forward strain by linear interpolation between series samples.
double at_strain(const SpecimenSeries& s, double e) {
  for (std::size_t k = 1; k < s.strain.size(); ++k) {
    if (s.phase[k] != 1 || s.phase[k - 1] != 1) continue;
    double e0 = s.strain[k - 1], e1 = s.strain[k];
    if ((e0 - e) * (e1 - e) <= 0 && e1 != e0) {
      double w = (e - e0) / (e1 - e0);
      return (1 - w) * s.stress_ratio[k - 1] + w * s.stress_ratio[k];
    }
  }
  throw std::invalid_argument(s.name + ": forward phase does not reach eps11 = " + std::to_string(e));
}

json interval_name(double a, double b) { return json::array({a, b}); }

}  // namespace

WindowComparison compare_windows(const Windows& a, const Windows& b, double alpha) {
  if (a.size() != b.size() || a.size() < 2) throw std::invalid_argument("window comparison: needs the same >= 2 specimens on both sides");
  WindowComparison c;
  c.paired = paired_t(means_of(a), means_of(b), alpha);
  c.p_sokal_welch = sokal_welch_p(ptrs(a), ptrs(b), alpha);
  return c;
}

SizeResult synthetic_size(const SizeModel& m, double alpha, int reps, unsigned long long seed) {
  if (m.specimens < 2 || m.n_a < 2 || m.n_b < 2 || !(m.tau >= 1) || !(m.var_within > 0) || !(m.var_between >= 0))
    throw std::invalid_argument("synthetic size: needs >= 2 specimens, >= 2 samples per window, tau >= 1, variances >= 0");
  numeric::Rng rng(seed);
  const double phi = (m.tau - 1) / (m.tau + 1), sd = std::sqrt(m.var_within), sd_b = std::sqrt(m.var_between);
  const double innov = sd * std::sqrt(1 - phi * phi);
  SizeResult r;
  int rp = 0, ro = 0, cp = 0, co = 0;
  Windows A(m.specimens, Sample(m.n_a)), B(m.specimens, Sample(m.n_b));
  for (int k = 0; k < reps; ++k) {
    for (std::size_t i = 0; i < m.specimens; ++i) {
      const double u = sd_b * rng.normal();
      double y = sd * rng.normal();  // stationary start
      for (auto& v : A[i]) { v = u + y; y = phi * y + innov * rng.normal(); }
      for (auto& v : B[i]) { v = u + y; y = phi * y + innov * rng.normal(); }
    }
    auto c = compare_windows(A, B, alpha);
    rp += !c.paired.equal;
    ro += c.p_sokal_welch < alpha;
    // does the (1 - alpha) CI of window a's mean miss the true mean 0?
    const auto sm = summarize(means_of(A), 1 - alpha);
    cp += sm.mean_lo > 0 || sm.mean_hi < 0;
    Sample all;
    double neff = 0;
    for (auto& x : A) { all.insert(all.end(), x.begin(), x.end()); neff += effective_sample_size(x); }
    const auto so = summarize(all, 1 - alpha, neff);
    co += so.mean_lo > 0 || so.mean_hi < 0;
  }
  r.reps = reps;
  if (reps > 0) {
    r.rejected_paired = static_cast<double>(rp) / reps;
    r.rejected_sokal_welch = static_cast<double>(ro) / reps;
    r.ci_miss_specimens = static_cast<double>(cp) / reps;
    r.ci_miss_sokal = static_cast<double>(co) / reps;
  }
  return r;
}

json stationarity_and_ergodicity(const std::vector<SpecimenSeries>& sp, const StationarityOptions& o) {
  if (sp.size() < 2)
    throw std::invalid_argument("stationarity rests on the specimens (the independent units): needs at least 2 specimens per density, got " +
                                std::to_string(sp.size()));
  json out;
  // ---- stationarity across strain intervals
  json ints = json::array();
  std::vector<Windows> W;
  for (auto [a, b] : o.intervals) {
    W.push_back(windows_of(sp, a, b));
    ints.push_back(interval_json(W.back(), a, b, o));
  }
  out["stationarity"]["quantity"] = "q/p";
  out["stationarity"]["independent_unit"] = "specimen";
  out["stationarity"]["intervals"] = ints;
  json tests = json::array();
  for (std::size_t i = 0; i + 1 < W.size(); ++i) {
    json t;
    t["intervals"] = {interval_name(o.intervals[i].first, o.intervals[i].second),
                      interval_name(o.intervals[i + 1].first, o.intervals[i + 1].second)};
    auto c = compare_windows(W[i], W[i + 1], o.alpha);
    t["mean"] = test_json(c.paired);
    t["mean_p_sokal_welch"] = c.p_sokal_welch;  // the former, too narrow test, for comparison
    Sample la, lb;
    for (std::size_t s = 0; s < sp.size(); ++s) {
      la.push_back(std::log(var_of(W[i][s])));
      lb.push_back(std::log(var_of(W[i + 1][s])));
    }
    if (std::all_of(la.begin(), la.end(), [](double v) { return std::isfinite(v); }) &&
        std::all_of(lb.begin(), lb.end(), [](double v) { return std::isfinite(v); })) {
      t["variance"] = test_json(paired_t(la, lb, o.alpha));
      t["variance"]["test"] = "paired_t_log_within_variance";
    } else {
      t["variance"] = nullptr;  // a constant window (zero variance) has no log variance
    }
    if (o.size_reps > 0)
      t["size_synthetic"] = synthetic_size_json(sp, o.intervals[i], o.intervals[i + 1], o);
    tests.push_back(t);
  }
  out["stationarity"]["tests"] = tests;
  out["stationarity"]["size_split_data"] = split_data_size(sp, o);

  // ---- ergodicity: ensemble at one strain vs time statistics of each specimen
  Sample ens;
  for (auto& s : sp) ens.push_back(at_strain(s, o.ensemble_strain));
  json erg;
  erg["ensemble_strain"] = o.ensemble_strain;
  erg["time_window"] = interval_name(o.time_window.first, o.time_window.second);
  const auto es = summarize(ens, o.level);
  erg["ensemble"] = summary_json(es);
  json per = json::array();
  Sample time_pooled, time_means;
  int equal = 0, tested = 0;
  const double k = static_cast<double>(ens.size());
  for (auto& s : sp) {
    Sample w = window(s, s.stress_ratio, 1, o.time_window.first, o.time_window.second);
    if (w.size() < 2) throw std::invalid_argument(s.name + ": fewer than 2 samples in the ergodicity time window");
    const double neff = effective_sample_size(w);
    const auto sm = summarize(w, o.level, neff);
    json j = summary_json(sm);
    j["specimen"] = s.name;
    if (w.size() >= 2 * static_cast<std::size_t>(o.batches)) {
      const double bm = batch_means_variance(w, o.batches);
      j["n_eff_batch_means"] = bm > 0 ? json(sm.variance / bm) : json(nullptr);
      auto t = welch_t_moments(es.mean, es.variance / k, k - 1, sm.mean, bm, o.batches - 1, o.alpha);
      j["mean_equals_ensemble"] = test_json(t);
      equal += t.equal;
      ++tested;
    }
    per.push_back(j);
    Sample th = thin(w);
    time_pooled.insert(time_pooled.end(), th.begin(), th.end());
    time_means.push_back(sm.mean);
  }
  erg["time"] = per;
  erg["fraction_time_mean_equal"] = tested > 0 ? json(static_cast<double>(equal) / tested) : json(nullptr);
  erg["mean_of_time_means"] = summary_json(summarize(time_means, o.level));
  erg["mean_equal"] = test_json(paired_t(ens, time_means, o.alpha));
  if (time_pooled.size() >= 2) {
    double ve = es.variance, vt = summarize(time_pooled).variance;
    erg["variance_ratio_ensemble_over_time"] = vt > 0 ? json(ve / vt) : json(nullptr);
    erg["variance_equal"] = test_json(brown_forsythe({ens, time_pooled}, o.alpha));
  }
  out["ergodicity"] = erg;
  return out;
}

json convergence(const std::vector<SpecimenSeries>& dense, const std::vector<SpecimenSeries>& loose,
                 const StationarityOptions& o, bool snapshots) {
  json out;
  struct Q { const char* name; std::vector<double> SpecimenSeries::*field; };
  const Q qs[] = {{"stress_ratio", &SpecimenSeries::stress_ratio},
                  {"void_ratio", &SpecimenSeries::void_ratio},
                  {"fabric_anisotropy", &SpecimenSeries::fabric_anisotropy},
                  {"coordination", &SpecimenSeries::coordination},
                  {"coordination_rattler_free", &SpecimenSeries::coordination_rattler_free}};
  // each specimen's mean over the window (none: no sample in it)
  auto window_mean = [&](const SpecimenSeries& s, const std::vector<double>& v, int ph, std::pair<double, double> win) {
    Sample w;
    if (snapshots) {
      const double lo = std::min(win.first, win.second) - kSnapshotStrainTolerance;
      const double hi = std::max(win.first, win.second) + kSnapshotStrainTolerance;
      for (std::size_t k = 0; k < v.size() && k < s.strain.size(); ++k)
        if (s.phase[k] == ph && s.strain[k] >= lo && s.strain[k] <= hi && std::isfinite(v[k])) w.push_back(v[k]);
    } else {
      w = window(s, v, ph, win.first, win.second);
    }
    return w.empty() ? std::optional<double>() : std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size());
  };
  // the size of the dense-vs-loose verdict on the study's own values: each density's specimen
  // means split into halves (balanced_splits), one Welch test per split, the two densities'
  // splits together (a null comparison of the same kind and the same sizes / 2)
  auto halves_size = [&](const Sample& d, const Sample& l) {
    int tests = 0, rej = 0;
    std::size_t splits = 0;
    for (const Sample* x : {&d, &l}) {
      const auto sp = balanced_splits(x->size(), o);
      splits += sp.size();
      for (const auto& s : sp) {
        Sample a, b;
        for (std::size_t i = 0; i < x->size(); ++i) (s[i] ? a : b).push_back((*x)[i]);
        ++tests;
        rej += !welch_t(a, b, o.alpha).equal;
      }
    }
    json z = fraction_json(rej, tests);
    z["test"] = "welch_t_over_specimen_means";
    z["splits"] = splits;
    if (tests == 0) z["note"] = "needs at least 4 specimens of a density";
    return z;
  };
  for (int ph : {1, 2}) {
    auto win = ph == 1 ? o.forward_cs_window : o.reverse_cs_window;
    json p;
    p["window"] = interval_name(win.first, win.second);
    if (snapshots) p["samples"] = "snapshots";
    bool have = true;
    for (auto& q : qs) {
      bool any = false;
      for (const auto* side : {&dense, &loose})
        for (auto& s : *side) any = any || !(s.*(q.field)).empty();
      if (!any) continue;
      Sample d, l;
      for (auto& s : dense)
        if (auto m = window_mean(s, s.*(q.field), ph, win)) d.push_back(*m);
      for (auto& s : loose)
        if (auto m = window_mean(s, s.*(q.field), ph, win)) l.push_back(*m);
      json j;
      auto side = [&](const Sample& x) {
        if (x.empty()) return json(nullptr);
        if (x.size() == 1) return json{{"n", 1}, {"mean", x[0]}};
        json s = summary_json(summarize(x, o.level));
        auto b = bootstrap_mean(x, o.level, o.bootstrap_reps, o.seed);
        s["mean_bootstrap_ci"] = {b.lo, b.hi};
        return s;
      };
      j["dense"] = side(d);
      j["loose"] = side(l);
      if (d.size() >= 2 && l.size() >= 2) j["equal_means"] = test_json(welch_t(d, l, o.alpha));
      j["size_split_data"] = halves_size(d, l);
      if (d.empty() && l.empty()) have = false;
      p[q.name] = j;
    }
    out[ph == 1 ? "forward" : "reverse"] = have ? p : json(nullptr);
  }
  return out;
}

ZeroReach reach_zero(const std::vector<double>& strain, const std::vector<double>& lo, const std::vector<double>& hi) {
  const std::size_t n = std::min({strain.size(), lo.size(), hi.size()});
  ZeroReach z;
  z.snapshots = n;
  auto covers = [&](std::size_t k) { return lo[k] <= 0 && hi[k] >= 0; };
  for (std::size_t k = 0; k < n; ++k)
    if (covers(k)) { z.first_touch = strain[k]; break; }
  std::size_t first = n;
  for (std::size_t k = n; k-- > 0;) {
    if (covers(k)) first = k;
    else break;
  }
  if (first < n) {
    z.reached = true;
    z.strain = strain[first];
    z.covering_run = n - first;
    if (first > 0) z.last_excluding = strain[first - 1];
  }
  return z;
}

json zero_reach_json(const ZeroReach& z) {
  return {{"strain", z.reached ? json(z.strain) : json(nullptr)},
          {"bracket", z.reached ? json::array({fin(z.last_excluding), z.strain}) : json(nullptr)},
          {"first_touch", fin(z.first_touch)}, {"covering_snapshots", z.covering_run}, {"snapshots", z.snapshots},
          {"snapshots_without_ci", z.skipped}, {"reference_snapshots", z.reference_snapshots},
          {"reference_covered", z.reference_covered}};
}

json family_agreement(const std::vector<std::pair<std::string, ZeroReach>>& fam, bool decreasing) {
  // path coordinate t increases along the loading path; a bracket is the half-open (t_excl, t_reach]
  const double sgn = decreasing ? -1 : 1;
  double lo = -INFINITY, hi = INFINITY, smin = INFINITY, smax = -INFINITY;
  int reached = 0;
  json not_reached = json::array();
  json incomplete = json::array(), biased = json::array();
  std::size_t taking_part = 0;
  for (auto& [name, z] : fam) {
    if (z.skipped > z.snapshots) { incomplete.push_back(name); continue; }  // most of its curve is missing
    if (z.reference_not_covered()) { biased.push_back(name); continue; }   // cannot reach 0 even where it must
    ++taking_part;
    if (!z.reached) { not_reached.push_back(name); continue; }
    ++reached;
    lo = std::max(lo, std::isfinite(z.last_excluding) ? sgn * z.last_excluding : -INFINITY);
    hi = std::min(hi, sgn * z.strain);
    smin = std::min(smin, z.strain);
    smax = std::max(smax, z.strain);
  }
  json j;
  j["families"] = taking_part;
  j["incomplete"] = incomplete;
  j["reference_not_covered"] = biased;
  j["reached"] = reached;
  j["not_reached"] = not_reached;
  const bool overlap = reached > 0 && lo < hi;
  if (taking_part < 2) j["agree"] = nullptr;
  else j["agree"] = reached == 0 || (reached == static_cast<int>(taking_part) && overlap);
  j["strain_range"] = reached > 0 ? json::array({smin, smax}) : json(nullptr);
  // the common bracket in eps11, in path order (null end: from the first snapshot on)
  j["common_bracket"] = overlap ? json::array({std::isfinite(lo) ? json(sgn * lo) : json(nullptr), sgn * hi}) : json(nullptr);
  return j;
}

}  // namespace gran::stats

#include "stats/stationarity.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "stats/stats.hpp"

namespace gran::stats {
namespace {
using json = nlohmann::json;

json summary_json(const Summary& s) {
  return {{"n", s.n}, {"n_eff", s.n_eff}, {"mean", s.mean}, {"mean_ci", {s.mean_lo, s.mean_hi}},
          {"variance", s.variance}, {"variance_ci", {s.var_lo, s.var_hi}}};
}
json test_json(const TestResult& t) {
  auto fin = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"test", t.test}, {"statistic", fin(t.statistic)}, {"df1", t.df1}, {"df2", t.df2},
          {"p_value", t.p_value}, {"alpha", t.alpha}, {"equal", t.equal}};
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

Sample thin(const Sample& x) {
  if (x.size() < 4) return x;
  double neff = effective_sample_size(x);
  auto stride = static_cast<std::size_t>(std::max(1.0, std::ceil(static_cast<double>(x.size()) / neff)));
  Sample t;
  for (std::size_t i = 0; i < x.size(); i += stride) t.push_back(x[i]);
  return t;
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

json interval_name(double a, double b) {
  return json::array({a, b});
}

}  // namespace

json stationarity_and_ergodicity(const std::vector<SpecimenSeries>& sp, const StationarityOptions& o) {
  if (sp.empty()) throw std::invalid_argument("no specimens");
  json out;
  // ---- stationarity across strain intervals
  json ints = json::array();
  std::vector<Sample> pooled, thinned;
  std::vector<double> neffs;
  for (auto [a, b] : o.intervals) {
    Sample all, th;
    double neff = 0;
    for (auto& s : sp) {
      Sample w = window(s, s.stress_ratio, 1, a, b);
      if (w.size() < 2) throw std::invalid_argument(s.name + ": fewer than 2 bulk samples of q/p in eps11 [" +
                                                    std::to_string(a) + ", " + std::to_string(b) + ")");
      neff += effective_sample_size(w);
      all.insert(all.end(), w.begin(), w.end());
      Sample t = thin(w);
      th.insert(th.end(), t.begin(), t.end());
    }
    auto s = summarize(all, o.level, neff);
    json j = summary_json(s);
    j["interval"] = interval_name(a, b);
    auto bm = bootstrap_mean(th, o.level, o.bootstrap_reps, o.seed);
    j["mean_bootstrap_ci"] = {bm.lo, bm.hi};
    ints.push_back(j);
    pooled.push_back(all);
    thinned.push_back(th);
    neffs.push_back(neff);
  }
  out["stationarity"]["quantity"] = "q/p";
  out["stationarity"]["intervals"] = ints;
  json tests = json::array();
  for (std::size_t i = 0; i + 1 < pooled.size(); ++i) {
    json t;
    t["intervals"] = {interval_name(o.intervals[i].first, o.intervals[i].second),
                      interval_name(o.intervals[i + 1].first, o.intervals[i + 1].second)};
    t["mean"] = test_json(welch_t(pooled[i], pooled[i + 1], o.alpha, neffs[i], neffs[i + 1]));
    t["variance"] = test_json(brown_forsythe({thinned[i], thinned[i + 1]}, o.alpha));
    tests.push_back(t);
  }
  out["stationarity"]["tests"] = tests;

  // ---- ergodicity: ensemble at one strain vs time statistics of each specimen
  Sample ens;
  for (auto& s : sp) ens.push_back(at_strain(s, o.ensemble_strain));
  json erg;
  erg["ensemble_strain"] = o.ensemble_strain;
  erg["time_window"] = interval_name(o.time_window.first, o.time_window.second);
  if (ens.size() >= 2) erg["ensemble"] = summary_json(summarize(ens, o.level));
  else erg["ensemble"] = {{"n", 1}, {"mean", ens[0]}};
  json per = json::array();
  Sample time_pooled, time_means;
  int equal = 0, tested = 0;
  for (auto& s : sp) {
    Sample w = window(s, s.stress_ratio, 1, o.time_window.first, o.time_window.second);
    if (w.size() < 2) throw std::invalid_argument(s.name + ": fewer than 2 samples in the ergodicity time window");
    double neff = effective_sample_size(w);
    auto sm = summarize(w, o.level, neff);
    json j = summary_json(sm);
    j["specimen"] = s.name;
    if (ens.size() >= 2) {
      auto t = welch_t(ens, w, o.alpha, 0, neff);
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
  if (tested > 0) erg["fraction_time_mean_equal"] = static_cast<double>(equal) / tested;
  if (time_means.size() >= 2) erg["mean_of_time_means"] = summary_json(summarize(time_means, o.level));
  if (ens.size() >= 2 && time_pooled.size() >= 2) {
    double ve = summarize(ens).variance, vt = summarize(time_pooled).variance;
    erg["variance_ratio_ensemble_over_time"] = vt > 0 ? json(ve / vt) : json(nullptr);
    erg["variance_equal"] = test_json(brown_forsythe({ens, time_pooled}, o.alpha));
    erg["mean_equal"] = test_json(welch_t(ens, time_pooled, o.alpha));
  }
  out["ergodicity"] = erg;
  return out;
}

json convergence(const std::vector<SpecimenSeries>& dense, const std::vector<SpecimenSeries>& loose,
                 const StationarityOptions& o) {
  json out;
  struct Q { const char* name; std::vector<double> SpecimenSeries::*field; };
  const Q qs[] = {{"stress_ratio", &SpecimenSeries::stress_ratio},
                  {"void_ratio", &SpecimenSeries::void_ratio},
                  {"fabric_anisotropy", &SpecimenSeries::fabric_anisotropy},
                  {"coordination", &SpecimenSeries::coordination}};
  for (int ph : {1, 2}) {
    auto win = ph == 1 ? o.forward_cs_window : o.reverse_cs_window;
    json p;
    p["window"] = interval_name(win.first, win.second);
    bool have = true;
    for (auto& q : qs) {
      Sample d, l;
      for (auto& s : dense) {
        Sample w = window(s, s.*(q.field), ph, win.first, win.second);
        if (!w.empty()) d.push_back(std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size()));
      }
      for (auto& s : loose) {
        Sample w = window(s, s.*(q.field), ph, win.first, win.second);
        if (!w.empty()) l.push_back(std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size()));
      }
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
      if (d.empty() && l.empty()) have = false;
      p[q.name] = j;
    }
    out[ph == 1 ? "forward" : "reverse"] = have ? p : json(nullptr);
  }
  return out;
}

json strain_reaching_zero(const std::vector<double>& strain, const std::vector<double>& lo,
                          const std::vector<double>& hi) {
  std::size_t n = std::min({strain.size(), lo.size(), hi.size()});
  std::size_t first = n;
  for (std::size_t k = n; k-- > 0;) {
    if (lo[k] <= 0 && hi[k] >= 0) first = k;
    else break;
  }
  return first < n ? json(strain[first]) : json(nullptr);
}

}  // namespace gran::stats

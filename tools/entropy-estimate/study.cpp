#include "study.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/errors.hpp"
#include "io/atomic_file.hpp"

namespace gran::entropy_tool {

using gran::DataError;
using gran::UsageError;
using entropy::Axis;

namespace {

double parse_end(const std::string& t) {
  if (t == "pi") return M_PI;
  std::size_t used = 0;
  const double v = std::stod(t, &used);
  if (used != t.size() || !std::isfinite(v)) throw std::invalid_argument(t);
  return v;
}

const char* kind_name(Axis::Kind k) {
  return k == Axis::Kind::open ? "open" : k == Axis::Kind::bounded ? "bounded" : "periodic";
}

}  // namespace

std::vector<StrainWindow> parse_windows(const std::string& s, const std::string& what) {
  std::vector<StrainWindow> out;
  std::istringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto k = item.find(':');
    try {
      if (k == std::string::npos) throw std::invalid_argument("");
      const double lo = parse_end(item.substr(0, k)), hi = parse_end(item.substr(k + 1));
      if (!(hi >= lo)) throw std::invalid_argument("");
      out.push_back({lo, hi});
    } catch (const std::exception&) {
      throw UsageError(what + ": expected LO:HI[,LO:HI...] (eps11 %, LO <= HI), got '" + s + "'");
    }
  }
  if (out.empty()) throw UsageError(what + ": empty window list");
  return out;
}

double window_tolerance(const std::vector<double>& pct) {
  std::vector<double> v = pct;
  std::sort(v.begin(), v.end());
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] > v[i - 1]) gap = std::min(gap, v[i] - v[i - 1]);
  return std::isfinite(gap) ? gap / 10 : 1e-3;
}

double nominal_strain(double recorded, double tol) {
  const double g = std::pow(10.0, std::floor(std::log10(tol)));
  const double n = std::round(recorded / g) * g;
  return n == 0 ? 0.0 : n;  // no -0
}

std::vector<WindowFrame> select_window(const std::vector<double>& eps11, const std::vector<int>& phase, int ph,
                                       const std::vector<StrainWindow>& windows, double* tol_out) {
  std::vector<double> pct;
  for (std::size_t k = 0; k < eps11.size() && k < phase.size(); ++k)
    if (phase[k] == ph) pct.push_back(100 * eps11[k]);
  const double tol = window_tolerance(pct);
  if (tol_out) *tol_out = tol;
  std::vector<WindowFrame> out;
  for (std::size_t k = 0; k < eps11.size() && k < phase.size(); ++k) {
    if (phase[k] != ph) continue;
    const double e = 100 * eps11[k];
    for (const auto& w : windows)
      if (e >= w.lo - tol && e <= w.hi + tol) {
        out.push_back({k, e, nominal_strain(e, tol)});
        break;
      }
  }
  return out;
}

StatedOmega stated_omega(const std::string& q) {
  using K = Axis::Kind;
  auto ax = [](double lo, double hi, K k) { Axis a; a.lo = lo; a.hi = hi; a.kind = k; return a; };
  if (q == "particles/coordination") return {ax(2, 12, K::bounded), true};
  if (q == "voids/valence") return {ax(3, 40, K::bounded), true};
  if (q == "contacts/journal") return {ax(0, 40, K::bounded), true};
  if (q == "contacts/orientation") return {ax(0, M_PI, K::periodic), false};
  if (q == "voids/void_ratio") return {ax(0, 20, K::bounded), false};
  if (q == "particles/stress_pressure" || q == "contacts/normal_force") return {ax(0, 20, K::bounded), false};
  if (q == "particles/stress_deviator" || q == "particles/stress_shear" || q == "contacts/tangential_force")
    return {ax(-20, 20, K::open), false};
  return {ax(-100, 100, K::open), false};  // movements (per unit strain, / d_mean)
}

Axis choose_axis(const StatedOmega& s, const DataRange& r, double pad) {
  Axis a = s.axis;
  if (r.n == 0 || a.kind == Axis::Kind::periodic) return a;
  if (s.discrete) {
    a.lo = std::min(a.lo, std::floor(r.min));
    a.hi = std::max(a.hi, std::ceil(r.max));
    return a;
  }
  const double w = r.max - r.min;
  if (a.kind == Axis::Kind::bounded) {
    a.lo = std::min(a.lo, r.min);  // the physical end (0); data below it would widen it
    a.hi = std::max(a.hi, r.max + pad * w);
    return a;
  }
  if (w > 0) { a.lo = r.min - pad * w; a.hi = r.max + pad * w; }
  else { a.lo = r.min - 0.5; a.hi = r.max + 0.5; }
  return a;
}

nlohmann::json axis_json(const Axis& a) {
  return {{"lo", a.lo}, {"hi", a.hi}, {"kind", kind_name(a.kind)}};
}

Axis axis_from_json(const nlohmann::json& j, const std::string& where) {
  Axis a;
  if (!j.is_object() || !j.contains("lo") || !j.contains("hi") || !j["lo"].is_number() || !j["hi"].is_number() ||
      !j.contains("kind") || !j["kind"].is_string())
    throw DataError(where, "an axis needs numbers lo, hi and a kind");
  a.lo = j["lo"].get<double>();
  a.hi = j["hi"].get<double>();
  const std::string k = j["kind"].get<std::string>();
  if (k == "open") a.kind = Axis::Kind::open;
  else if (k == "bounded") a.kind = Axis::Kind::bounded;
  else if (k == "periodic") a.kind = Axis::Kind::periodic;
  else throw DataError(where, "axis kind '" + k + "' is not open, bounded or periodic");
  if (!(std::isfinite(a.lo) && std::isfinite(a.hi) && a.hi > a.lo)) throw DataError(where, "axis needs finite lo < hi");
  return a;
}

std::map<std::string, std::vector<Axis>> read_boxes(const std::string& path) {
  const auto doc = nlohmann::json::parse(io::read_text(path), nullptr, false);
  if (doc.is_discarded()) throw DataError(path, "not JSON");
  if (!doc.is_object() || doc.value("schema", "") != "entropy-boxes/1" || !doc.contains("results") ||
      !doc["results"].is_object() || !doc["results"].contains("boxes") || !doc["results"]["boxes"].is_object())
    throw DataError(path, "not a boxes file (schema entropy-boxes/1 with results.boxes; made by entropy-estimate --boxes-from)");
  std::map<std::string, std::vector<Axis>> out;
  for (auto it = doc["results"]["boxes"].begin(); it != doc["results"]["boxes"].end(); ++it) {
    if (!it.value().is_array() || it.value().empty()) throw DataError(path, it.key() + ": expected a list of axes");
    for (const auto& a : it.value()) out[it.key()].push_back(axis_from_json(a, path + ": " + it.key()));
  }
  return out;
}

}  // namespace gran::entropy_tool

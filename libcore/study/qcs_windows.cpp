#include "study/qcs_windows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "base/errors.hpp"

namespace gran::study {

namespace {

double parse_end(const std::string& t) {
  if (t == "pi") return M_PI;
  std::size_t used = 0;
  const double v = std::stod(t, &used);
  if (used != t.size() || !std::isfinite(v)) throw std::invalid_argument(t);
  return v;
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

}  // namespace gran::study

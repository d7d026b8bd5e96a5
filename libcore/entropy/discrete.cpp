#include "entropy/discrete.hpp"

#include <cmath>
#include <set>
#include <sstream>

namespace gran::entropy {

Histogram count_states(const Samples& X) {
  check_finite(X, "discrete entropy", 1);
  Histogram h;
  h.dim = std::size_t(X.cols());
  State s(h.dim);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      const double v = X(i, j);
      if (v != std::round(v) || std::fabs(v) > 9e15) {
        std::ostringstream m;
        m << "discrete entropy: value " << v << " at row " << i << ", column " << j
          << " is not an integer; bin continuous data with a continuous estimator instead";
        throw EntropyError(m.str());
      }
      s[j] = static_cast<long long>(v);
    }
    h.counts[s] += 1;
  }
  h.n = double(X.rows());
  return h;
}

DiscreteEntropy discrete_entropy(const Histogram& h) {
  if (!(h.n > 0)) throw EntropyError("discrete entropy: empty histogram");
  DiscreteEntropy r;
  r.n = h.n;
  double f1 = 0;
  for (const auto& [s, c] : h.counts) {
    if (c <= 0) continue;
    const double p = c / h.n;
    r.plugin -= p * std::log(p);
    ++r.k_observed;
    if (c == 1) f1 += 1;
  }
  r.singletons = std::size_t(f1);
  r.miller_madow = r.plugin + double(r.k_observed - 1) / (2 * h.n);
  // Chao & Shen (2003): coverage-adjusted Horvitz-Thompson estimator.
  if (f1 >= h.n) f1 = h.n - 1;  // all singletons: their recommended adjustment
  r.coverage = h.n > 1 ? 1 - f1 / h.n : 1;
  double cs = 0;
  for (const auto& [s, c] : h.counts) {
    if (c <= 0) continue;
    const double pa = r.coverage * c / h.n;
    const double incl = 1 - std::pow(1 - pa, h.n);
    cs -= pa * std::log(pa) / incl;
  }
  r.chao_shen = h.n > 1 ? cs : r.plugin;
  return r;
}

double log_lattice_size(const Box& box) {
  double s = 0;
  for (std::size_t j = 0; j < box.dim(); ++j) {
    const auto& a = box.axes[j];
    if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || a.hi < a.lo ||
        a.lo != std::round(a.lo) || a.hi != std::round(a.hi)) {
      std::ostringstream m;
      m << "discrete Omega axis " << j << " is [" << a.lo << ", " << a.hi
        << "]: need integer lo <= hi (|Omega| = prod (hi - lo + 1))";
      throw EntropyError(m.str());
    }
    s += std::log(a.hi - a.lo + 1);
  }
  return s;
}

double mass_outside(const Histogram& h, const Box& box) {
  double out = 0;
  for (const auto& [s, c] : h.counts)
    for (std::size_t j = 0; j < s.size() && j < box.dim(); ++j)
      if (double(s[j]) < box.axes[j].lo || double(s[j]) > box.axes[j].hi) { out += c; break; }
  return out / h.n;
}

KLResult discrete_kl(const Histogram& p, const Histogram& q, double alpha, const Box* omega) {
  if (!(p.n > 0) || !(q.n > 0)) throw EntropyError("discrete KL: empty histogram");
  if (p.dim != q.dim) throw EntropyError("discrete KL: p and q have different dimensions");
  if (alpha < 0 || !std::isfinite(alpha)) throw EntropyError("discrete KL: pseudo-count must be >= 0");
  KLResult r;
  r.pseudo_count = alpha;
  // K for smoothing: |Omega| if given, else the union of the supports.
  double K = 0;
  if (omega) {
    K = std::exp(log_lattice_size(*omega));
  } else {
    std::set<State> u;
    for (const auto& kv : p.counts) u.insert(kv.first);
    for (const auto& kv : q.counts) u.insert(kv.first);
    K = double(u.size());
  }
  double kl = 0, bias = 0, kp = 0;
  for (const auto& [s, c] : p.counts) {
    if (c <= 0) continue;
    const double ps = c / p.n;
    kp += 1;
    auto it = q.counts.find(s);
    const double m = it == q.counts.end() ? 0 : it->second;
    if (m <= 0) {
      r.p_mass_unsupported += ps;
      ++r.states_unsupported;
    }
    const double qs = (m + alpha) / (q.n + alpha * K);
    if (qs > 0) {
      kl += ps * std::log(ps / qs);
      bias += ps * (1 - qs) / (2 * q.n * qs);
    }
  }
  bias += (kp - 1) / (2 * p.n);
  if (r.states_unsupported > 0 && alpha == 0) {
    r.finite = false;
    r.kl = r.kl_bias_corrected = std::numeric_limits<double>::infinity();
    std::ostringstream m;
    m << "p has mass " << r.p_mass_unsupported << " on " << r.states_unsupported
      << " state(s) where q has none: KL = +inf (H^cs = -inf); give a pseudo-count to smooth q";
    r.note = m.str();
  } else {
    r.kl = kl;
    r.kl_bias_corrected = kl - bias;
    if (r.states_unsupported > 0) {
      std::ostringstream m;
      m << "p has mass " << r.p_mass_unsupported << " on " << r.states_unsupported
        << " state(s) unseen in q; q smoothed with pseudo-count " << alpha << " over K = " << K << " states";
      r.note = m.str();
    }
  }
  return r;
}

}  // namespace gran::entropy

#include "entropy/discrete.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace gran::entropy {
namespace {

// r(x) = psi1(x) - 1/x, accurate also for large x (where psi1 ~ 1/x and the difference matters):
// recurrence psi1(x) = psi1(x + 1) + 1/x^2 up to x >= 20, then the asymptotic series
// psi1(x) = 1/x + 1/(2x^2) + sum_k B_2k / x^(2k+1) (Abramowitz & Stegun 6.4.12).
double trigamma_minus_inv(double x) {
  const double x0 = x;
  double acc = 0;
  while (x < 20) { acc += 1 / (x * x); x += 1; }  // next series term at 20: 3e-18
  const double f = 1 / (x * x);
  const double tail = f * (0.5 + (1 / x) * (1.0 / 6 - f * (1.0 / 30 - f * (1.0 / 42 - f * (1.0 / 30 - f * 5.0 / 66)))));
  // psi1(x0) = acc + 1/x + tail;  minus 1/x0
  return acc + (x0 == x ? tail : tail + 1 / x - 1 / x0);
}

// ln Gamma(x + n) - ln Gamma(x), x > 0, n >= 0, without the cancellation of two huge lgammas
// at large x: Stirling with the 1/(12z) ... 1/(1680 z^7) series (error < 2e-15 for z >= 20).
double lgamma_diff(double x, double n) {
  if (n == 0) return 0;
  if (x < 20) return std::lgamma(x + n) - std::lgamma(x);
  auto S = [](double z) {
    const double f = 1 / (z * z);
    return (1 / z) * (1.0 / 12 - f * (1.0 / 360 - f * (1.0 / 1260 - f / 1680)));
  };
  const double z = x + n;
  return (x - 0.5) * std::log1p(n / x) + n * std::log(z) - n + S(z) - S(x);
}

}  // namespace

double trigamma(double x) {
  if (!(x > 0)) throw EntropyError("trigamma: argument must be positive");
  return trigamma_minus_inv(x) + 1 / x;
}

double nsb_xi(double a, double K) { return digamma(K * a + 1) - digamma(a + 1); }

Histogram count_states(const Samples& X) {
  check_finite(X, "discrete entropy", 1);
  Histogram h;
  h.dim = std::size_t(X.cols());
  const Eigen::Index n = X.rows(), d = X.cols();
  std::vector<long long> lo(h.dim), hi(h.dim), v(std::size_t(n * d));  // v: the states, row-major
  for (Eigen::Index i = 0; i < n; ++i)  // row by row: the error names the first bad value of the file
    for (Eigen::Index j = 0; j < d; ++j) {
      const double x = X(i, j);
      const long long s = std::fabs(x) <= 9e15 ? static_cast<long long>(x) : 0;
      if (double(s) != x) {
        std::ostringstream m;
        m << "discrete entropy: value " << x << " at row " << i << ", column " << j
          << " is not an integer; bin continuous data with a continuous estimator instead";
        throw EntropyError(m.str());
      }
      v[std::size_t(i * d + j)] = s;
      if (i == 0 || s < lo[std::size_t(j)]) lo[std::size_t(j)] = s;
      if (i == 0 || s > hi[std::size_t(j)]) hi[std::size_t(j)] = s;
    }
  h.n = double(n);
  // a small lattice box (coordination, valence, journal): count in a flat array indexed
  // lexicographically (column 0 most significant, the map's order), then fill the map in order
  double cells = 1;
  for (std::size_t j = 0; j < h.dim; ++j) cells *= double(hi[j] - lo[j] + 1);
  if (cells <= std::max(4096.0, 4.0 * double(n))) {
    std::vector<double> c(std::size_t(cells), 0.0);
    for (Eigen::Index i = 0; i < n; ++i) {
      std::size_t idx = 0;
      for (std::size_t j = 0; j < h.dim; ++j)
        idx = idx * std::size_t(hi[j] - lo[j] + 1) + std::size_t(v[std::size_t(i * d) + j] - lo[j]);
      c[idx] += 1;
    }
    State s(h.dim);
    for (std::size_t idx = 0; idx < c.size(); ++idx) {
      if (c[idx] == 0) continue;
      std::size_t r = idx;
      for (std::size_t j = h.dim; j-- > 0;) {
        const std::size_t w = std::size_t(hi[j] - lo[j] + 1);
        s[j] = lo[j] + static_cast<long long>(r % w);
        r /= w;
      }
      h.counts.emplace_hint(h.counts.end(), s, c[idx]);
    }
    return h;
  }
  State s(h.dim);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < d; ++j) s[std::size_t(j)] = v[std::size_t(i * d + j)];
    h.counts[s] += 1;
  }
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

namespace {

struct CountGroup {
  double c, m;  // count value, number of states with that count
};

// One node of the NSB integral at t = ln a: log integrand ln[p(n|a) dxi/da a] (up to a constant)
// and the Dirichlet posterior moments E[H|n,a], E[H^2|n,a].
struct NsbNode {
  double logf = 0, h1 = 0, h2 = 0;
};

NsbNode nsb_node(double t, const std::vector<CountGroup>& g, double N, double K, bool moments) {
  NsbNode r;
  const double a = std::exp(t), A = K * a;
  double logev = -lgamma_diff(A, N);
  for (const auto& q : g) logev += q.m * lgamma_diff(a, q.c);
  // dxi/da = K psi1(Ka+1) - psi1(a+1), written without cancelling the two 1/x leading terms
  const double dxi = K * trigamma_minus_inv(K * a + 1) - trigamma_minus_inv(a + 1) + (K - 1) / ((K * a + 1) * (a + 1));
  r.logf = logev + std::log(dxi) + t;
  if (!moments) return r;
  const double Ap = N + A;  // posterior Dirichlet total
  const double psiA1 = digamma(Ap + 1), psiA2 = digamma(Ap + 2), tA2 = trigamma(Ap + 2);
  double h1 = 0, su = 0, su2 = 0, sal2 = 0, diag = 0;
  for (const auto& q : g) {
    const double al = q.c + a;
    if (q.m <= 0) continue;
    h1 += q.m * al / Ap * (psiA1 - digamma(al + 1));
    const double u = al * (digamma(al + 1) - psiA2);
    su += q.m * u;
    su2 += q.m * u * u;
    sal2 += q.m * al * al;
    const double dd = digamma(al + 2) - psiA2;
    diag += q.m * al * (al + 1) * (dd * dd + trigamma(al + 2) - tA2);
  }
  const double off = (su * su - su2) - tA2 * (Ap * Ap - sal2);
  r.h1 = h1;
  r.h2 = (off + diag) / (Ap * (Ap + 1));
  return r;
}

}  // namespace

NsbResult nsb_entropy(const Histogram& h, double K) {
  if (!(h.n > 0)) throw EntropyError("NSB entropy: empty histogram");
  if (!std::isfinite(K) || K < 1) {
    std::ostringstream m;
    m << "NSB entropy: alphabet size K = " << K << " must be finite and >= 1";
    throw EntropyError(m.str());
  }
  std::map<double, double> by_count;  // count value -> number of states
  double kobs = 0;
  for (const auto& [s, c] : h.counts)
    if (c > 0) { by_count[c] += 1; kobs += 1; }
  if (kobs > K) {
    std::ostringstream m;
    m << "NSB entropy: " << kobs << " occupied states but alphabet size K = " << K
      << "; K must count every possible state (give the box Omega)";
    throw EntropyError(m.str());
  }
  NsbResult r;
  r.K = K;
  if (K == 1) { r.value = 0; r.sd = 0; r.a_map = 1; return r; }  // one state: H = 0 exactly
  std::vector<CountGroup> g;
  for (const auto& [c, m] : by_count) g.push_back({c, m});
  if (K - kobs > 0) g.push_back({0, K - kobs});
  const double N = h.n;
  // 1) coarse scan of ln f on t = ln a in [-ln K - 40, ln(N+1) + 40]: below a = 1/K the integrand
  //    falls as (K a)^{K_obs}, above a ~ N it falls as 1/a, so the ends carry < e^-35 of the mass.
  const double t_lo = -std::log(K) - 40, t_hi = std::log(N + 1) + 40, step = 0.25;
  const int nc = int(std::ceil((t_hi - t_lo) / step));
  std::vector<double> tc(nc + 1), lc(nc + 1);
  int jmax = 0;
  for (int j = 0; j <= nc; ++j) {
    tc[j] = t_lo + j * step;
    lc[j] = nsb_node(tc[j], g, N, K, false).logf;
    if (lc[j] > lc[jmax]) jmax = j;
  }
  // 2) the mode by golden section inside the bracket of the best coarse node
  auto lf = [&](double t) { return nsb_node(t, g, N, K, false).logf; };
  double lo = tc[std::max(jmax - 1, 0)], hi = tc[std::min(jmax + 1, nc)];
  const double gr = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo), f1 = lf(x1), f2 = lf(x2);
  for (int it = 0; it < 80 && hi - lo > 1e-10; ++it) {
    if (f1 < f2) { lo = x1; x1 = x2; f1 = f2; x2 = lo + gr * (hi - lo); f2 = lf(x2); }
    else { hi = x2; x2 = x1; f2 = f1; x1 = hi - gr * (hi - lo); f1 = lf(x1); }
  }
  double tm = 0.5 * (lo + hi), lmax = lf(tm);
  if (lc[jmax] > lmax) { tm = tc[jmax]; lmax = lc[jmax]; }  // mode at a scan end
  r.a_map = std::exp(tm);
  // width of the mode from the curvature of ln f (clamped to [1e-6, 1])
  const double e = 1e-3;
  const double curv = (lf(tm + e) - 2 * lmax + lf(tm - e)) / (e * e);
  const double sigma = curv < -1 ? std::max(1e-6, 1 / std::sqrt(-curv)) : 1.0;
  // 3) integration range: walk out from the mode until ln f < max - 45 (or the scan ends);
  //    also cover every coarse node above that level (a second mode would be caught here)
  const double drop = 45;
  std::size_t evals = std::size_t(nc) + 90;
  auto walk = [&](double dir, double lim) {
    double t = tm, ws = std::min(step, sigma);
    while ((t - lim) * dir < 0 && lf(t) > lmax - drop) { t += dir * ws; ws = std::min(step, ws * 1.5); ++evals; }
    return dir < 0 ? std::max(t, lim) : std::min(t, lim);
  };
  double a_lo = walk(-1, t_lo), a_hi = walk(1, t_hi);
  for (int j = 0; j <= nc; ++j)
    if (lc[j] > lmax - drop) { a_lo = std::min(a_lo, tc[j] - step); a_hi = std::max(a_hi, tc[j] + step); }
  a_lo = std::max(a_lo, t_lo); a_hi = std::min(a_hi, t_hi);
  // 4) 16-point Gauss-Legendre panels, width min(2 sigma, 1) at the mode growing by 1.25 per
  //    panel away from it (capped at 1: ln f is smooth on that scale away from a sharp mode)
  static const double xg[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
                               0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
  static const double wg[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                               0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};
  const double pw0 = std::min(2 * sigma, 1.0);
  double Z = 0, S1 = 0, S2 = 0;
  auto panel = [&](double u, double v) {
    const double c = 0.5 * (u + v), hw = 0.5 * (v - u);
    for (int k = 0; k < 16; ++k) {
      const double x = c + (k < 8 ? -1 : 1) * xg[k % 8] * hw;
      const NsbNode nd = nsb_node(x, g, N, K, true);
      const double wt = wg[k % 8] * hw * std::exp(nd.logf - lmax);
      Z += wt; S1 += wt * nd.h1; S2 += wt * nd.h2;
    }
    evals += 16;
  };
  const double tmid = std::min(std::max(tm, a_lo), a_hi);
  for (double dir : {-1.0, 1.0}) {
    const double end = dir < 0 ? a_lo : a_hi;
    double t = tmid, pw = pw0;
    while ((end - t) * dir > 1e-12) {
      const double t2 = (end - (t + dir * pw)) * dir < 0.25 * pw ? end : t + dir * pw;  // no sliver panel
      panel(std::min(t, t2), std::max(t, t2));
      t = t2;
      pw = std::min(1.0, pw * 1.25);
    }
  }
  r.nodes = evals;
  if (!(Z > 0) || !std::isfinite(S1) || !std::isfinite(S2))
    throw EntropyError("NSB entropy: posterior over the concentration could not be normalised");
  r.value = S1 / Z;
  r.sd = std::sqrt(std::max(0.0, S2 / Z - r.value * r.value));
  return r;
}

Alphabet nsb_alphabet(const Histogram& h, const Box* omega) {
  Alphabet a;
  if (omega && omega->dim() == h.dim && omega->finite()) {
    try {
      const double K = std::exp(log_lattice_size(*omega));
      if (mass_outside(h, *omega) == 0) { a.K = std::round(K); a.source = "Omega"; return a; }
    } catch (const EntropyError&) {
    }
  }
  if (h.counts.empty()) throw EntropyError("NSB alphabet: empty histogram");
  double K = 1;
  for (std::size_t j = 0; j < h.dim; ++j) {
    long long mn = h.counts.begin()->first[j], mx = mn;
    for (const auto& kv : h.counts) { mn = std::min(mn, kv.first[j]); mx = std::max(mx, kv.first[j]); }
    K *= double(mx - mn + 1);
  }
  a.K = K;
  a.source = "observed range";
  return a;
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

KLResult discrete_kl(const Histogram& p, const Histogram& q, double alpha, const Box* omega, UnseenStates unseen) {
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
  const bool common = alpha == 0 && unseen == UnseenStates::common_support;
  // p's count on the states q saw (common support) or all of p; q's count
  double np = p.n;
  const double mq = q.n;
  double n_out = 0;  // p rows on states q never saw
  for (const auto& [s, c] : p.counts) {
    auto it = q.counts.find(s);
    if (c > 0 && (it == q.counts.end() || it->second <= 0)) {
      n_out += c;
      ++r.states_unsupported;
    }
  }
  r.p_mass_unsupported = n_out / p.n;
  if (common) {
    np = p.n - n_out;  // p conditioned on supp q; q itself is not renormalised
    if (!(np > 0)) {
      r.finite = false;
      r.kl = r.kl_bias_corrected = std::numeric_limits<double>::infinity();
      r.note = "p and q have no state in common: KL = +inf (H^cs = -inf)";
      return r;
    }
  }
  double kl = 0, bias = 0, kp = 0;
  for (const auto& [s, c] : p.counts) {
    if (c <= 0) continue;
    auto it = q.counts.find(s);
    const double m = it == q.counts.end() ? 0 : it->second;
    if (common && m <= 0) continue;
    const double ps = c / np;
    kp += 1;
    const double qs = common ? m / mq : (m + alpha) / (q.n + alpha * K);
    if (qs > 0) {
      kl += ps * std::log(ps / qs);
      bias += ps * (1 - qs) / (2 * mq * qs);
    }
  }
  bias += (kp - 1) / (2 * np);
  std::ostringstream m;
  if (r.states_unsupported > 0 && alpha == 0 && !common) {
    r.finite = false;
    r.kl = r.kl_bias_corrected = std::numeric_limits<double>::infinity();
    m << "p has mass " << r.p_mass_unsupported << " on " << r.states_unsupported
      << " state(s) where q has none: KL = +inf (H^cs = -inf); give a pseudo-count to smooth q";
    r.note = m.str();
    return r;
  }
  r.kl = kl;
  r.kl_bias_corrected = kl - bias;
  if (common) {
    double f1 = 0;
    for (const auto& kv : q.counts) f1 += kv.second == 1;
    r.q_missing_mass = (f1 + 1) / (q.n + 1);
    if (n_out > 0) {
      // upper tail P(Poisson(lambda) >= n_out) by summing the lower terms in logs
      const double lambda = p.n * r.q_missing_mass;
      double lower = 0;
      for (double k = 0; k < n_out; ++k) lower += std::exp(k * std::log(lambda) - lambda - std::lgamma(k + 1));
      r.excess_unsupported = 1 - lower < 1e-3;
      m << "KL on the common support; p mass outside it " << r.p_mass_unsupported << " on "
        << r.states_unsupported << " state(s) unseen in q (Good-Turing missing mass of q " << r.q_missing_mass << ")";
      if (r.excess_unsupported) m << ": more than sampling q explains (Poisson tail < 0.001), the divergence outside the common support is not in KL";
      r.note = m.str();
    }
  } else if (r.states_unsupported > 0) {
    m << "p has mass " << r.p_mass_unsupported << " on " << r.states_unsupported
      << " state(s) unseen in q; q smoothed with pseudo-count " << alpha << " over K = " << K << " states";
    r.note = m.str();
  }
  return r;
}

}  // namespace gran::entropy

// estimate_all: the steps every family shares (family.hpp); the families' own work is in families/.
#include "entropy/estimate.hpp"

#include "entropy/bootstrap.hpp"
#include "entropy/family.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

namespace gran::entropy {
namespace {

// FNV-1a of the family name: each record's CI seed, so a record is reproducible on its own
std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) { h ^= c; h *= 1099511628211ULL; }
  return h;
}

// "specimen subsampling 4 of 8, normal (t), 7 df", "bootstrap, normal (t), 19 df", "subsampling b=N/2"
std::string ci_description(const Interval& ci) {
  std::ostringstream m;
  const bool boot = ci.method == Resampling::bootstrap;
  if (ci.clusters > 0) m << "specimen " << (boot ? "bootstrap " : "subsampling ") << (boot ? ci.clusters : ci.clusters / 2) << " of " << ci.clusters;
  else m << (boot ? (ci.kind == CiKind::normal ? "bootstrap" : "basic bootstrap") : "subsampling b=N/2");
  if (ci.kind == CiKind::normal) m << ", normal (t), " << ci.df << " df";
  return m.str();
}

}  // namespace

std::vector<EstimateRecord> estimate_all(const Samples& X, const Samples* Y, const Box& box,
                                         const EstimateSpec& spec, const Clusters* clusters, EstimateCache* cache) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError("estimate: box and sample dimensions differ");
  if (Y && Y->cols() != X.cols()) throw EntropyError("estimate: p and q^cs have different dimensions");
  const bool integer = integer_valued(X);
  const int d = int(X.cols());
  const std::size_t outside = count_outside(X, box);
  check_estimator_names(spec.estimators);
  std::vector<EstimateRecord> out;
  for (const std::string& name : spec.estimators) {
    const Family& family = *find_family(name);
    EstimateRecord r;
    r.estimator = name;
    r.n = std::size_t(X.rows());
    r.m = Y ? std::size_t(Y->rows()) : 0;
    r.dim = std::size_t(d);
    r.outside_omega = outside;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      FamilyRun f;
      f.omega_ok = box.finite();
      f.omega_flag = f.omega_ok ? "" : "Omega not finite: give a box";
      if (family.data == Family::Data::discrete) {
        if (!integer) throw EntropyError(name + " (discrete) estimator needs integer data; use a continuous family");
      } else {
        if (integer) throw EntropyError("integer-valued data: continuous estimator refused (use plugin, or dequantise)");
        if (f.omega_ok) f.log_omega = box.log_volume();
      }
      if (d > family.max_dim) throw EntropyError(family.dim_error);
      family.estimate(FamilyInput{X, Y, box, spec, clusters, cache}, r, f);
      // rows outside a bounded or periodic support: the estimate assumed that support (wrapped
      // or reflected values), so H itself is flagged (the value is kept)
      if (r.H.ok && outside > 0) {
        Box constrained = box;
        for (auto& a : constrained.axes)
          if (a.kind == Axis::Kind::open) { a.lo = -std::numeric_limits<double>::infinity(); a.hi = -a.lo; }
        const std::size_t n_out = count_outside(X, constrained);
        if (n_out > 0)
          r.H.flag = std::to_string(n_out) + " rows outside the bounded/periodic support of Omega (H assumes that support)";
      }
      // H^u = H - ln |Omega|; +inf KL if p has rows outside Omega
      if (r.H.ok) {
        if (!f.omega_ok) { r.Hu.flag = f.omega_flag; }
        else if (outside > 0) {
          r.Hu.v = -std::numeric_limits<double>::infinity();
          r.Hu.flag = std::to_string(outside) + " rows outside Omega: KL(p||q^u) = +inf";
        } else r.Hu = finite_value(r.H.v - f.log_omega);
      }
      const bool costly = d > family.ci_max_dim;
      if (costly && spec.bootstrap > 0) r.note += "; " + family.ci_skip_note;
      if (spec.bootstrap > 0 && !costly) try {
        const std::uint64_t seed = spec.seed ^ name_hash(name);
        const Samples& CX = f.ci_labelled ? f.ci_x : X;
        const Samples* CY = f.ci_labelled && Y ? &f.ci_y : Y;
        const Clusters* by = clusters && clusters->resample ? clusters : nullptr;
        const Interval ci = confidence_interval(CX, f.h, r.H.v, spec.bootstrap, seed, f.resampling, spec.level, spec.ci_kind, by);
        r.ci_lo = ci.lo; r.ci_hi = ci.hi; r.has_ci = true;
        r.ci_method = ci_description(ci);
        if (ci.fallback)
          r.ci_flag = "rows resampled: " + std::to_string(clusters->count) + " specimens < " +
                      std::to_string(kMinClusters) + " (too few for a specimen bootstrap); rows of a snapshot are "
                      "dependent, so the intervals are too narrow";
        if (Y && f.kl && r.Hcs.ok) {
          auto neg = [&f](const Samples& P, const Samples& Q) { return -f.kl(P, Q); };
          const Interval c2 = confidence_interval(CX, *CY, neg, r.Hcs.v, spec.bootstrap, seed + 1, f.resampling, spec.level, spec.ci_kind, by);
          r.cs_ci_lo = c2.lo; r.cs_ci_hi = c2.hi; r.has_cs_ci = true;
        }
      } catch (const EntropyError& e) {
        // asked for and not computed (e.g. N = 5: every replicate fails): flag the values
        r.note += std::string(r.note.empty() ? "" : "; ") + "CI not computed: " + e.what();
        const std::string why = std::string("no CI (") + e.what() + ", N = " + std::to_string(X.rows()) + ")";
        if (r.H.ok && !r.has_ci) r.H.flag += (r.H.flag.empty() ? "" : "; ") + why;
        if (Y && r.Hcs.ok && !r.has_cs_ci) r.Hcs.flag += (r.Hcs.flag.empty() ? "" : "; ") + why;
      }
    } catch (const EntropyError& e) {
      r.error = e.what();
      r.H = Value{};
      r.H.flag = r.error;
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(r);
  }
  return out;
}

}  // namespace gran::entropy

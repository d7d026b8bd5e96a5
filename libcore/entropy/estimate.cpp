#include "entropy/estimate.hpp"

#include "entropy/binning.hpp"
#include "entropy/bootstrap.hpp"
#include "entropy/discrete.hpp"
#include "entropy/kde.hpp"
#include "entropy/knn.hpp"
#include "entropy/spacing.hpp"
#include "entropy/voronoi.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <sstream>

namespace gran::entropy {
namespace {

// FNV-1a over n bytes, continuing from h
std::uint64_t fnv1a(const void* p, std::size_t n, std::uint64_t h = 1469598103934665603ULL) {
  const auto* c = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) { h ^= c[i]; h *= 1099511628211ULL; }
  return h;
}

std::uint64_t name_hash(const std::string& s) { return fnv1a(s.data(), s.size()); }

// The Voronoi q^cs references of this process, keyed by the sample's bytes and the box (study
// mode asks for the same q^cs once per snapshot). A few entries: one per quantity in flight.
std::shared_ptr<const VoronoiReference> cached_voronoi_reference(const Samples& Y, const Box& box) {
  std::uint64_t h = fnv1a(nullptr, 0);  // over the shape, the doubles and the box
  auto mix = [&h](const void* p, std::size_t n) { h = fnv1a(p, n, h); };
  const Eigen::Index rows = Y.rows(), cols = Y.cols();
  mix(&rows, sizeof rows);
  mix(&cols, sizeof cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) { const double v = Y(i, j); mix(&v, sizeof v); }
  for (const Axis& a : box.axes) { mix(&a.lo, sizeof a.lo); mix(&a.hi, sizeof a.hi); mix(&a.kind, sizeof a.kind); }
  static std::vector<std::pair<std::uint64_t, std::shared_ptr<const VoronoiReference>>> cache;
  for (const auto& e : cache)
    if (e.first == h) return e.second;
  auto ref = voronoi_reference(Y, box);
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.emplace_back(h, ref);
  return ref;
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

Value ok(double v) {
  Value x;
  x.v = v;
  x.ok = std::isfinite(v);
  if (!x.ok) x.flag = "non-finite value";
  return x;
}

// Specimen labels as a last column, so that a CI's resampling (rows or specimens) carries them
Samples labelled(const Samples& S, const std::vector<std::uint32_t>& g) {
  Samples L(S.rows(), S.cols() + 1);
  L.leftCols(S.cols()) = S;
  for (Eigen::Index i = 0; i < S.rows(); ++i) L(i, S.cols()) = double(g[std::size_t(i)]);
  return L;
}
Samples split(const Samples& L, std::vector<std::uint32_t>& g) {
  g.resize(std::size_t(L.rows()));
  for (Eigen::Index i = 0; i < L.rows(); ++i) g[std::size_t(i)] = std::uint32_t(L(i, L.cols() - 1));
  return Samples(L.leftCols(L.cols() - 1));
}
bool several(const std::vector<std::uint32_t>& g) {
  return std::any_of(g.begin(), g.end(), [&](std::uint32_t v) { return v != g[0]; });
}
Samples without(const Samples& S, const std::vector<std::uint32_t>& lab, std::uint32_t g) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < S.rows(); ++i)
    if (lab[std::size_t(i)] != g) keep.push_back(i);
  Samples R(Eigen::Index(keep.size()), S.cols());
  for (std::size_t r = 0; r < keep.size(); ++r) R.row(Eigen::Index(r)) = S.row(keep[r]);
  return R;
}

// Delete-a-specimen jackknife of a plug-in KL (Quenouille 1956; Efron & Stein 1981): with G
// independent specimens the plug-in's bias is a/G whatever the dependence of the rows inside a
// specimen, so KL_J = G KL - (G - 1) mean_g KL_{-g} (specimen g left out of p and q) removes it.
// The first-order formula (K-1)/(2N) + sum p(1-q)/(2Mq) assumes independent rows: on the study's
// contact journal (rows of one face share its valence) it left H^cs ~ -0.03 in the null test.
double jackknife_kl(const Samples& P, const Samples& Q, const std::vector<std::uint32_t>& gp,
                    const std::vector<std::uint32_t>& gq, const std::function<double(const Samples&, const Samples&)>& kl) {
  std::vector<std::uint32_t> labels(gp);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  const double G = double(labels.size()), full = kl(P, Q);
  double loo = 0;
  for (std::uint32_t g : labels) loo += kl(without(P, gp, g), without(Q, gq, g));
  return G * full - (G - 1) * loo / G;
}

struct Family {
  Estimator1 h;
  Estimator2 kl;  // may be empty
  Resampling resampling;
};

}  // namespace

void check_estimator_names(const std::vector<std::string>& names) {
  const auto& f = estimator_families();
  for (const std::string& n : names)
    if (std::find(f.begin(), f.end(), n) == f.end()) {
      std::string valid;
      for (const auto& v : f) valid += (valid.empty() ? "" : ", ") + v;
      throw EntropyError("unknown estimator '" + n + "' (valid: " + valid + ")");
    }
}

std::vector<EstimateRecord> estimate_all(const Samples& X, const Samples* Y, const Box& box,
                                         const EstimateSpec& spec, const Clusters* clusters) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError("estimate: box and sample dimensions differ");
  if (Y && Y->cols() != X.cols()) throw EntropyError("estimate: p and q^cs have different dimensions");
  const bool integer = integer_valued(X);
  const int d = int(X.cols());
  const std::size_t outside = count_outside(X, box);
  check_estimator_names(spec.estimators);
  std::vector<EstimateRecord> out;
  for (const std::string& name : spec.estimators) {
    EstimateRecord r;
    r.estimator = name;
    r.n = std::size_t(X.rows());
    r.m = Y ? std::size_t(Y->rows()) : 0;
    r.dim = std::size_t(d);
    r.outside_omega = outside;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      Family f;
      Samples ci_x, ci_y;        // the samples the CI resamples when they differ from X, Y (kNN labels)
      bool ci_labelled = false;
      double log_omega = 0;
      bool omega_ok = box.finite();
      std::string omega_flag = omega_ok ? "" : "Omega not finite: give a box";
      if (name == "plugin") {
        if (!integer) throw EntropyError("plugin (discrete) estimator needs integer data; use a continuous family");
        const Histogram hx = count_states(X);
        const auto de = discrete_entropy(hx);
        std::ostringstream note;
        note << "plugin " << de.plugin << ", miller-madow " << de.miller_madow << ", chao-shen " << de.chao_shen
             << ", K " << de.k_observed << ", coverage " << de.coverage;
        // NSB alongside (reported H stays Chao-Shen): alphabet = |Omega| if every state is in the
        // integer box, else the product of the observed ranges (discrete.hpp, nsb_alphabet)
        try {
          const Alphabet al = nsb_alphabet(hx, omega_ok ? &box : nullptr);
          const NsbResult nb = nsb_entropy(hx, al.K);
          note << "; nsb " << nb.value << " (posterior sd " << nb.sd << ", alphabet " << al.K << " from " << al.source << ")";
        } catch (const EntropyError& e) {
          note << "; nsb not computed: " << e.what();
        }
        r.note = note.str();
        r.variant = "chao-shen";
        if (omega_ok) {
          try { log_omega = log_lattice_size(box); } catch (const EntropyError& e) { omega_ok = false; omega_flag = e.what(); }
        }
        f.h = [](const Samples& S) { return discrete_entropy(count_states(S)).chao_shen; };
        const double pc = spec.pseudo_count;
        // unseen states (pseudo-count 0): KL on the common support, the mass outside reported
        // (discrete.hpp, UnseenStates; ESTIMATORS.md "Discrete H^cs with unseen states")
        const UnseenStates unseen = UnseenStates::common_support;
        f.kl = [pc, unseen](const Samples& P, const Samples& Q) {
          const KLResult k = discrete_kl(count_states(P), count_states(Q), pc, nullptr, unseen);
          return k.finite ? k.kl_bias_corrected : std::numeric_limits<double>::infinity();
        };
        f.resampling = Resampling::bootstrap;
        r.H = ok(de.chao_shen);
        if (Y) {
          const KLResult k = discrete_kl(count_states(X), count_states(*Y), spec.pseudo_count, nullptr, unseen);
          if (k.finite) r.Hcs = ok(-k.kl_bias_corrected);
          else { r.Hcs.v = -std::numeric_limits<double>::infinity(); r.Hcs.flag = k.note; }
          if (!k.note.empty() && k.finite) r.note += "; " + k.note;
          if (spec.pseudo_count == 0) r.cs_unsupported_mass = k.p_mass_unsupported;
          if (k.excess_unsupported) r.Hcs.flag = k.note;
          const bool jack = spec.kl_specimen_jackknife && clusters && clusters->x.size() == std::size_t(X.rows()) &&
                            clusters->y.size() == std::size_t(Y->rows()) && several(clusters->x);
          if (jack && k.finite) {
            // bias by the delete-a-specimen jackknife (rows of a specimen are dependent)
            auto plain = [pc, unseen](const Samples& P, const Samples& Q) {
              const KLResult a = discrete_kl(count_states(P), count_states(Q), pc, nullptr, unseen);
              return a.finite ? a.kl : std::numeric_limits<double>::infinity();
            };
            const double kj = jackknife_kl(X, *Y, clusters->x, clusters->y, plain);
            std::ostringstream nj;
            nj << "; H^cs bias by the delete-a-specimen jackknife (first-order formula: " << -k.kl_bias_corrected << ")";
            r.note += nj.str();
            r.variant += ", H^cs specimen jackknife";
            // the Good-Turing/Poisson check assumes independent rows: rare states of a specimen
            // come in clumps (a face's valence in each of its links), so on the study's null test
            // it fired at 4 of 6 snapshots; with specimens the unseen mass is reported, not flagged
            r.Hcs = ok(-kj);
            if (k.excess_unsupported) r.note += " (Good-Turing check not applied: rows of a specimen are dependent)";
            f.h = [](const Samples& L) { std::vector<std::uint32_t> g; return discrete_entropy(count_states(split(L, g))).chao_shen; };
            f.kl = [plain](const Samples& LP, const Samples& LQ) {
              std::vector<std::uint32_t> gp, gq;
              const Samples P = split(LP, gp), Q = split(LQ, gq);
              return several(gp) ? jackknife_kl(P, Q, gp, gq, plain) : plain(P, Q);
            };
            ci_x = labelled(X, clusters->x);
            ci_y = labelled(*Y, clusters->y);
            ci_labelled = true;
          }
        }
      } else {
        if (integer) throw EntropyError("integer-valued data: continuous estimator refused (use plugin, or dequantise)");
        if (omega_ok) log_omega = box.log_volume();
        if (name == "binning") {
          BinningOptions o;
          o.pseudo_count = spec.pseudo_count;
          const auto b = binned_entropy(X, box, o);
          std::ostringstream note;
          note << b.rule << "; widths";
          for (double w : b.width) note << " " << w;
          note << "; plug-in " << b.plugin << ", occupied " << b.occupied;
          r.note = note.str();
          r.variant = "miller-madow";
          r.H = ok(b.value);
          BinningOptions rep = o;
          rep.refuse_degenerate = false;  // resamples of a checked sample: duplicates are not atoms
          f.h = [box, rep](const Samples& S) { return binned_entropy(S, box, rep).value; };
          f.kl = [box, rep](const Samples& P, const Samples& Q) {
            const KLResult k = binned_kl(P, Q, box, rep);
            return k.finite ? k.kl_bias_corrected : std::numeric_limits<double>::infinity();
          };
          f.resampling = Resampling::bootstrap;
          if (Y) {
            // bins q left empty stay +inf (flagged): on the study's null test the common-support
            // KL of the sparse 2-D/3-D/4-D histograms was -0.15 to -0.6 (ESTIMATORS.md)
            const KLResult k = binned_kl(X, *Y, box, o);
            if (k.finite) r.Hcs = ok(-k.kl_bias_corrected);
            else { r.Hcs.v = -std::numeric_limits<double>::infinity(); r.Hcs.flag = k.note; }
          }
        } else if (name == "kde") {
          KdeOptions base;
          if (spec.kde_hpi) base.selector = KdeOptions::Selector::hpi;
          const auto k = kde_entropy(X, box, base);
          std::ostringstream note;
          note << k.selector << "; h(whitened) " << k.h << (k.binned ? "; binned" : "; exact")
               << "; isolated " << k.isolated_points;
          if (k.binned && k.fallback_points) note << "; exact sums at " << k.fallback_points << " sparse points";
          r.note = note.str();
          r.variant = "leave-one-out";
          r.H = ok(k.value);
          f.resampling = Resampling::subsampling;
          if (spec.bootstrap > 0)
            r.note += spec.kde_ci_reselect ? "; CI: bandwidth re-selected per replicate"
                                           : "; CI: full-sample bandwidths x (b/N)^(-1/(d+4))";
          KdeResult kl;
          if (Y) {
            KdeOptions o = base;
            o.H = k.H;  // p's plug-in bandwidth, selected above
            kl = kde_kl(X, *Y, box, o);
            r.Hcs = ok(-kl.value);
            std::ostringstream nq;
            nq << "; q^cs: " << kl.selector_q << "; h(whitened) " << kl.hq;
            r.note += nq.str();
          }
          if (spec.kde_ci_reselect) {
            f.h = [box, base](const Samples& S) { return kde_entropy(S, box, base).value; };
            f.kl = [box, base](const Samples& P, const Samples& Q) { return kde_kl(P, Q, box, base).value; };
          } else {
            // CI replicates keep the full-sample bandwidths (whitened units), rescaled to the
            // subsample size by the AMISE rate h ~ n^(-1/(d+4)) (ESTIMATORS.md, "Confidence intervals")
            const double n0 = double(X.rows()), m0 = Y ? double(Y->rows()) : 1, e = -2.0 / (d + 4);
            const Eigen::MatrixXd Hp = k.H, Hq = kl.Hq;
            f.h = [box, Hp, n0, e](const Samples& S) {
              KdeOptions o;
              o.H = Hp * std::pow(double(S.rows()) / n0, e);
              return kde_entropy(S, box, o).value;
            };
            f.kl = [box, Hp, Hq, n0, m0, e](const Samples& P, const Samples& Q) {
              KdeOptions o;
              o.H = Hp * std::pow(double(P.rows()) / n0, e);
              o.Hq = Hq * std::pow(double(Q.rows()) / m0, e);
              return kde_kl(P, Q, box, o).value;
            };
          }
        } else if (name == "spacing") {
          if (d != 1) throw EntropyError("m-spacing estimator is 1-D only (use voronoi or knn for joints)");
          const auto s = m_spacing_entropy(X, box.axes[0]);
          r.variant = "m=" + std::to_string(s.m);
          r.H = ok(s.value);
          const Axis a = box.axes[0];
          f.h = [a](const Samples& S) { return m_spacing_entropy(S, a).value; };
          f.kl = [box](const Samples& P, const Samples& Q) { return voronoi_kl(P, Q, box).value; };
          f.resampling = Resampling::subsampling;
          if (Y) { r.Hcs = ok(-voronoi_kl(X, *Y, box).value); r.note = "H^cs by 1-D Voronoi cells (KL)"; }
        } else if (name == "voronoi") {
          if (d > 4) throw EntropyError("Voronoi estimator: constants known for d <= 4");
          if (d >= 3 && X.rows() > Eigen::Index(spec.voronoi_max_n_dd))
            throw EntropyError("Voronoi in " + std::to_string(d) + "-D skipped: N > " + std::to_string(spec.voronoi_max_n_dd) + " (cost)");
          const auto v = voronoi_entropy(X, box);
          r.H = ok(v.value);
          std::ostringstream note;
          note << v.map << " on open axes; box";
          for (const auto& a : v.box.axes) note << " [" << a.lo << "," << a.hi << "]";
          r.note = note.str();
          f.h = [box](const Samples& S) { return voronoi_entropy(S, box).value; };
          f.kl = [box](const Samples& P, const Samples& Q) { return voronoi_kl(P, Q, box).value; };
          f.resampling = Resampling::subsampling;
          if (Y && spec.voronoi_reuse_reference) {
            const VoronoiResult kl = voronoi_kl(X, *Y, *cached_voronoi_reference(*Y, box));
            r.Hcs = ok(-kl.value);
            r.note += "; H^cs: " + kl.map;
          } else if (Y) r.Hcs = ok(-voronoi_kl(X, *Y, box).value);
        } else if (name == "knn") {
          KnnOptions o;
          o.k = spec.knn_k;
          r.variant = "k=" + std::to_string(o.k);
          f.resampling = Resampling::subsampling;
          const bool loso = spec.knn_leave_specimen_out && clusters && clusters->x.size() == std::size_t(X.rows()) &&
                            std::any_of(clusters->x.begin(), clusters->x.end(), [&](std::uint32_t g) { return g != clusters->x[0]; }) &&
                            (!Y || clusters->y.size() == std::size_t(Y->rows()));
          if (!loso) {
            r.H = ok(knn_entropy(X, box, o).value);
            f.h = [box, o](const Samples& S) { return knn_entropy(S, box, o).value; };
            f.kl = [box, o](const Samples& P, const Samples& Q) { return wkv_kl(P, Q, box, o).value; };
            if (Y) {
              const auto k = wkv_kl(X, *Y, box, o);
              r.Hcs = ok(-k.value);
              if (k.coincident) r.note = std::to_string(k.coincident) + " p points found in q^cs (same observations)";
            }
          } else {
            // neighbours from the other specimens only (knn.hpp).  The replicates get the labels
            // as a last column, so the resampling (rows or specimens) carries them along
            r.variant += ", leave-specimen-out";
            r.H = ok(knn_entropy(X, box, o, clusters->x).value);
            if (Y) r.Hcs = ok(-wkv_kl(X, *Y, box, o, clusters->x, clusters->y).value);
            f.h = [box, o](const Samples& L) {
              std::vector<std::uint32_t> g;
              const Samples S = split(L, g);
              return several(g) ? knn_entropy(S, box, o, g).value : knn_entropy(S, box, o).value;
            };
            f.kl = [box, o](const Samples& LP, const Samples& LQ) {
              std::vector<std::uint32_t> gp, gq;
              const Samples P = split(LP, gp), Q = split(LQ, gq);
              return several(gp) ? wkv_kl(P, Q, box, o, gp, gq).value : wkv_kl(P, Q, box, o).value;
            };
            ci_x = labelled(X, clusters->x);
            if (Y) ci_y = labelled(*Y, clusters->y);
            ci_labelled = true;
          }
        } else {
          throw EntropyError("unknown estimator '" + name + "' (plugin, binning, kde, spacing, voronoi, knn)");
        }
      }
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
        if (!omega_ok) { r.Hu.flag = omega_flag; }
        else if (outside > 0) {
          r.Hu.v = -std::numeric_limits<double>::infinity();
          r.Hu.flag = std::to_string(outside) + " rows outside Omega: KL(p||q^u) = +inf";
        } else r.Hu = ok(r.H.v - log_omega);
      }
      const bool costly = name == "voronoi" && d >= 3;  // dD Delaunay of 2dN points per replicate
      if (costly && spec.bootstrap > 0) r.note += "; CI skipped (dD Voronoi cost; use kNN/KDE CIs)";
      if (spec.bootstrap > 0 && !costly) try {
        const std::uint64_t seed = spec.seed ^ name_hash(name);
        const Samples& CX = ci_labelled ? ci_x : X;
        const Samples* CY = ci_labelled && Y ? &ci_y : Y;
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

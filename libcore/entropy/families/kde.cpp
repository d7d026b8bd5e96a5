// kde: Gaussian-kernel leave-one-out entropy and KL with plug-in bandwidths (kde.hpp).
#include "entropy/family.hpp"
#include "entropy/kde.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace gran::entropy {
namespace {

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Samples& X = in.X;
  const Samples* Y = in.Y;
  const Box& box = in.box;
  const EstimateSpec& spec = in.spec;
  const int d = int(X.cols());
  KdeOptions base;
  if (spec.kde_hpi) base.selector = KdeOptions::Selector::hpi;
  if (spec.kde_exact) base.eval = KdeOptions::Eval::exact;
  // p's leave-one-out sums, shared by the entropy and the KL of this record and of its CI
  // replicates (kde.hpp, KdeLooTerm): the estimate, then the B entropy replicates
  const auto loo = std::make_shared<KdeLooCache>(std::size_t(std::max(spec.bootstrap, 0)) + 1);
  base.loo_cache = loo.get();
  const auto k = kde_entropy(X, box, base);
  std::ostringstream note;
  note << k.selector << "; h(whitened) " << k.h;
  if (!k.binned) note << "; exact";
  else if (k.tail_points == 0) note << "; binned";
  else note << "; binned core, " << k.grid_cells << " cells (tails " << std::setprecision(2)
            << 100.0 * double(k.tail_points) / double(k.n) << std::setprecision(6) << " %, exact)";
  note << "; isolated " << k.isolated_points;
  if (k.binned && k.fallback_points) note << "; exact sums at " << k.fallback_points << " sparse points";
  r.note = note.str();
  r.variant = "leave-one-out";
  r.H = finite_value(k.value);
  f.resampling = Resampling::subsampling;
  if (spec.bootstrap > 0)
    r.note += spec.kde_ci_reselect ? "; CI: bandwidth re-selected per replicate"
                                   : "; CI: full-sample bandwidths x (b/N)^(-1/(d+4))";
  KdeResult kl;
  if (Y) {
    KdeOptions o = base;
    o.H = k.H;  // p's plug-in bandwidth, selected above
    kl = kde_kl(X, *Y, box, o, in.cache ? &in.cache->kde : nullptr);
    r.Hcs = finite_value(-kl.value);
    std::ostringstream nq;
    nq << "; q^cs: " << kl.selector_q << "; h(whitened) " << kl.hq;
    r.note += nq.str();
  }
  // the CI replicates are subsamples (drawn without replacement) of X and q^cs, which the estimates
  // above checked for ties: they have none, so their tie check is skipped
  KdeOptions rep = base;
  rep.rows_distinct = true;
  if (spec.kde_ci_reselect) {
    f.h = [box, rep, loo](const Samples& S) { return kde_entropy(S, box, rep).value; };
    f.kl = [box, rep, loo](const Samples& P, const Samples& Q) { return kde_kl(P, Q, box, rep).value; };
  } else {
    // CI replicates keep the full-sample bandwidths (whitened units), rescaled to the
    // subsample size by the AMISE rate h ~ n^(-1/(d+4)) (ESTIMATORS.md, "Confidence intervals")
    const double n0 = double(X.rows()), m0 = Y ? double(Y->rows()) : 1, e = -2.0 / (d + 4);
    const Eigen::MatrixXd Hp = k.H, Hq = kl.Hq;
    const KdeOptions::Eval eval = base.eval;
    f.h = [box, Hp, n0, e, loo, eval](const Samples& S) {
      KdeOptions o;
      o.eval = eval;
      o.rows_distinct = true;
      o.loo_cache = loo.get();
      o.H = Hp * std::pow(double(S.rows()) / n0, e);
      return kde_entropy(S, box, o).value;
    };
    f.kl = [box, Hp, Hq, n0, m0, e, loo, eval](const Samples& P, const Samples& Q) {
      KdeOptions o;
      o.eval = eval;
      o.rows_distinct = true;
      o.loo_cache = loo.get();
      o.H = Hp * std::pow(double(P.rows()) / n0, e);
      o.Hq = Hq * std::pow(double(Q.rows()) / m0, e);
      return kde_kl(P, Q, box, o).value;
    };
  }
}

}  // namespace

Family kde_family() {
  Family f;
  f.name = "kde";
  f.estimate = estimate;
  return f;
}

}  // namespace gran::entropy

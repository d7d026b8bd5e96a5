// knn: Kozachenko-Leonenko entropy and the Wang-Kulkarni-Verdu KL (knn.hpp); with specimen labels
// the neighbours come from the other specimens only.
#include "entropy/family.hpp"
#include "entropy/knn.hpp"

#include <algorithm>

namespace gran::entropy {
namespace {

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Samples& X = in.X;
  const Samples* Y = in.Y;
  const Box& box = in.box;
  const Clusters* clusters = in.clusters;
  KnnOptions o;
  o.k = in.spec.knn_k;
  r.variant = "k=" + std::to_string(o.k);
  f.resampling = Resampling::subsampling;
  const bool loso = in.spec.knn_leave_specimen_out && clusters && clusters->x.size() == std::size_t(X.rows()) &&
                    several(clusters->x) && (!Y || clusters->y.size() == std::size_t(Y->rows()));
  // the CI replicates are subsamples (rows or specimens drawn without replacement) of X, which the
  // estimate below checks for ties: they have none, so their tie check is skipped
  // p's rho_k, shared by the entropy and the KL of this record and of its CI replicates (knn.hpp,
  // KnnRhoCache): the estimate, then the B entropy replicates
  const auto rho = std::make_shared<KnnRhoCache>(std::size_t(std::max(in.spec.bootstrap, 0)) + 1);
  o.rho_cache = rho.get();
  KnnOptions rep = o;
  rep.rows_distinct = true;
  if (!loso) {
    r.H = finite_value(knn_entropy(X, box, o).value);
    f.h = [box, rep, rho](const Samples& S) { return knn_entropy(S, box, rep).value; };
    f.kl = [box, rep, rho](const Samples& P, const Samples& Q) { return wkv_kl(P, Q, box, rep).value; };
    if (Y) {
      const auto k = wkv_kl(X, *Y, box, o);
      r.Hcs = finite_value(-k.value);
      if (k.coincident) r.note = std::to_string(k.coincident) + " p points found in q^cs (same observations)";
    }
    return;
  }
  // neighbours from the other specimens only (knn.hpp).  The replicates get the labels
  // as a last column, so the resampling (rows or specimens) carries them along
  r.variant += ", leave-specimen-out";
  r.H = finite_value(knn_entropy(X, box, o, clusters->x).value);
  if (Y) r.Hcs = finite_value(-wkv_kl(X, *Y, box, o, clusters->x, clusters->y).value);
  f.h = [box, rep, rho](const Samples& L) {
    std::vector<std::uint32_t> g;
    const Samples S = split_labels(L, g);
    return several(g) ? knn_entropy(S, box, rep, g).value : knn_entropy(S, box, rep).value;
  };
  f.kl = [box, rep, rho](const Samples& LP, const Samples& LQ) {
    std::vector<std::uint32_t> gp, gq;
    const Samples P = split_labels(LP, gp), Q = split_labels(LQ, gq);
    return several(gp) ? wkv_kl(P, Q, box, rep, gp, gq).value : wkv_kl(P, Q, box, rep).value;
  };
  f.ci_x = labelled(X, clusters->x);
  if (Y) f.ci_y = labelled(*Y, clusters->y);
  f.ci_labelled = true;
}

}  // namespace

Family knn_family() {
  Family f;
  f.name = "knn";
  f.estimate = estimate;
  return f;
}

}  // namespace gran::entropy

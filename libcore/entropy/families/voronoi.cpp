// voronoi: cell-volume entropy and KL with the exact box clipping (voronoi.hpp); in d >= 3 no CI
// (a dD Delaunay of 2dN points per replicate), and above voronoi_max_n_dd rows of p or q^cs the
// mean over disjoint random subsamples of at most that many rows (a memory bound: the cost of a
// dD triangulation grows about linearly in N, so the parts cost what the whole does; measured in
// ESTIMATORS.md "Voronoi at full scale").
#include "entropy/family.hpp"
#include "entropy/voronoi.hpp"
#include "numeric/resample.hpp"

#include <algorithm>
#include <sstream>

namespace gran::entropy {
namespace {

// q^cs's cells under its own map: from the caller's cache when it has them (the same q^cs at
// every snapshot of a phase), else prepared here (and kept there)
std::shared_ptr<const VoronoiReference> reference(const Samples& Y, const Box& box, EstimateCache* cache) {
  if (!cache) return voronoi_reference(Y, box);
  if (auto hit = cache->voronoi.get(Y, box, {})) return hit;
  auto ref = voronoi_reference(Y, box);
  cache->voronoi.put(Y, box, {}, ref);
  return ref;
}

// KL(p || q^cs) of one sample (or one part), by p's map or, with voronoi_reuse_reference, by
// q^cs's prepared one (*map then names it)
double kl_of(const Samples& X, const Samples& Y, const Box& box, const FamilyInput& in, std::string* map) {
  if (!in.spec.voronoi_reuse_reference) return voronoi_kl(X, Y, box).value;
  const VoronoiResult kl = voronoi_kl(X, Y, *reference(Y, box, in.cache));
  *map = kl.map;
  return kl.value;
}

// "map on open axes; box [lo,hi] ..." of an entropy result
void describe(std::ostringstream& note, const VoronoiResult& v, const char* which) {
  note << v.map << " on open axes" << which << "; box";
  for (const auto& a : v.box.axes) note << " [" << a.lo << "," << a.hi << "]";
}

// "3750-3751" or "3750"
std::string size_range(const std::vector<std::vector<std::size_t>>& parts) {
  std::size_t lo = parts[0].size(), hi = lo;
  for (const auto& p : parts) { lo = std::min(lo, p.size()); hi = std::max(hi, p.size()); }
  return hi == lo ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi);
}

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Samples& X = in.X;
  const Samples* Y = in.Y;
  const Box& box = in.box;
  const int d = int(X.cols());
  const std::size_t cap = in.spec.voronoi_max_n_dd;
  const std::size_t largest = std::max(std::size_t(X.rows()), Y ? std::size_t(Y->rows()) : 0);
  std::ostringstream note;
  std::string kl_map;
  if (d >= 3 && largest > cap) {
    // Above the cap: k disjoint random parts of p, and of q^cs the same k (so each part keeps
    // M/N), the estimate the mean of the k parts' H and of their KL(p_j || q_j). Parts seeded from
    // the record's seed alone (p: stream 0, q^cs: stream 1), computed in order: byte-reproducible.
    // A part has the bias of its own size (ESTIMATORS.md "Voronoi at full scale").
    if (cap < std::size_t(d) + 2) throw EntropyError("Voronoi: cap of " + std::to_string(cap) + " rows in " + std::to_string(d) + "-D is below d + 2");
    const std::size_t k = (largest + cap - 1) / cap;
    if (std::size_t(X.rows()) / k < std::size_t(d) + 2)
      throw EntropyError("Voronoi: p has " + std::to_string(X.rows()) + " rows, too few for " + std::to_string(k) +
                         " parts of q^cs under the cap of " + std::to_string(cap));
    numeric::Rng gp = numeric::replicate_rng(in.spec.seed, 0), gq = numeric::replicate_rng(in.spec.seed, 1);
    const auto pp = numeric::partition(std::size_t(X.rows()), k, gp);
    const auto pq = Y ? numeric::partition(std::size_t(Y->rows()), k, gq) : decltype(pp){};
    double h = 0, kl = 0;
    for (std::size_t j = 0; j < k; ++j) {
      const Samples Xj = take_rows(X, pp[j]);
      const VoronoiResult v = voronoi_entropy(Xj, box);
      h += v.value;
      if (j == 0) describe(note, v, " (first part)");
      if (Y) kl += kl_of(Xj, take_rows(*Y, pq[j]), box, in, &kl_map);
    }
    r.H = finite_value(h / double(k));
    if (Y) r.Hcs = finite_value(-kl / double(k));
    note << "; mean of " << k << " disjoint random subsamples of " << size_range(pp) << " rows";
    if (Y) note << " (q^cs: " << size_range(pq) << ")";
    note << ", N" << (Y ? " or M" : "") << " above the " << d << "-D cap of " << cap << " rows";
    r.note = note.str();
  } else {
    const VoronoiResult v = voronoi_entropy(X, box);
    r.H = finite_value(v.value);
    describe(note, v, "");
    r.note = note.str();
    if (Y) r.Hcs = finite_value(-kl_of(X, *Y, box, in, &kl_map));
  }
  if (!kl_map.empty()) r.note += "; H^cs: " + kl_map;
  // CI replicates: subsamples (without replacement) of X and q^cs, checked for ties above
  f.h = [box](const Samples& S) { return voronoi_entropy(S, box, true).value; };
  f.kl = [box](const Samples& P, const Samples& Q) { return voronoi_kl(P, Q, box, true).value; };
  f.resampling = Resampling::subsampling;
}

}  // namespace

Family voronoi_family() {
  Family f;
  f.name = "voronoi";
  f.max_dim = 4;
  f.dim_error = "Voronoi estimator: constants known for d <= 4";
  f.ci_max_dim = 2;
  f.ci_skip_note = "CI skipped (dD Voronoi cost; use kNN/KDE CIs)";
  f.estimate = estimate;
  return f;
}

}  // namespace gran::entropy

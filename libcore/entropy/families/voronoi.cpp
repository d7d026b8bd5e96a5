// voronoi: cell-volume entropy and KL with the exact box clipping (voronoi.hpp); in d >= 3 no CI
// (a dD Delaunay of 2dN points per replicate) and no estimate above voronoi_max_n_dd rows.
#include "entropy/family.hpp"
#include "entropy/voronoi.hpp"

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

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Samples& X = in.X;
  const Samples* Y = in.Y;
  const Box& box = in.box;
  const int d = int(X.cols());
  if (d >= 3 && X.rows() > Eigen::Index(in.spec.voronoi_max_n_dd))
    throw EntropyError("Voronoi in " + std::to_string(d) + "-D skipped: N > " + std::to_string(in.spec.voronoi_max_n_dd) + " (cost)");
  const auto v = voronoi_entropy(X, box);
  r.H = finite_value(v.value);
  std::ostringstream note;
  note << v.map << " on open axes; box";
  for (const auto& a : v.box.axes) note << " [" << a.lo << "," << a.hi << "]";
  r.note = note.str();
  f.h = [box](const Samples& S) { return voronoi_entropy(S, box).value; };
  f.kl = [box](const Samples& P, const Samples& Q) { return voronoi_kl(P, Q, box).value; };
  f.resampling = Resampling::subsampling;
  if (Y && in.spec.voronoi_reuse_reference) {
    const VoronoiResult kl = voronoi_kl(X, *Y, *reference(*Y, box, in.cache));
    r.Hcs = finite_value(-kl.value);
    r.note += "; H^cs: " + kl.map;
  } else if (Y) r.Hcs = finite_value(-voronoi_kl(X, *Y, box).value);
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

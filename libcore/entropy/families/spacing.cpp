// spacing: the 1-D m-spacing entropy (spacing.hpp); its H^cs by 1-D Voronoi cells.
#include "entropy/family.hpp"
#include "entropy/spacing.hpp"
#include "entropy/voronoi.hpp"

namespace gran::entropy {
namespace {

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Box& box = in.box;
  const auto s = m_spacing_entropy(in.X, box.axes[0]);
  r.variant = "m=" + std::to_string(s.m);
  r.H = finite_value(s.value);
  const Axis a = box.axes[0];
  f.h = [a](const Samples& S) { return m_spacing_entropy(S, a).value; };
  // KL replicates: subsamples (without replacement) of X and q^cs, tie-checked by the H^cs below
  // (the replicates run only when it is computed)
  f.kl = [box](const Samples& P, const Samples& Q) { return voronoi_kl(P, Q, box, true).value; };
  f.resampling = Resampling::subsampling;
  if (in.Y) { r.Hcs = finite_value(-voronoi_kl(in.X, *in.Y, box).value); r.note = "H^cs by 1-D Voronoi cells (KL)"; }
}

}  // namespace

Family spacing_family() {
  Family f;
  f.name = "spacing";
  f.max_dim = 1;
  f.dim_error = "m-spacing estimator is 1-D only (use voronoi or knn for joints)";
  f.estimate = estimate;
  return f;
}

}  // namespace gran::entropy

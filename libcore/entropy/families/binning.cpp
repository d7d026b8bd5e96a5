// binning: histogram entropy with the bin-volume Jacobian and Miller-Madow (binning.hpp).
#include "entropy/binning.hpp"
#include "entropy/family.hpp"

#include <sstream>

namespace gran::entropy {
namespace {

void estimate(const FamilyInput& in, EstimateRecord& r, FamilyRun& f) {
  const Samples& X = in.X;
  const Box& box = in.box;
  BinningOptions o;
  o.pseudo_count = in.spec.pseudo_count;
  const auto b = binned_entropy(X, box, o);
  std::ostringstream note;
  note << b.rule << "; widths";
  for (double w : b.width) note << " " << w;
  note << "; plug-in " << b.plugin << ", occupied " << b.occupied;
  r.note = note.str();
  r.variant = "miller-madow";
  r.H = finite_value(b.value);
  BinningOptions rep = o;
  rep.refuse_degenerate = false;  // resamples of a checked sample: duplicates are not atoms
  f.h = [box, rep](const Samples& S) { return binned_entropy(S, box, rep).value; };
  f.kl = [box, rep](const Samples& P, const Samples& Q) {
    const KLResult k = binned_kl(P, Q, box, rep);
    return k.finite ? k.kl_bias_corrected : std::numeric_limits<double>::infinity();
  };
  f.resampling = Resampling::bootstrap;
  if (in.Y) {
    // bins q left empty stay +inf (flagged): on the study's null test the common-support
    // KL of the sparse 2-D/3-D/4-D histograms was -0.15 to -0.6 (ESTIMATORS.md)
    const KLResult k = binned_kl(X, *in.Y, box, o);
    if (k.finite) r.Hcs = finite_value(-k.kl_bias_corrected);
    else { r.Hcs.v = -std::numeric_limits<double>::infinity(); r.Hcs.flag = k.note; }
  }
}

}  // namespace

Family binning_family() {
  Family f;
  f.name = "binning";
  f.estimate = estimate;
  return f;
}

}  // namespace gran::entropy

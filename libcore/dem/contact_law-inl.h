// The contact law of contact_law.hpp written once, as a template over the lane type: V = double
// (M = bool) for the scalar pass and ContactLaw::update, V = a Highway vector of doubles (M its
// mask) for the SIMD pass of every target. Highway's per-target include pattern: this file is
// included once per target by foreach_target.h (pair_force.cpp), each time inside that target's
// namespace and instruction-set attributes.
//
// Equal bits in every lane type: the same operations in the same order; only selects, compares
// and IEEE-exact arithmetic (no max/min, whose +-0 and NaN conventions differ between the C
// library and the vector units); FMA contraction is off for the DEM room (CMakeLists.txt).
#if defined(GRAN_DEM_CONTACT_LAW_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef GRAN_DEM_CONTACT_LAW_INL_H_
#undef GRAN_DEM_CONTACT_LAW_INL_H_
#else
#define GRAN_DEM_CONTACT_LAW_INL_H_
#endif

#include "dem/lanes.hpp"
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace gran::dem {
namespace HWY_NAMESPACE {

// The law's constants broadcast to the lane type (mkt = -kt, the spring's sign folded in).
template <class V>
struct LawLanes {
  V kn, mkt, mu, cn, dt, zero;
};

template <class V, class M>
struct LawResult {
  V fn, ft, ut;  // normal and tangential force (on j), updated tangential spring
  M sliding;
};

// One incremental update of the contact law (contact_law.hpp: linear normal spring and dashpot,
// repulsion only; incremental tangential spring with Coulomb cap, Cundall & Strack 1979).
// delta: overlap; vn: normal relative velocity (> 0 separating); vt: objective tangential
// relative velocity; ut: the spring's elongation before the step.
template <class V>
HWY_INLINE auto contact_law_update(const LawLanes<V>& c, V delta, V vn, V vt, V ut)
    -> LawResult<V, decltype(delta > vn)> {
  const V fn_trial = c.kn * delta - c.cn * vn;                // spring and dashpot
  const V fn = IfThenElseZero(fn_trial > c.zero, fn_trial);   // repulsion only
  const V u = ut + vt * c.dt;                                 // incremental tangential displacement
  const V trial = c.mkt * u;         // the spring force on j opposes j's tangential displacement
  const V cap = c.mu * fn;
  const auto sliding = Abs(trial) > cap;  // Coulomb: |ft| <= mu fn, the spring reset to the cap
  const V ft = IfThenElse(sliding, CopySign(cap, trial), trial);
  return {fn, ft, IfThenElse(sliding, ft / c.mkt, u), sliding};
}

}  // namespace HWY_NAMESPACE
}  // namespace gran::dem
HWY_AFTER_NAMESPACE();

#endif  // include guard toggled per target

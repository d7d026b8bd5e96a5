// The per-pair force of the DEM engine written once, as a template over the lane type (V = double
// for the scalar pass, a Highway vector for the SIMD pass; see lanes.hpp and contact_law-inl.h):
// branch vector in the deforming cell, overlap, normal, objective relative velocity at the contact
// point, the contact law masked by the touching flag, forces and torques on both disks. Included
// once per Highway target (Highway's per-target include pattern, like contact_law-inl.h).
//
// Geometry (dem/system.hpp): l = H (s_j + k - s_i), n = l / |l|, t = (-n_y, n_x);
// delta = r_i + r_j - |l|; the contact point sits at mid-overlap, a_i = r_i - delta / 2 from i's
// centre and a_j = r_j - delta / 2 from j's (a_i + a_j = |l| makes vt objective);
// dv = u_j - u_i + L l; vn = dv.n; vt = dv.t - (a_i w_i + a_j w_j).
// Force on j: f = fn n + ft t, on i: -f; torques (a_i n) x (-f) = -a_i ft on i, (-a_j n) x f =
// -a_j ft on j. A listed pair out of contact gets zero force and loses its history.
#if defined(GRAN_DEM_PAIR_FORCE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef GRAN_DEM_PAIR_FORCE_INL_H_
#undef GRAN_DEM_PAIR_FORCE_INL_H_
#else
#define GRAN_DEM_PAIR_FORCE_INL_H_
#endif

#include "dem/contact_law-inl.h"
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace gran::dem {
namespace HWY_NAMESPACE {

// The constants of one force pass, broadcast to the lane type: cell matrix H, velocity gradient
// L (row-major), the contact law.
template <class V>
struct PairFrame {
  V h00, h01, h10, h11, L00, L01, L10, L11, half, one;
  LawLanes<V> law;
};

// One pair's (or one vector of pairs') state: j minus i in reduced position and fluctuating
// velocity, the spins and the radii.
template <class V>
struct PairState {
  V dsx, dsy, dux, duy, wi, wj, ri, rj;
};

template <class V, class M>
struct PairForce {
  V lx, ly;          // branch vector (for the stress sum l (x) f)
  V fn, ft, ut;      // contact law outputs, zero out of contact
  V fx, fy;          // force on j (on i: the negative)
  V ti, tj;          // torques on i and j
  M touch, sliding;
};

template <class V>
HWY_INLINE auto evaluate_pair(const PairFrame<V>& c, const PairState<V>& s, V kx, V ky, V ut_old)
    -> PairForce<V, decltype(kx < ky)> {
  const V dx = s.dsx + kx, dy = s.dsy + ky;
  const V lx = c.h00 * dx + c.h01 * dy, ly = c.h10 * dx + c.h11 * dy;
  const V rs = s.ri + s.rj;
  const V d2 = lx * lx + ly * ly;
  const auto touch = d2 < rs * rs;
  const V d = Sqrt(d2);
  const V inv = c.one / d;
  const V nx = lx * inv, ny = ly * inv;
  const V delta = rs - d;
  const V ai = s.ri - c.half * delta, aj = s.rj - c.half * delta;
  const V dvx = s.dux + (c.L00 * lx + c.L01 * ly);
  const V dvy = s.duy + (c.L10 * lx + c.L11 * ly);
  const V vn = dvx * nx + dvy * ny;
  const V vt = (dvy * nx - dvx * ny) - (ai * s.wi + aj * s.wj);
  const auto law = contact_law_update(c.law, delta, vn, vt, IfThenElseZero(touch, ut_old));
  const V fn = IfThenElseZero(touch, law.fn), ft = IfThenElseZero(touch, law.ft);
  const V fx = fn * nx - ft * ny, fy = fn * ny + ft * nx;
  return {lx, ly, fn, ft, IfThenElseZero(touch, law.ut), fx, fy, Neg(ai * ft), Neg(aj * ft),
          touch, And(touch, law.sliding)};
}

}  // namespace HWY_NAMESPACE
}  // namespace gran::dem
HWY_AFTER_NAMESPACE();

#endif  // include guard toggled per target

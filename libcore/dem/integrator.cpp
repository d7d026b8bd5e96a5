// The integrator (integrator.hpp), compiled once per Highway target (foreach_target.h).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "dem/integrator.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include "hwy/highway.h"
#include "dem/lanes.hpp"
#include "dem/transpose-inl.h"
#include "dem/integrator.hpp"
#include "dem/pair_force.hpp"

HWY_BEFORE_NAMESPACE();
namespace gran::dem {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class V>
struct KickLanes {
  V h, c, L00, L01, L10, L11;
};

// The half kick of velocity Verlet, one template for vectors and for double.
template <class V>
HWY_INLINE void half_kick(const KickLanes<V>& k, V fx, V fy, V tq, V inv_m, V inv_I, V& ux, V& uy, V& w) {
  const V ux0 = ux, uy0 = uy;
  ux = ux0 + k.h * (fx * inv_m - k.L00 * ux0 - k.L01 * uy0 - k.c * ux0);
  uy = uy0 + k.h * (fy * inv_m - k.L10 * ux0 - k.L11 * uy0 - k.c * uy0);
  w = w + k.h * (tq * inv_I - k.c * w);
}

template <class V, class Set>
KickLanes<V> kick_lanes(const StepConstants& c, Set set) {
  return {set(c.h), set(c.damping), set(c.L[0]), set(c.L[1]), set(c.L[2]), set(c.L[3])};
}

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

// records of particles k .. k + lanes: (sx, sy, ux, uy, w, w, r, r) each
HWY_INLINE void store_records(D d, double* HWY_RESTRICT R, V sx, V sy, V ux, V uy, V w, V r) {
  (void)d;
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  const __m512d a[8] = {sx.raw, sy.raw, ux.raw, uy.raw, w.raw, w.raw, r.raw, r.raw};
  __m512d rec[8];
  Transpose8x8(a, rec);
  for (std::size_t k = 0; k < 8; ++k) _mm512_store_pd(R + k * kRecordDoubles, rec[k]);
#elif HWY_ARCH_X86 && HWY_TARGET == HWY_AVX2
  // 4 x 4 transposes: (sx, sy, ux, uy) -> first halves, (w, w, r, r) -> second halves
  const __m256d lo[4] = {sx.raw, sy.raw, ux.raw, uy.raw}, hi[4] = {w.raw, w.raw, r.raw, r.raw};
  __m256d first[4], second[4];
  Transpose4x4(lo, first);
  Transpose4x4(hi, second);
  for (std::size_t k = 0; k < 4; ++k) {
    _mm256_store_pd(R + k * kRecordDoubles, first[k]);
    _mm256_store_pd(R + k * kRecordDoubles + 4, second[k]);
  }
#else
  HWY_ALIGN double f[6][hn::MaxLanes(D())];
  hn::Store(sx, d, f[0]);
  hn::Store(sy, d, f[1]);
  hn::Store(ux, d, f[2]);
  hn::Store(uy, d, f[3]);
  hn::Store(w, d, f[4]);
  hn::Store(r, d, f[5]);
  for (std::size_t l = 0; l < hn::MaxLanes(D()); ++l) {
    double* o = R + l * kRecordDoubles;
    o[0] = f[0][l]; o[1] = f[1][l]; o[2] = f[2][l]; o[3] = f[3][l];
    o[4] = f[4][l]; o[5] = f[4][l]; o[6] = f[5][l]; o[7] = f[5][l];
  }
#endif
}

inline void store_record(double* o, double sx, double sy, double ux, double uy, double w, double r) {
  o[0] = sx; o[1] = sy; o[2] = ux; o[3] = uy; o[4] = w; o[5] = w; o[6] = r; o[7] = r;
}

// (the drift of one particle, for vectors and for double)
template <class V>
struct DriftLanes {
  V dt, i00, i01, i10, i11, h00, h01, h10, h11;
};
template <class V>
HWY_INLINE V drift(const DriftLanes<V>& c, V vx, V vy, V w, V& sx, V& sy, V& theta, V sx0, V sy0) {
  sx = sx + c.dt * (c.i00 * vx + c.i01 * vy);
  sy = sy + c.dt * (c.i10 * vx + c.i11 * vy);
  theta = theta + c.dt * w;
  const V dx = sx - sx0, dy = sy - sy0;
  const V ex = c.h00 * dx + c.h01 * dy, ey = c.h10 * dx + c.h11 * dy;
  return ex * ex + ey * ey;  // squared displacement since the last rebuild
}
template <class V, class Set>
DriftLanes<V> drift_lanes(const StepConstants& c, Set set) {
  return {set(c.dt),   set(c.Hinv[0]), set(c.Hinv[1]), set(c.Hinv[2]), set(c.Hinv[3]),
          set(c.H[0]), set(c.H[1]),    set(c.H[2]),    set(c.H[3])};
}

HWY_NOINLINE double KickDrift(const ParticleArrays p, const StepConstants c) {  // (copies: no aliasing with the stores)
  const D d;
  const std::size_t N = hn::Lanes(d);
  auto vset = [](double x) HWY_ATTR { return hn::Set(D(), x); };
  auto dset = [](double x) { return x; };
  const KickLanes<V> kv = kick_lanes<V>(c, vset);
  const DriftLanes<V> dv = drift_lanes<V>(c, vset);
  V vmax = hn::Zero(d);
  std::size_t k = 0;
  for (; k + N <= p.n; k += N) {
    V ux = hn::LoadU(d, p.ux + k), uy = hn::LoadU(d, p.uy + k), w = hn::LoadU(d, p.w + k);
    half_kick(kv, hn::LoadU(d, p.fx + k), hn::LoadU(d, p.fy + k), hn::LoadU(d, p.torque + k),
              hn::LoadU(d, p.inv_m + k), hn::LoadU(d, p.inv_I + k), ux, uy, w);
    V sx = hn::LoadU(d, p.sx + k), sy = hn::LoadU(d, p.sy + k), th = hn::LoadU(d, p.theta + k);
    const V e2 = drift(dv, ux, uy, w, sx, sy, th, hn::LoadU(d, p.sx0 + k), hn::LoadU(d, p.sy0 + k));
    vmax = hn::IfThenElse(e2 > vmax, e2, vmax);  // (as std::max(vmax, e2): a NaN is passed over)
    hn::StoreU(ux, d, p.ux + k);
    hn::StoreU(uy, d, p.uy + k);
    hn::StoreU(w, d, p.w + k);
    hn::StoreU(sx, d, p.sx + k);
    hn::StoreU(sy, d, p.sy + k);
    hn::StoreU(th, d, p.theta + k);
    store_records(d, p.records + k * kRecordDoubles, sx, sy, ux, uy, w, hn::LoadU(d, p.radius + k));
  }
  HWY_ALIGN double lanes[hn::MaxLanes(D())];
  hn::Store(vmax, d, lanes);
  double dmax2 = 0;
  for (std::size_t l = 0; l < N; ++l) dmax2 = lanes[l] > dmax2 ? lanes[l] : dmax2;
  const KickLanes<double> ks = kick_lanes<double>(c, dset);
  const DriftLanes<double> ds = drift_lanes<double>(c, dset);
  for (; k < p.n; ++k) {  // the last n mod lanes particles: the same templates with double
    half_kick(ks, p.fx[k], p.fy[k], p.torque[k], p.inv_m[k], p.inv_I[k], p.ux[k], p.uy[k], p.w[k]);
    const double e2 = drift(ds, p.ux[k], p.uy[k], p.w[k], p.sx[k], p.sy[k], p.theta[k], p.sx0[k], p.sy0[k]);
    dmax2 = e2 > dmax2 ? e2 : dmax2;
    store_record(p.records + k * kRecordDoubles, p.sx[k], p.sy[k], p.ux[k], p.uy[k], p.w[k], p.radius[k]);
  }
  return dmax2;
}

HWY_NOINLINE void ClosingKick(const ParticleArrays p, const StepConstants c) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  const KickLanes<V> kv = kick_lanes<V>(c, [](double x) HWY_ATTR { return hn::Set(D(), x); });
  std::size_t k = 0;
  for (; k + N <= p.n; k += N) {
    V ux = hn::LoadU(d, p.ux + k), uy = hn::LoadU(d, p.uy + k), w = hn::LoadU(d, p.w + k);
    half_kick(kv, hn::LoadU(d, p.fx + k), hn::LoadU(d, p.fy + k), hn::LoadU(d, p.torque + k),
              hn::LoadU(d, p.inv_m + k), hn::LoadU(d, p.inv_I + k), ux, uy, w);
    hn::StoreU(ux, d, p.ux + k);
    hn::StoreU(uy, d, p.uy + k);
    hn::StoreU(w, d, p.w + k);
  }
  const KickLanes<double> ks = kick_lanes<double>(c, [](double x) { return x; });
  for (; k < p.n; ++k)
    half_kick(ks, p.fx[k], p.fy[k], p.torque[k], p.inv_m[k], p.inv_I[k], p.ux[k], p.uy[k], p.w[k]);
}

HWY_NOINLINE void PackRecords(const ParticleArrays p) {
  const D d;
  const std::size_t N = hn::Lanes(d);
  std::size_t k = 0;
  for (; k + N <= p.n; k += N)
    store_records(d, p.records + k * kRecordDoubles, hn::LoadU(d, p.sx + k), hn::LoadU(d, p.sy + k),
                  hn::LoadU(d, p.ux + k), hn::LoadU(d, p.uy + k), hn::LoadU(d, p.w + k),
                  hn::LoadU(d, p.radius + k));
  for (; k < p.n; ++k)
    store_record(p.records + k * kRecordDoubles, p.sx[k], p.sy[k], p.ux[k], p.uy[k], p.w[k], p.radius[k]);
}

}  // namespace HWY_NAMESPACE
}  // namespace gran::dem
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace gran::dem {
HWY_EXPORT(KickDrift);
HWY_EXPORT(ClosingKick);
HWY_EXPORT(PackRecords);

double kick_drift(const ParticleArrays& p, const StepConstants& c) { return HWY_DYNAMIC_DISPATCH(KickDrift)(p, c); }
void closing_kick(const ParticleArrays& p, const StepConstants& c) { HWY_DYNAMIC_DISPATCH(ClosingKick)(p, c); }
void pack_records(const ParticleArrays& p) { HWY_DYNAMIC_DISPATCH(PackRecords)(p); }
}  // namespace gran::dem
#endif  // HWY_ONCE

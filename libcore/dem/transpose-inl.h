// In-register transposes of the DEM's particle records (8 doubles each: sx, sy, ux, uy, w, w, r, r),
// shared by the integrator (lanes -> records, after the drift) and the pair-force pass (records ->
// lanes). Moves only, no arithmetic, so they keep every bit. Included once per Highway target
// (Highway's per-target include pattern, like pair_force-inl.h); only the x86 targets that have
// them define them, the others move lanes through memory.
#if defined(GRAN_DEM_TRANSPOSE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef GRAN_DEM_TRANSPOSE_INL_H_
#undef GRAN_DEM_TRANSPOSE_INL_H_
#else
#define GRAN_DEM_TRANSPOSE_INL_H_
#endif

#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace gran::dem {
namespace HWY_NAMESPACE {

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
// out[k] = (a[0][k], ..., a[7][k]): the 8 x 8 transpose (unpack, then two rounds of 128-bit
// shuffles).
HWY_INLINE void Transpose8x8(const __m512d a[8], __m512d out[8]) {
  const __m512d t0 = _mm512_unpacklo_pd(a[0], a[1]), t1 = _mm512_unpackhi_pd(a[0], a[1]);
  const __m512d t2 = _mm512_unpacklo_pd(a[2], a[3]), t3 = _mm512_unpackhi_pd(a[2], a[3]);
  const __m512d t4 = _mm512_unpacklo_pd(a[4], a[5]), t5 = _mm512_unpackhi_pd(a[4], a[5]);
  const __m512d t6 = _mm512_unpacklo_pd(a[6], a[7]), t7 = _mm512_unpackhi_pd(a[6], a[7]);
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
  const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
  const __m512d u6 = _mm512_shuffle_f64x2(t5, t7, 0x88), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  out[0] = _mm512_shuffle_f64x2(u0, u4, 0x88);
  out[1] = _mm512_shuffle_f64x2(u2, u6, 0x88);
  out[2] = _mm512_shuffle_f64x2(u1, u5, 0x88);
  out[3] = _mm512_shuffle_f64x2(u3, u7, 0x88);
  out[4] = _mm512_shuffle_f64x2(u0, u4, 0xDD);
  out[5] = _mm512_shuffle_f64x2(u2, u6, 0xDD);
  out[6] = _mm512_shuffle_f64x2(u1, u5, 0xDD);
  out[7] = _mm512_shuffle_f64x2(u3, u7, 0xDD);
}
#elif HWY_ARCH_X86 && HWY_TARGET == HWY_AVX2
// out[k] = (a[0][k], ..., a[3][k]): the 4 x 4 transpose.
HWY_INLINE void Transpose4x4(const __m256d a[4], __m256d out[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(a[0], a[1]), t1 = _mm256_unpackhi_pd(a[0], a[1]);
  const __m256d t2 = _mm256_unpacklo_pd(a[2], a[3]), t3 = _mm256_unpackhi_pd(a[2], a[3]);
  out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}
#endif

}  // namespace HWY_NAMESPACE
}  // namespace gran::dem
HWY_AFTER_NAMESPACE();

#endif  // include guard (per target)

// The pair-force pass (pair_force.hpp), compiled once per Highway target (foreach_target.h
// re-includes this file with each target's namespace and instruction-set attributes).
//
// A SIMD iteration takes a block of eight pairs (8 / lanes vectors): each vector of pairs is
// loaded from the particle records with the target's transpose (the only target-specific code:
// moves and the exact differences rec_j - rec_i), evaluated by the templated evaluate_pair, and
// stored. The last np mod 8 pairs, and the whole scalar pass, run the same template with lane
// type double. The stress sums use eight slots (pair q -> slot q mod 8) in every kernel.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "dem/pair_force.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include "hwy/highway.h"
#include "dem/pair_force-inl.h"
#include "dem/transpose-inl.h"

#ifndef GRAN_DEM_PAIR_FORCE_ONCE_
#define GRAN_DEM_PAIR_FORCE_ONCE_
#include <cstring>
#include <stdexcept>

#include "dem/pair_force.hpp"

namespace gran::dem {
namespace {
// kSpread[m]: byte l of the word is bit l of the lane mask m (eight lane flags -> eight 0/1 bytes)
struct SpreadTable {
  std::uint64_t v[256];
  SpreadTable() {
    for (int m = 0; m < 256; ++m) {
      v[m] = 0;
      for (int l = 0; l < 8; ++l) v[m] |= static_cast<std::uint64_t>((m >> l) & 1) << (8 * l);
    }
  }
};
const SpreadTable kSpread;
}  // namespace
}  // namespace gran::dem
#endif

HWY_BEFORE_NAMESPACE();
namespace gran::dem {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class V>
PairFrame<V> make_frame(const PairJob& job, V (*set)(double)) {
  const ContactLaw& w = job.law;
  return {set(job.H[0]), set(job.H[1]), set(job.H[2]), set(job.H[3]), set(job.L[0]), set(job.L[1]),
          set(job.L[2]), set(job.L[3]), set(0.5), set(1.0),
          {set(w.kn), set(-w.kt), set(w.mu), set(w.cn), set(job.dt), set(0.0)}};
}

// Pairs q0 .. np with lane type double; pair q adds its stress terms to slot q mod 8 of acc.
HWY_NOINLINE void scalar_pairs(PairJob& job, std::size_t q0, double acc[4][8]) {
  const PairFrame<double> c = make_frame<double>(job, [](double x) { return x; });
  const double* HWY_RESTRICT R = job.records;
  const std::size_t np = job.np;
  const PairJob j = job;  // (a local copy: the stores below cannot alias its pointers)
  for (std::size_t q = q0; q < np; ++q) {
    const double* ri = R + kRecordDoubles * j.pi[q];
    const double* rj = R + kRecordDoubles * j.pj[q];
    const PairState<double> s{rj[0] - ri[0], rj[1] - ri[1], rj[2] - ri[2], rj[3] - ri[3],
                              ri[4], rj[4], ri[6], rj[6]};
    const auto f = evaluate_pair(c, s, j.kx[q], j.ky[q], j.ut[q]);
    j.ut[q] = f.ut;
    j.fn[q] = f.fn;
    j.ft[q] = f.ft;
    j.touch[q] = f.touch;
    j.sliding[q] = f.sliding;
    j.fx[q] = Neg(f.fx);
    j.fx[np + q] = f.fx;
    j.fy[q] = Neg(f.fy);
    j.fy[np + q] = f.fy;
    j.torque[q] = f.ti;
    j.torque[np + q] = f.tj;
    const std::size_t slot = q % 8;
    acc[0][slot] = acc[0][slot] + f.lx * f.fx;
    acc[1][slot] = acc[1][slot] + f.lx * f.fy;
    acc[2][slot] = acc[2][slot] + f.ly * f.fx;
    acc[3][slot] = acc[3][slot] + f.ly * f.fy;
  }
}

// One vector of pairs q .. q + lanes from the records: j minus i, spins and radii as rows.
using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

HWY_INLINE PairState<V> load_pairs(D d, const double* HWY_RESTRICT R, const int* pi, const int* pj) {
  (void)d;
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  // record j - record i in lanes 0-3, w_j, w_i, r_j, r_i in lanes 4-7; then the 8 x 8 transpose
  __m512d a[8];
  for (int l = 0; l < 8; ++l) {
    const __m512d ri = _mm512_load_pd(R + kRecordDoubles * pi[l]);
    const __m512d rj = _mm512_load_pd(R + kRecordDoubles * pj[l]);
    a[l] = _mm512_mask_mov_pd(_mm512_mask_sub_pd(rj, 0x0F, rj, ri), 0xA0, ri);
  }
  __m512d c[8];
  Transpose8x8(a, c);
  return {V{c[0]}, V{c[1]}, V{c[2]}, V{c[3]}, V{c[5]}, V{c[4]}, V{c[7]}, V{c[6]}};
#elif HWY_ARCH_X86 && HWY_TARGET == HWY_AVX2
  // (sx, sy, ux, uy)_j - _i and (w_j, w_i, r_j, r_i) per pair, then two 4 x 4 transposes
  __m256d lo[4], hi[4];
  for (int l = 0; l < 4; ++l) {
    const double* ri = R + kRecordDoubles * pi[l];
    const double* rj = R + kRecordDoubles * pj[l];
    lo[l] = _mm256_sub_pd(_mm256_load_pd(rj), _mm256_load_pd(ri));
    hi[l] = _mm256_blend_pd(_mm256_load_pd(rj + 4), _mm256_load_pd(ri + 4), 0b1010);
  }
  __m256d a[4], b[4];
  Transpose4x4(lo, a);
  Transpose4x4(hi, b);
  return {V{a[0]}, V{a[1]}, V{a[2]}, V{a[3]}, V{b[1]}, V{b[0]}, V{b[3]}, V{b[2]}};
#elif HWY_TARGET == HWY_SCALAR
  // one lane (Highway's scalar fallback target)
  const double* ri = R + kRecordDoubles * pi[0];
  const double* rj = R + kRecordDoubles * pj[0];
  return {hn::Set(d, rj[0] - ri[0]), hn::Set(d, rj[1] - ri[1]), hn::Set(d, rj[2] - ri[2]),
          hn::Set(d, rj[3] - ri[3]), hn::Set(d, ri[4]), hn::Set(d, rj[4]), hn::Set(d, ri[6]),
          hn::Set(d, rj[6])};
#else
  // 128-bit targets (two doubles): pairs a and b, interleaved
  static_assert(hn::MaxLanes(D()) == 2, "load_pairs: a 128-bit target holds two doubles");
  const double* ia = R + kRecordDoubles * pi[0];
  const double* ja = R + kRecordDoubles * pj[0];
  const double* ib = R + kRecordDoubles * pi[1];
  const double* jb = R + kRecordDoubles * pj[1];
  const V dsa = hn::Sub(hn::Load(d, ja), hn::Load(d, ia)), dsb = hn::Sub(hn::Load(d, jb), hn::Load(d, ib));
  const V dua = hn::Sub(hn::Load(d, ja + 2), hn::Load(d, ia + 2));
  const V dub = hn::Sub(hn::Load(d, jb + 2), hn::Load(d, ib + 2));
  return {hn::InterleaveLower(d, dsa, dsb), hn::InterleaveUpper(d, dsa, dsb),
          hn::InterleaveLower(d, dua, dub), hn::InterleaveUpper(d, dua, dub),
          hn::InterleaveLower(d, hn::Load(d, ia + 4), hn::Load(d, ib + 4)),
          hn::InterleaveLower(d, hn::Load(d, ja + 4), hn::Load(d, jb + 4)),
          hn::InterleaveLower(d, hn::Load(d, ia + 6), hn::Load(d, ib + 6)),
          hn::InterleaveLower(d, hn::Load(d, ja + 6), hn::Load(d, jb + 6))};
#endif
}

constexpr std::size_t kPrefetch = 32;  // pairs

HWY_NOINLINE void simd_pairs(PairJob& job) {
  const D d;
  constexpr std::size_t N = hn::MaxLanes(D());
  static_assert(8 % N == 0 && N <= 8, "a block of eight pairs is a whole number of vectors");
  constexpr std::size_t K = 8 / N;
  const PairFrame<V> c = make_frame<V>(job, [](double x) HWY_ATTR { return hn::Set(D(), x); });
  const std::size_t np = job.np;
  // local restrict copies: the stores below cannot then alias the job's own fields (which the
  // compiler would otherwise reload after every store)
  const int* HWY_RESTRICT PI = job.pi;
  const int* HWY_RESTRICT PJ = job.pj;
  const double* HWY_RESTRICT KX = job.kx;
  const double* HWY_RESTRICT KY = job.ky;
  const double* HWY_RESTRICT R = job.records;
  double* HWY_RESTRICT UT = job.ut;
  double* HWY_RESTRICT FN = job.fn;
  double* HWY_RESTRICT FT = job.ft;
  double* HWY_RESTRICT FXI = job.fx;
  double* HWY_RESTRICT FXJ = job.fx + np;
  double* HWY_RESTRICT FYI = job.fy;
  double* HWY_RESTRICT FYJ = job.fy + np;
  double* HWY_RESTRICT TI = job.torque;
  double* HWY_RESTRICT TJ = job.torque + np;
  std::uint8_t* HWY_RESTRICT TOUCH = job.touch;
  std::uint8_t* HWY_RESTRICT SLIDE = job.sliding;
  V A11[K], A12[K], A21[K], A22[K];
  for (std::size_t k = 0; k < K; ++k) A11[k] = A12[k] = A21[k] = A22[k] = hn::Zero(d);
  std::size_t q = 0;
  for (; q + 8 <= np; q += 8) {
    // the j records of the block kPrefetch pairs ahead (j is scattered; i is sequential, which the
    // hardware prefetcher follows): on large specimens the pass waits on these lines otherwise
    if (q + kPrefetch + 8 <= np)
      for (std::size_t l = 0; l < 8; ++l) __builtin_prefetch(R + kRecordDoubles * PJ[q + kPrefetch + l]);
    unsigned touch_bits = 0, slide_bits = 0;
    for (std::size_t k = 0; k < K; ++k) {
      const std::size_t p = q + k * N;
      const PairState<V> s = load_pairs(d, R, PI + p, PJ + p);
      const auto f = evaluate_pair(c, s, hn::LoadU(d, KX + p), hn::LoadU(d, KY + p), hn::LoadU(d, UT + p));
      hn::StoreU(f.ut, d, UT + p);
      hn::StoreU(f.fn, d, FN + p);
      hn::StoreU(f.ft, d, FT + p);
      hn::StoreU(hn::Neg(f.fx), d, FXI + p);
      hn::StoreU(f.fx, d, FXJ + p);
      hn::StoreU(hn::Neg(f.fy), d, FYI + p);
      hn::StoreU(f.fy, d, FYJ + p);
      hn::StoreU(f.ti, d, TI + p);
      hn::StoreU(f.tj, d, TJ + p);
      std::uint8_t tb[8] = {0}, sb[8] = {0};
      hn::StoreMaskBits(d, f.touch, tb);
      hn::StoreMaskBits(d, f.sliding, sb);
      touch_bits |= static_cast<unsigned>(tb[0]) << (k * N);
      slide_bits |= static_cast<unsigned>(sb[0]) << (k * N);
      A11[k] = A11[k] + f.lx * f.fx;
      A12[k] = A12[k] + f.lx * f.fy;
      A21[k] = A21[k] + f.ly * f.fx;
      A22[k] = A22[k] + f.ly * f.fy;
    }
    std::memcpy(TOUCH + q, &kSpread.v[touch_bits], 8);
    std::memcpy(SLIDE + q, &kSpread.v[slide_bits], 8);
  }
  HWY_ALIGN double acc[4][8];
  for (std::size_t k = 0; k < K; ++k) {
    hn::Store(A11[k], d, acc[0] + k * N);
    hn::Store(A12[k], d, acc[1] + k * N);
    hn::Store(A21[k], d, acc[2] + k * N);
    hn::Store(A22[k], d, acc[3] + k * N);
  }
  scalar_pairs(job, q, acc);  // the last np mod 8 pairs
  for (int a = 0; a < 4; ++a) {
    double s = 0;
    for (int l = 0; l < 8; ++l) s += acc[a][l];
    job.stress[a] = s;
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace gran::dem
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace gran::dem {

HWY_EXPORT(simd_pairs);

void run_pair_pass(PairJob& job, PairKernel kernel) {
  if (kernel == PairKernel::simd) {
    HWY_DYNAMIC_DISPATCH(simd_pairs)(job);
    return;
  }
  double acc[4][8] = {};
  HWY_STATIC_DISPATCH(scalar_pairs)(job, 0, acc);
  for (int a = 0; a < 4; ++a) {
    double s = 0;
    for (int l = 0; l < 8; ++l) s += acc[a][l];
    job.stress[a] = s;
  }
}

// The scalar contact law of contact_law.hpp is the template's double instance.
ContactLaw::Result ContactLaw::update(double delta, double vn, double vt, double dt, double& ut) const {
  const HWY_NAMESPACE::LawLanes<double> c{kn, -kt, mu, cn, dt, 0.0};
  const auto r = HWY_NAMESPACE::contact_law_update(c, delta, vn, vt, ut);
  ut = r.ut;
  return {r.fn, r.ft, r.sliding};
}

namespace {
// the targets compiled in and run by this CPU (ignoring any restriction), as bits, best first
std::int64_t runnable_targets() { return hwy::SupportedTargets() & HWY_TARGETS; }
std::int64_t g_restricted = 0;  // 0: none
}  // namespace

std::string simd_target() {
  const std::int64_t t = runnable_targets();
  return hwy::TargetName(t & -t);  // lowest bit = best target
}

std::vector<std::string> available_simd_targets() {
  std::int64_t t = g_restricted;
  hwy::SetSupportedTargetsForTest(0);
  std::vector<std::string> out;
  for (std::int64_t m = runnable_targets(); m != 0; m &= m - 1) out.push_back(hwy::TargetName(m & -m));
  hwy::SetSupportedTargetsForTest(t);
  return out;
}

void set_simd_target(const std::string& name) {
  hwy::SetSupportedTargetsForTest(0);  // the CPU's own set
  g_restricted = 0;
  if (name.empty() || name == "best") return;
  for (std::int64_t m = runnable_targets(); m != 0; m &= m - 1) {
    const std::int64_t bit = m & -m;
    if (name == hwy::TargetName(bit)) {
      hwy::SetSupportedTargetsForTest(bit);
      g_restricted = bit;
      return;
    }
  }
  std::string have;
  for (const std::string& s : available_simd_targets()) have += (have.empty() ? "" : ", ") + s;
  throw std::invalid_argument("SIMD target '" + name + "' is not compiled in or not run by this CPU (available: " + have + ")");
}

}  // namespace gran::dem
#endif  // HWY_ONCE

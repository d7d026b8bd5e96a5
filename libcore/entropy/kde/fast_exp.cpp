// The branch-free exp of the exact kernel sums (one job of the KDE; internal.hpp lists the others).
#include "entropy/kde/internal.hpp"

#include <cstdint>
#include <cstring>

namespace gran::entropy::kde_impl {

// Kernel weights w_r = exp(-d2_r c) for d2_r <= R2, else 0, for the exact sums.  exp(x), x <= 0:
// x = k ln 2 + r (k by the round-to-nearest magic constant 1.5 2^52, |r| <= ln2/2, Cody-Waite
// split of ln 2), exp(r) by its degree-12 Taylor polynomial (truncation < 2e-16 relative; checked
// against std::exp in test_kde.cpp), 2^k through the exponent bits; x >= -700 by the clamp at R2.
// Branch- and libm-free so that the loop vectorises; GCC if-converts the comparisons only without
// -ftrapping-math (FP exception flags, which nothing here reads; the arithmetic is unchanged).
// On x86-64 an AVX-512 or AVX2 clone is chosen at load time (ifunc); with FMA contraction off
// (AVX-512F has FMA, which GCC would otherwise fuse into the polynomial) each performs the same
// IEEE operations as the SSE2 baseline, so results are bit-identical on every machine.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC optimize("no-trapping-math", "fp-contract=off")
#endif
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void kernel_weights(const double* d2, double* w, std::size_t m, double R2, double c) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 2^52
  std::int64_t mb;
  std::memcpy(&mb, &kMagic, sizeof kMagic);
  for (std::size_t i = 0; i < m; ++i) {
    const double a = d2[i];
    const double t = a < R2 ? a : R2;
    const double x = -t * c;  // in [-R2 c, 0] = [-kCut^2 / 2, 0]
    const double y = x * 1.4426950408889634 + kMagic;
    const double k = y - kMagic;
    const double r = (x - k * 0.6931471803691238) - k * 1.9082149292705877e-10;
    double p = 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    std::int64_t yb;
    std::memcpy(&yb, &y, sizeof y);
    const std::int64_t bits = (yb - mb + 1023) << 52;  // yb - mb = k exactly
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    w[i] = a <= R2 ? p * scale : 0.0;
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

}  // namespace gran::entropy::kde_impl

// Internals of the KDE (kde.hpp), shared by its files (one job each):
//   fast_exp.cpp      the branch-free exp of the kernel weights (exact sums)
//   dpik.cpp          KernSmooth's 1-D direct plug-in bandwidth
//   functionals.cpp   density-derivative functionals psi_r, binned (functionals.hpp) or exact
//   plugin.cpp        the sphered two-stage plug-in bandwidth (d >= 1, constrained axes)
//   hpi.cpp           ks' unconstrained plug-in bandwidth matrix Hpi
//   density.cpp       density evaluation: binned grid (or core + exact tails), exact sums, the 1-NN guard
//   ../kde.cpp        the public API: preparation, bandwidth choice, entropy and KL
// Not a public header: include kde.hpp.
#pragma once
#include "entropy/kde.hpp"

#include <cmath>
#include <string>
#include <vector>

// Hot loops of element-wise arithmetic (and in-order sums) are cloned for AVX-512 and AVX2, one
// chosen at load time (ifunc), with FMA contraction off: every clone performs the baseline's IEEE
// operations in the same order (no reassociation without -ffast-math), so results are
// bit-identical on every machine; only the vector width changes.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define GRAN_KDE_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default"), optimize("fp-contract=off")))
#else
#define GRAN_KDE_SIMD_CLONES
#endif

namespace gran::entropy::kde_impl {

inline constexpr double kCut = 7.0;            // kernel truncation radius in bandwidths
inline constexpr std::size_t kMaxCells = 1u << 22;
inline constexpr std::size_t kPilotRows = 2500;
// grid points per pilot bandwidth of the binned functionals, by dimension (index d; see test_kde.cpp)
inline constexpr double kBinPerG[5] = {0, 8, 5, 3, 2.5};
// binned sums use the smear-corrected grid kernel (see grid_kernel, BinnedFunctionals::eval)
inline constexpr bool kSmearCorrect = true;
// grid spacings tried by the binned evaluation, in bandwidths: h/5, else h/3, else h/2 (with the
// smear correction the binned LOO entropy is within 1e-4 nats of the exact sum at h/2, d <= 3)
inline constexpr double kEvalPerH[] = {5, 3, 2};
// core + tails (density.cpp, choose_core): the largest share t of each non-periodic axis (t/2 each
// side) trimmed off the core box: at most the central half
inline constexpr double kCoreMaxTrim = 0.5;
// and at most 4 axes: the cost model is measured on the study's 3-D and 4-D joints only
inline constexpr std::size_t kCoreMaxDim = 4;
inline const double kInvSqrt2Pi = 1.0 / std::sqrt(2 * M_PI);

inline double phi(double u) { return kInvSqrt2Pi * std::exp(-0.5 * u * u); }

// Cost model (measured on the study machine, see ESTIMATORS.md): a pair of the vectorised exact
// sums ~5 ns per functional, the binned path ~8 ns per padded cell and log2(cells) (FFT pair).
inline constexpr double kNsPair = 5, kNsFftCell = 8;
// and of the density evaluation (choose_core): an exact (query, slab row) pair, a kernel tap of the
// grid convolution per cell and axis
// (measured: contacts/movement, 10 dense specimens, N = 9,217, the study machine under load); the
// smallest predicted saving taken, and the exact cost (20 ms, ~6e6 pairs, N ~ 3000 at the study's
// slabs) below which the exact path is kept
inline constexpr double kNsEvalPair = 3.5, kNsConvTap = 0.3, kCoreMinGain = 1.5, kMinExactNs = 2e7;

// Axis in whitened coordinates.
struct ZAxis {
  Axis::Kind kind = Axis::Kind::open;
  double lo = -INFINITY, hi = INFINITY;
  double period() const { return hi - lo; }
};

// fast_exp.cpp: w_r = exp(-d2_r c) for d2_r <= R2, else 0
void kernel_weights(const double* d2, double* w, std::size_t m, double R2, double c);
// dpik.cpp: probabilists' Hermite polynomial He_r(x)
double hermite(int r, double x);
// plugin.cpp
double prod_d2j(int d, int k);  // prod_{j<k} (d + 2j)
std::vector<std::vector<double>> scaled_columns(const Samples& Z, int d, std::size_t n, double g);
Samples with_mirrors(const Samples& Z, const std::vector<ZAxis>& ax);
double sphered_plugin(const Samples& Z0, const std::vector<ZAxis>& ax, KdeOptions::Functionals mode, bool& fallback,
                      bool& binned);
// hpi.cpp
struct HpiResult {
  Eigen::MatrixXd H;  // data units
  bool ok = false, binned = false;
  std::string why;
};
HpiResult hpi_unconstrained(const Samples& X, KdeOptions::Functionals mode);
// density.cpp: sum_i ln f_{-i}(z_i) over the sample; sum_i ln qhat(x_i) of p's rows under q
double sum_log_loo(const Samples& Z, const std::vector<ZAxis>& ax, double h, const KdeOptions& opt, KdeEvalPath& path,
                   std::size_t& fallback, std::size_t& isolated);
double sum_log_cross(const Samples& ZQ, const Samples& ZP, const std::vector<ZAxis>& ax, double h,
                     const KdeOptions& opt, std::size_t& fallback, std::size_t& isolated,
                     const std::vector<Eigen::Index>& qself);

}  // namespace gran::entropy::kde_impl

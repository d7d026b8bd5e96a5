// Kernel density entropy and KL (Gaussian kernel, plug-in bandwidth, leave-one-out
// resubstitution), with a wrapped kernel on periodic axes and reflection at bounded ends.
//
// Entropy (Ahmad & Lin 1976 resubstitution, leave-one-out form as in ks-based practice):
//   h = -(1/N) sum_i ln fhat_{-i}(x_i),  fhat_{-i} the KDE of the other N-1 points.
// KL(p||q) = (1/N) sum_i [ln phat_{-i}(x_i) - ln qhat(x_i)], qhat from q with its own bandwidth;
// a p row that is also a q row (p pooled into q^cs) is left out of qhat at itself.
// Bandwidth matrix H = h^2 S (S: sample covariance; diag(S) if any axis is bounded/periodic):
//   d = 1: h = KernSmooth::dpik (= ks::hpi): two-stage direct plug-in of Sheather & Jones (1991)
//          / Wand & Jones (1995, s.3.6): psi8 normal reference -> psi6(g1) -> psi4(g2) -> h,
//          scale min(sd, IQR/1.349), binned functionals on a 401-point grid, truncation 4+r.
//   d > 1: the same two-stage plug-in for the scalar h of the sphered data (Wand & Jones 1994,
//          Comput. Stat. 9, s.3; ks' Hpi restricted to H = h^2 S, i.e. a "full" matrix in the
//          original coordinates whose shape is the covariance), with
//            psi_{2k} = int f Delta^k f,  estimated by n^-2 sum_ij Delta^k phi_g(z_i - z_j),
//            g for psi_{2k}: g^{d+2k+2} = -2 Delta^k phi_1(0) / (n psi_{2k+2}),
//            h^{d+4} = d (4 pi)^{-d/2} / (n psi_4)   (AMISE of the Gaussian kernel),
//            Delta^k phi_1(0) = (-1)^k (2pi)^{-d/2} prod_{j<k}(d+2j); normal reference for psi_8;
//          for d = 1 these are exactly dpik's constants.  The functionals are binned (linear
//          binning on a grid of spacing g/8, g/5, g/3, g/2.5 for d = 1..4, grid autocorrelation
//          by FFT, separable derivative kernels; Wand & Jones 1995 app. D, as ks/KernSmooth with
//          binned = TRUE) whenever that grid is cheaper than the exact pair sums, which run
//          vectorised on at most 2500 rows (seeded subsample) otherwise.  Binning corrections:
//          the i = j terms exactly, and the kernel variance g^2 - delta^2/3 (linear binning smears
//          each point by delta^2/6 on average); agreement with the exact sums is tested (< 0.5 %).
//   Fallback: if psi6 >= 0 or psi4 <= 0 (nearly flat density, e.g. near-uniform orientations on
//   a circle) the normal-scale rule h = sbar (4/((d+2) n))^{1/(d+4)} (Silverman 1986) is used
//   and named in `selector`.
//   Bounded ends: the bandwidth is selected on the sample with its mirror images (the reflection
//   estimator's target is the reflected density) ; periodic axes use minimum-image differences.
// Evaluation: linear binning on a grid of spacing h/5 (h/3, h/2 if the cells would exceed
// min(2^22, max(2^15, 64 (N + M)))) (per whitened axis), separable
// Gaussian convolution (truncated at 7h, relative error < 1e-10; grid kernel variance
// h^2 - delta^2/3, which removes the O(delta^2/h^2) smearing of binning + interpolation: binned
// LOO entropies within 1e-4 nats of the exact sums at h/2), multilinear interpolation at
// the points (Wand 1994, J. Comput. Graph. Stat. 3); periodic axes convolve circularly, bounded
// ends add the reflected kernel K(x + x_i - 2a) (Schuster 1985).  When the grid over the whole
// sample would be too large (heavy tails): binned core + exact tails, the central quantile box of
// the finest spacing that fits binned, the rows outside it summed exactly, queries outside it by
// the exact path, where a cost model says that is cheaper (ESTIMATORS.md); else exact sums (same
// 7h cutoff; images sorted by the first coordinate, a query scans its 7h slab in vectorised
// passes); point by point for isolated points.  Heavy-tail guard: where the Gaussian LOO density of a point is below its
// 1-NN (Kozachenko-Leonenko) density by more than e^10 (an isolated outlier, e.g. Cauchy tails,
// where the LOO kernel sum underflows), the 1-NN term ln f = psi(1) - psi(N) - ln c_d - d ln eps
// is used for that point (counted in isolated_points); never ln 0.
// Refuses NaN, N < 3, ties, integer data, collinear joints, values outside a bounded axis.
#pragma once
#include "entropy/common.hpp"
#include "entropy/reference_cache.hpp"

#include <string>

namespace gran::entropy {

// KernSmooth::dpik(x, scalest="minim", level=2, gridsize=401): the 1-D plug-in bandwidth.
double dpik(const Eigen::VectorXd& x);

// p's leave-one-out term sum_i ln fhat_{-i}(x_i) under its bandwidth matrix: kde_entropy's sum,
// which is also the first term of kde_kl(X, ...) with that bandwidth. A caller that asks for both
// (the kde family: the estimate and its KL; the CI replicates, where the KL's p subsample of
// replicate r is the entropy's of replicate r + 1, their seeds being seed + 1 + r and seed + (r + 1))
// may pass a cache: kde_entropy puts the term, kde_kl takes it for the same sample, box and
// bandwidth (compared exactly, so a hit is what the sum gives; reference_cache.hpp).
// How the leave-one-out densities were evaluated: binned (on the grid over the whole sample, or
// tail > 0: on a core grid, the tail rows outside it summed exactly), else exact sums.
struct KdeEvalPath {
  bool binned = false;
  std::size_t tail = 0, cells = 0;  // cells: of the grid
};
struct KdeLooTerm {
  double sum = 0;
  KdeEvalPath path;
  std::size_t fallback = 0, isolated = 0;
};
using KdeLooCache = ReferenceCache<KdeLooTerm>;

struct KdeOptions {
  enum class Eval { automatic, binned, exact };
  Eval eval = Eval::automatic;
  // density-derivative functionals of the multi-D / periodic selector: binned on a grid when that
  // is cheaper than the exact pair sums (automatic), or forced
  enum class Functionals { automatic, binned, exact };
  Functionals functionals = Functionals::automatic;
  double bandwidth_scale = 1;  // multiplies the plug-in h (sensitivity checks)
  double h_whitened = 0;       // > 0: use this h (in whitened units) instead of the plug-in (KL: p's)
  double h_whitened_q = 0;     // KL: > 0: q's h (in q's whitened units) instead of q's plug-in
  Eigen::MatrixXd H, Hq;       // non-empty: given bandwidth matrices (data units; KL: p's, q's)
  // multi-D bandwidth: sphered = the scalar two-stage plug-in, H = h^2 S (default: the better
  // entropy estimates, ESTIMATORS.md); hpi = ks' unconstrained plug-in matrix Hpi where all axes
  // are open (constrained boxes keep the axis-aligned sphered selector)
  enum class Selector { sphered, hpi };
  Selector selector = Selector::sphered;
  // the rows of p (and q) are known distinct: a CI replicate (subsample) of samples that passed the
  // tie check, which is then skipped (refuse_degenerate); the results are the same
  bool rows_distinct = false;
  KdeLooCache* loo_cache = nullptr;  // p's leave-one-out terms (KdeLooTerm); nullptr: none kept
  std::size_t max_cells = 0;         // > 0: the binned evaluation's cell cap (tests: force core + tails)
};

struct KdeResult {
  double value = 0;            // h (entropy) or KL, nats
  double h = 0;                // scale (det H / det S)^{1/(2d)} (= h of H = h^2 S; p's for KL)
  double hq = 0;               // KL: q's scale (det Hq / det S_q)^{1/(2d)}
  Eigen::MatrixXd Hq;          // KL: q's bandwidth matrix (data units)
  std::string selector_q;
  Eigen::MatrixXd H;           // bandwidth matrix in data units (Hpi, or h^2 S / h^2 diag(S))
  bool binned = false;
  std::size_t tail_points = 0;      // binned core + tails: p rows outside the core grid (exact sums)
  std::size_t grid_cells = 0;       // binned: cells of the (core) grid
  std::size_t n = 0, fallback_points = 0;
  std::size_t isolated_points = 0;  // points whose density came from the 1-NN guard
  std::size_t coincident = 0;       // KL: p rows that are q rows (left out of qhat at themselves)
  std::string selector;
};

// Density-derivative functional psi_r(g) = n^-2 sum_ij D^r phi_g(z_i - z_j), phi_g = N(0, g^2 I),
// of the rows of Z on open axes (r: one derivative order per column, even total): binned (linear
// binning on a grid of spacing g / per_g, FFT autocorrelation; per_g = 0: the selector's default)
// or exact pair sums.  The selectors' building block, exposed for tests and benchmarks.
double psi_functional(const Samples& Z, const std::vector<int>& r, double g, bool binned, double per_g = 0);

// q's plug-in bandwidth depends on q, the box and the selector options alone: the study asks for
// the same q^cs at every snapshot of a phase, so the caller may keep the selections (estimate.hpp,
// EstimateCache; reference_cache.hpp) and pass them to kde_kl. nullptr: selected on every call.
struct KdeQSelection {
  Eigen::MatrixXd H;     // data units
  std::string selector;
};
using KdeQCache = ReferenceCache<KdeQSelection>;

KdeResult kde_entropy(const Samples& X, const Box& box, const KdeOptions& opt = {});
KdeResult kde_kl(const Samples& X, const Samples& Y, const Box& box, const KdeOptions& opt = {},
                 KdeQCache* cache = nullptr);

}  // namespace gran::entropy

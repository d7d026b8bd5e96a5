// Shared vocabulary of the entropy room: samples, the phase-space box Omega, input checks,
// whitening, special functions.  Values in, values out; no DEM types, no files.
//
// Conventions: a sample is an N x d Eigen matrix, one row per observation, one column per
// dimension.  All entropies are in nats.  H^u = -KL(p || q^u) with q^u uniform on Omega,
// i.e. H^u = h - ln vol(Omega) (continuous) or H - ln |Omega| (discrete), study.md section 5.
#pragma once
#include "numeric/rng.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace gran::entropy {

using Samples = Eigen::MatrixXd;  // N x d, one row per observation

// Every refusal of the room (bad input, ties, degenerate joints) is one of these, with a message
// that says what was found and what to do.
class EntropyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One axis of the phase-space box.  open: unbounded support (lo/hi only bound the box used by
// q^u and by the Voronoi clipping); bounded: support is [lo, hi] (density reflected at finite
// ends by the KDE); periodic: the axis is a circle of length hi - lo (e.g. orientation mod pi).
struct Axis {
  enum class Kind { open, bounded, periodic };
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  Kind kind = Kind::open;
  double length() const { return hi - lo; }
};

struct Box {
  std::vector<Axis> axes;
  std::size_t dim() const { return axes.size(); }
  bool finite() const;            // all lo, hi finite
  double log_volume() const;      // sum ln(hi - lo); throws if not finite
  bool any_periodic() const;
  bool any_constrained() const;   // any bounded or periodic axis
  static Box open(std::size_t d);
};

// Rows outside the box (any coordinate outside [lo, hi]); reported by callers, never dropped.
std::size_t count_outside(const Samples& X, const Box& box);

// The rows idx of X, in that order (a replicate's draw, a subsample's part).
Samples take_rows(const Samples& X, const std::vector<std::size_t>& idx);

// Throw EntropyError unless X has >= min_n rows, d >= 1 columns and only finite values.
void check_finite(const Samples& X, const char* who, std::size_t min_n = 2);

// Tied rows (exact duplicates).  Continuous estimators refuse tied data: a tie is an atom of
// probability, where the differential entropy is -infinity (e.g. zero velocities of stuck
// particles).
struct TieReport {
  std::size_t n_tied_rows = 0;    // rows equal to some other row
  double most_common_value = 0;   // first coordinate of the largest tie group
  std::size_t largest_group = 0;
};
TieReport find_ties(const Samples& X);
// Throws EntropyError naming the tie if any (used by kNN, spacings, Voronoi, KDE-LOO).
void refuse_ties(const Samples& X, const char* who);
// The checks every continuous family applies to the sample it estimates (not to its resamples):
// no ties (atoms), no constant column, no collinear joint (singular correlation matrix), whatever
// the axis kinds.  Throws EntropyError with the reason.  rows_distinct: the caller knows X has no
// tied rows (a CI replicate: rows drawn without replacement from a sample that passed), so the tie
// check, which could not fire, is skipped; the column checks stay.
void refuse_degenerate(const Samples& X, const char* who, bool rows_distinct = false);

// Ascending sorts of doubles by an LSD radix sort of their order-preserving bit patterns (eight
// 8-bit passes, stable): several times cheaper than a comparison sort at the study's sizes.
// radix_sort: v in ascending order, the values std::sort gives (equal values in any order; -0
// before +0). radix_order: idx = 0..n-1 ordered by key[idx] (stable: equal bit patterns keep their
// row order; -0 before +0), for n = idx.size().
void radix_sort(std::vector<double>& v);
void radix_order(const double* key, std::vector<std::size_t>& idx);

// For each row of X the index of an equal row of Y (the lowest), or -1: p points that are q^cs
// points (a p frame pooled into q^cs).  A hash table of Y's rows, O(N + M) expected.
std::vector<Eigen::Index> match_rows(const Samples& X, const Samples& Y);

// True if every value of column j is an integer (integer-valued data given to a continuous
// estimator are refused unless dequantised explicitly).
bool integer_valued(const Samples& X);
void refuse_integer(const Samples& X, const char* who);

// Explicit dequantisation: x + U(-w/2, w/2) per axis with lattice spacing w (seeded).  The
// differential entropy of the result equals H_discrete + sum ln w_j exactly (a piecewise-uniform
// density), so estimators on it are checkable.
Samples dequantise(const Samples& X, const std::vector<double>& spacing, std::uint64_t seed);

// Affine whitening z = L^{-1}(x - mean), S = L L^T the sample covariance (full) or diag(S)
// (diagonal, used when an axis is bounded or periodic so that axes are not mixed).
// h(X) = h(Z) + log_det_L.  Throws EntropyError if the joint is degenerate (collinear columns,
// a constant column): then the density does not exist and h = -infinity.
struct Whitening {
  Eigen::VectorXd mean;
  Eigen::MatrixXd L;      // lower-triangular factor (or diagonal)
  double log_det = 0;     // ln |det L| = 0.5 ln det S
  bool full = true;
  Samples apply(const Samples& X) const;
};
Whitening whitening(const Samples& X, bool full, const char* who);

// Special functions.
double digamma(double x);
double log_unit_ball_volume(int d);  // ln( pi^{d/2} / Gamma(d/2 + 1) )

// The toolkit's generator (xoshiro256** seeded by SplitMix64; numeric/rng.hpp).
using Rng = numeric::Rng;

}  // namespace gran::entropy

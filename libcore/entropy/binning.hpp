// Histogram ("direct binning") estimators for continuous data.
//
//   h = -sum_k p_k ln(p_k / V) = H_plugin(bins) + ln V,   p_k = n_k / N,  V = prod_j w_j
//   (the bin-volume / Jacobian term ln V), with the Miller-Madow correction (K_occ - 1)/(2N)
//   added (Miller 1955; Paninski 2003, Neural Comput. 15, s.3).
// Bin rule (stated in the result): per axis
//   freedman_diaconis: w_j = 2 IQR_j N^{-1/(d+2)}  (Freedman & Diaconis 1981 for d = 1; the
//                      N^{-1/(d+2)} rate is the d-dimensional histogram MISE rate, Scott 1992 s.3.4)
//   scott:             w_j = 3.49 sigma_j N^{-1/(d+2)}  (Scott 1979 / 1992 eq. 3.65)
// FD falls back to Scott on an axis with IQR = 0.  Edges: on an axis with finite box (bounded or
// periodic) the bins tile [lo, hi] exactly (w adjusted down to L / ceil(L / w)) and periodic
// values are wrapped; on open axes they tile [min, max].  Sparse (map of occupied cells), so any d.
// KL(p||q) on one common grid (p's rule, extended over q's range); the bin volume cancels.
// Refuses what the other continuous families refuse (ties, constant or collinear columns).
// Empty q bins under p mass -> KL = +inf, flagged (discrete_kl), or a stated pseudo-count.
#pragma once
#include "entropy/common.hpp"
#include "entropy/discrete.hpp"

namespace gran::entropy {

enum class BinRule { freedman_diaconis, scott };
const char* to_string(BinRule r);

struct BinningOptions {
  BinRule rule = BinRule::freedman_diaconis;
  bool miller_madow = true;
  double pseudo_count = 0;  // KL only
  // refuse ties, constant columns and collinear joints (refuse_degenerate), as every continuous
  // family does: the histogram of an atom or of a line is finite, its differential entropy is
  // -infinity.  false only for bootstrap resamples of a sample already checked (their
  // with-replacement duplicates are not atoms of the data).
  bool refuse_degenerate = true;
};

struct BinGrid {
  std::vector<double> origin, width;
  std::vector<bool> periodic;
  std::vector<double> period;
  std::vector<long long> nbins;
  double log_bin_volume() const;
  State cell(const double* row, Eigen::Index stride) const;
  void cell(const double* row, Eigen::Index stride, long long* out) const;  // the same, into out[0..d)
};
BinGrid make_grid(const Samples& X, const Box& box, BinRule rule);
Histogram bin_counts(const Samples& X, const BinGrid& g);

struct BinnedEntropy {
  double value = 0;       // h with the MM correction if requested
  double plugin = 0;      // h without it
  std::size_t n = 0, occupied = 0;
  std::vector<double> width;
  std::string rule;
};
BinnedEntropy binned_entropy(const Samples& X, const Box& box, const BinningOptions& opt = {});
KLResult binned_kl(const Samples& X, const Samples& Y, const Box& box, const BinningOptions& opt = {});

}  // namespace gran::entropy

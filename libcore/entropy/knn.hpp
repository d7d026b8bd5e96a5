// k-nearest-neighbour estimators on whitened data (kd-tree: nanoflann).
//
// Kozachenko-Leonenko entropy (Kozachenko & Leonenko 1987; Kraskov, Stoegbauer & Grassberger
// 2004, eq. 20):
//     h = psi(N) - psi(k) + ln c_d + (d/N) sum_i ln eps_i,
//   eps_i = Euclidean distance from x_i to its k-th nearest neighbour, c_d = pi^{d/2}/Gamma(d/2+1).
// Wang-Kulkarni-Verdu two-sample KL divergence (IEEE Trans. IT 55, 2009, eq. 5):
//     D(p||q) = (d/n) sum_i ln(nu_k(i)/rho_k(i)) + ln(m/(n-1)),
//   rho_k(i) = k-th NN distance of x_i among the other x, nu_k(i) = k-th NN distance among y.
// Whitening: z = L^{-1}(x - mean) with S = L L^T (full) when all axes are open, or per-axis
// scaling when any axis is bounded/periodic; h(x) = h(z) + ln|det L|, KL is invariant (the same
// transform, from the p sample, is applied to both).  Periodic axes use the minimum-image
// distance (images of the points at +-period are added to the tree).
// Refusals: NaN, N <= k, tied rows (eps = 0, an atom), integer-valued data, collinear joints.
// Points of p that coincide exactly with points of q (e.g. p is one of the snapshots pooled into
// q^cs) are treated as the same observation: excluded from q's search for that point with
// m_i = m - (#coincident) in the ln(m/(n-1)) term; their number is returned.
#pragma once
#include "entropy/common.hpp"
#include "entropy/reference_cache.hpp"

namespace gran::entropy {

// p's own squared k-th neighbour distances rho_k^2, one per row: knn_entropy's, which are also the
// rho_k of wkv_kl(X, ...) under the same options and specimen labels. A caller that asks for both
// (the knn family: the estimate and its KL; the CI replicates, where the KL's p subsample of
// replicate r is the entropy's of replicate r + 1, their seeds being seed + 1 + r and seed + (r + 1))
// may pass a cache: knn_entropy puts them, wkv_kl takes them for the same sample, box, options and
// labels (compared exactly, so a hit is what the search gives; reference_cache.hpp).
using KnnRhoCache = ReferenceCache<std::vector<double>>;

struct KnnOptions {
  int k = 4;
  bool whiten = true;
  // d = 1 searches a sorted copy (the same distances as the kd-tree, 3-4x faster); true: the
  // kd-tree there too (tests compare the two)
  bool tree_1d = false;
  // the rows of p are known distinct: a CI replicate (subsample) of a sample that passed the tie
  // check, which is then skipped (refuse_degenerate); the results are the same
  bool rows_distinct = false;
  KnnRhoCache* rho_cache = nullptr;  // p's rho_k^2 (above); nullptr: none kept
};

struct KnnResult {
  double value = 0;        // h (entropy) or D (KL), nats
  std::size_t n = 0, m = 0;
  int k = 0;
  std::size_t coincident = 0;  // KL only: p points found exactly in q
};

KnnResult knn_entropy(const Samples& X, const Box& box, const KnnOptions& opt = {});
KnnResult wkv_kl(const Samples& X, const Samples& Y, const Box& box, const KnnOptions& opt = {});

// Leave-group-out versions (groups: the specimen of every row; labels shared by X and Y).  Rows
// of one specimen are not independent: contacts of one network, particles of one packing sit
// closer to each other in phase space than independent draws would (measured on the study's
// contact orientation: kNN H 0.03-0.05 below KDE/binning, H^cs ~ -0.05 where a histogram KL gives
// 0.003-0.02).  So the neighbours of x_i (group g) are searched among the rows of the OTHER
// groups only, n_{-g} of X and m_{-g} of Y, which are independent of x_i:
//   h = (1/n) sum_i [psi(n_{-g(i)} + 1) - psi(k) + ln c_d + d ln rho_i]   (rho_i among n_{-g} rows)
//   D = (1/n) sum_i [d ln(nu_i / rho_i) + ln(m_{-g(i)} / n_{-g(i)})]    (nu_i among m_{-g} rows)
// (the estimators above with x_i's n - 1 others replaced by the n_{-g} independent ones; each
// term has the same expectation as in Kozachenko-Leonenko / Wang-Kulkarni-Verdu).  Needs >= 2
// groups and > k rows outside every group.  A p row that is a q^cs row (same specimen) is
// excluded with its group, so no coincidence rule is needed.
KnnResult knn_entropy(const Samples& X, const Box& box, const KnnOptions& opt,
                      const std::vector<std::uint32_t>& groups);
KnnResult wkv_kl(const Samples& X, const Samples& Y, const Box& box, const KnnOptions& opt,
                 const std::vector<std::uint32_t>& groups_x, const std::vector<std::uint32_t>& groups_y);

}  // namespace gran::entropy

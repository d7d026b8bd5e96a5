// Voronoi-cell entropy and KL (Learned-Miller 2004 "hyperspacing" estimator; Miller, ICASSP
// 2003, "A new class of entropy estimators for multi-dimensional densities"), cells from CGAL's
// Delaunay triangulation, clipped exactly to the phase-space box.
//
//   h = (1/N) sum_i ln(N V_i) + C_d,      C_d = -E[ln V~]
//   KL(p||q) = (1/N) sum_i ln(M V^q_{j(i)}) - B_d  -  [(1/N) sum_i ln(N V^p_i) + C_d],
//       B_d = E[V~ ln V~],  j(i) = the q point whose cell contains x_i (its nearest q point)
// V~ = volume of the typical Poisson-Voronoi cell at unit intensity (mean 1).  The raw
// (1/N) sum ln(N V_i) has, even for a uniform density, the bias -C_d (Jensen; V~ is not constant):
// the constant corrects it.  The cross term samples cells by volume (the cell containing a point),
// hence the size-biased mean B_d - except for a p point that is itself a q point (p pooled into
// q^cs): its q cell is a typical cell, so its term is ln(M V^q) + C_d.  d = 1: V~ = (E1+E2)/2, C_1 = ln 2 - psi(2) = 0.270363,
// B_1 = psi(3) - ln 2 = 0.229637 (exact).  d = 2, 3, 4: Monte Carlo on the unit torus (this code,
// periodic box), constants and their standard errors in voronoi.cpp.
// Clipping: the points are mirrored across every face of the box (a periodic axis gets
// translated copies instead); for x inside the box the nearest mirror image is never nearer than
// its original, so the Voronoi cell of an original point in the augmented set is exactly its cell
// clipped to the box (periodic axes: the periodic cell).  No cell is dropped.  Without a periodic
// axis only the images that clip some cell are added (a point's own image across each face its
// cell would cross), iterated until no Voronoi vertex of an original point lies beyond a face.
// Cell volumes: d = 1 sorted midpoints; d = 2 CGAL::Delaunay_triangulation_2 (Epick), polygon of
// the circumcentres around each vertex (shoelace); d >= 3 CGAL::Delaunay_triangulation with
// Epick_d<Dimension_tag<d>>, volume as the signed sum over the circumcentric flags
// (v, {v,v1}, ..., full cell) of each incident full cell (the Delaunay dual volume; Hirani,
// Kalyanaraman & VanderZee 2013), exact for Delaunay.
// Open axes (unbounded support, whatever their Omega) are whitened and mapped onto (0, 1) by a
// CDF, y = F(z) (normal CDF; Cauchy CDF if some |z| >= 8): h(X) = h(Y) + ln|det L|
// - (1/N) sum_i sum_open ln F'(z_ij), exact per point; KL is invariant under the common map.
// A bounded end farther from the data than the data's range is treated as unbounded (the sample
// cannot resolve it; clipping there would inflate the outer cells).
// Half-bounded axes ([lo, inf), e.g. void ratio): y = 1 - exp(-t), t = distance from the finite
// end over its mean (half-Cauchy CDF if some t >= 30), the finite end staying a face.
// So every cell is clipped to a bounded box: the cube for open axes, Omega for bounded/periodic
// ones (standardised by their sd).  Without the map, cells of hull points absorb the empty
// corners of a bounding box (+0.2 nats in 3-D at N = 1000).  A point outside a bounded axis'
// range, or on its face (its mirror would coincide), is an error.
// Refuses NaN, N < d + 2, ties, integer data, collinear joints.  Cost (ESTIMATORS.md "Voronoi at
// full scale"), about linear in N: H in 4-D 5.1 s at N = 10,000, 17 s at 40,000 (~4.3 kB a point);
// in 3-D 0.84 s at 40,000.
#pragma once
#include <memory>

#include "entropy/common.hpp"

namespace gran::entropy {

struct VoronoiConstants {
  double C = 0, C_se = 0;  // -E ln V~
  double B = 0, B_se = 0;  // E V~ ln V~
};
VoronoiConstants voronoi_constants(int d);

struct VoronoiResult {
  double value = 0;              // h or KL, nats
  std::size_t n = 0;
  Box box;                       // the box actually used, in the mapped coordinates
  std::string map;               // CDF used on open axes ("normal CDF" / "Cauchy CDF")
  double raw_mean_log = 0;       // (1/N) sum ln(N V_i) before the constant (in mapped units)
  std::size_t coincident = 0;    // KL: p points that are q points (their term uses -C, not B)
};

// Cell volumes (in the input units) of the rows of X, clipped to the (finite) box.
std::vector<double> voronoi_volumes(const Samples& X, const Box& box);

namespace detail {
// d = 2, 3, 4: the cells from ALL 2 d N mirror images (what voronoi_volumes gives with a periodic
// axis); without one, voronoi_volumes adds only the images that clip a cell. For the tests.
std::vector<double> voronoi_volumes_all_images(const Samples& X, const Box& box);
}  // namespace detail

// rows_distinct: the rows of X (and Y) are known distinct, e.g. a CI replicate (subsample) of
// samples that passed the tie check, which is then skipped (refuse_degenerate); the same results
VoronoiResult voronoi_entropy(const Samples& X, const Box& box, bool rows_distinct = false);
VoronoiResult voronoi_kl(const Samples& X, const Samples& Y, const Box& box, bool rows_distinct = false);

// The same KL against a reference prepared once (study mode: one q^cs per quantity, many
// snapshots): q's cells are computed once under q's OWN map to the box, and p is mapped by it (KL is
// invariant under a common map; only the clipping of the outer cells differs from p's map). Where
// p has values that map was not built for (|z| >= 8 under the normal CDF, t >= 30 on a half-bounded
// axis), it falls back to voronoi_kl(X, Y, box).
struct VoronoiReference;
std::shared_ptr<const VoronoiReference> voronoi_reference(const Samples& Y, const Box& box);
VoronoiResult voronoi_kl(const Samples& X, const Samples& Y, const VoronoiReference& q);

}  // namespace gran::entropy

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
// hence the size-biased mean B_d.  d = 1: V~ = (E1+E2)/2, C_1 = ln 2 - psi(2) = 0.270363,
// B_1 = psi(3) - ln 2 = 0.229637 (exact).  d = 2, 3, 4: Monte Carlo on the unit torus (this code,
// periodic box), constants and their standard errors in voronoi.cpp.
// Clipping: the points are mirrored across every face of the box (a periodic axis gets
// translated copies instead); for x inside the box the nearest mirror image is never nearer than
// its original, so the Voronoi cell of an original point in the augmented set is exactly its cell
// clipped to the box (periodic axes: the periodic cell).  No cell is dropped.
// Cell volumes: d = 1 sorted midpoints; d = 2 CGAL::Delaunay_triangulation_2 (Epick), polygon of
// the circumcentres around each vertex (shoelace); d >= 3 CGAL::Delaunay_triangulation with
// Epick_d<Dynamic_dimension_tag>, volume as the signed sum over the circumcentric flags
// (v, {v,v1}, ..., full cell) of each incident full cell (the Delaunay dual volume; Hirani,
// Kalyanaraman & VanderZee 2013), exact for Delaunay.
// Axes are standardised by their sd (a diagonal map keeps the box a box); h gets ln|det|.
// The box for open axes with infinite bounds: data range extended by half the mean spacing
// (range N^{-1/d} / 2) at each end (stated in the result).  Points outside the box are an error
// (the caller reports them); a point on a bounded face is an error (its mirror coincides).
// Refuses NaN, N < d + 2, ties, integer data, collinear joints.  Cost: d >= 3 is O(N 2d) points
// in a dD triangulation: keep N <= ~20000 (3D) / ~4000 (4D).
#pragma once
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
  Box box;                       // the box actually used (defaults filled in)
  double raw_mean_log = 0;       // (1/N) sum ln(N V_i) before the constant (in standardised units)
};

// Cell volumes (in the input units) of the rows of X, clipped to the (finite) box.
std::vector<double> voronoi_volumes(const Samples& X, const Box& box);

VoronoiResult voronoi_entropy(const Samples& X, const Box& box);
VoronoiResult voronoi_kl(const Samples& X, const Samples& Y, const Box& box);

// The box used for open axes with infinite bounds (see above), covering X (and Y if given).
Box voronoi_box(const Samples& X, const Box& box, const Samples* Y = nullptr);

}  // namespace gran::entropy

// GCC 12 reports -Warray-bounds inside Eigen for CGAL's static-dimension flat orientation
// (Construct_flat_orientation, Dimension_tag<3>): a false positive on its max-size matrices
#pragma GCC diagnostic ignored "-Warray-bounds"
#include "entropy/voronoi.hpp"

#include "numeric/periodic.hpp"

#include "entropy/kdtree.hpp"
#include "entropy/voronoi_kernel.hpp"

#include <CGAL/Delaunay_triangulation.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Epick_d.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

// Poisson-Voronoi constants (d = 2..4), Monte Carlo with tests/bench/entropy_voronoi_constants.cpp
// (uniform points in [0,1]^d, inner cells only, control variate; d = 1 reproduces the exact
// 0.270363 / 0.229637 to 3e-4):
//   entropy_voronoi_constants 2 50000 20 ; entropy_voronoi_constants 3 15000 6 ;
//   entropy_voronoi_constants 4 2000 12
// Cross-check: the gamma approximations of the cell volume (shape 3.575 in 2D, 5.586 in 3D;
// Tanemura 2003) give C = ln a - psi(a) = 0.146, 0.092.
#define VORONOI_C2 0.14824
#define VORONOI_C2_SE 0.00054
#define VORONOI_B2 0.13411
#define VORONOI_B2_SE 0.00052
#define VORONOI_C3 0.09608
#define VORONOI_C3_SE 0.00116
#define VORONOI_B3 0.08945
#define VORONOI_B3_SE 0.00111
#define VORONOI_C4 0.06127
#define VORONOI_C4_SE 0.00143
#define VORONOI_B4 0.05799
#define VORONOI_B4_SE 0.00140

namespace gran::entropy {
namespace {

using K2 = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb2 = CGAL::Triangulation_vertex_base_with_info_2<long, K2>;
using Tds2 = CGAL::Triangulation_data_structure_2<Vb2>;
using DT2 = CGAL::Delaunay_triangulation_2<K2, Tds2>;


// Augmented point set: originals (owner = i) then images (owner = -1).
Samples augmented(const Samples& X, const Box& box) {
  const Eigen::Index n = X.rows(), d = X.cols();
  std::vector<Eigen::VectorXd> pts;
  pts.reserve(std::size_t(n) * std::size_t(2 * d + 1));
  // periodic translations (all combinations), then single reflections across bounded/open faces
  std::vector<Eigen::VectorXd> shifts{Eigen::VectorXd::Zero(d)};
  for (Eigen::Index j = 0; j < d; ++j)
    if (box.axes[std::size_t(j)].kind == Axis::Kind::periodic) {
      std::vector<Eigen::VectorXd> next;
      for (const auto& s : shifts)
        for (int m : {0, -1, 1}) { Eigen::VectorXd t = s; t(j) += m * box.axes[std::size_t(j)].length(); next.push_back(t); }  // 0 first: originals lead
      shifts.swap(next);
    }
  for (const auto& s : shifts)
    for (Eigen::Index i = 0; i < n; ++i) pts.push_back(X.row(i).transpose() + s);  // s = 0 first
  const std::size_t base = pts.size();
  for (Eigen::Index j = 0; j < d; ++j) {
    const Axis& a = box.axes[std::size_t(j)];
    if (a.kind == Axis::Kind::periodic) continue;
    for (double e : {a.lo, a.hi})
      for (std::size_t r = 0; r < base; ++r) {
        Eigen::VectorXd p = pts[r];
        p(j) = 2 * e - p(j);
        pts.push_back(p);
      }
  }
  Samples A(Eigen::Index(pts.size()), d);
  for (std::size_t r = 0; r < pts.size(); ++r) A.row(Eigen::Index(r)) = pts[r].transpose();
  return A;
}

// idx = the rows in ascending order of key[] (radix_order, common.hpp). The order is unique unless
// two keys are equal (==, so -0 and +0 too); then the comparison sort of before decides, so equal
// keys keep the order (and the cells) they had.
void order_rows(const double* key, std::vector<std::size_t>& idx) {
  radix_order(key, idx);
  for (std::size_t r = 1; r < idx.size(); ++r)
    if (key[idx[r]] == key[idx[r - 1]]) {
      std::iota(idx.begin(), idx.end(), std::size_t(0));
      std::sort(idx.begin(), idx.end(), [&](std::size_t p, std::size_t q) { return key[p] < key[q]; });
      return;
    }
}

// order (if given, not on a periodic axis): the rows in ascending order, for the KL's lookup
std::vector<double> volumes_1d(const Samples& X, const Axis& a, std::vector<std::size_t>* order = nullptr) {
  const std::size_t n = std::size_t(X.rows());
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> v(n);
  if (a.kind == Axis::Kind::periodic) {
    const double L = a.length();
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) w[i] = numeric::wrap(X(Eigen::Index(i), 0), a.lo, L);
    order_rows(w.data(), idx);
    for (std::size_t r = 0; r < n; ++r) {
      const double prev = r == 0 ? w[idx[n - 1]] - L : w[idx[r - 1]];
      const double next = r + 1 == n ? w[idx[0]] + L : w[idx[r + 1]];
      v[idx[r]] = 0.5 * (next - prev);
    }
    return v;
  }
  order_rows(X.data(), idx);  // X has one column
  for (std::size_t r = 0; r < n; ++r) {
    const double x = X(Eigen::Index(idx[r]), 0);
    const double left = r == 0 ? a.lo : 0.5 * (x + X(Eigen::Index(idx[r - 1]), 0));
    const double right = r + 1 == n ? a.hi : 0.5 * (x + X(Eigen::Index(idx[r + 1]), 0));
    v[idx[r]] = right - left;
  }
  if (order) *order = std::move(idx);
  return v;
}

// Bounded box (no periodic axis): only the mirror images that clip a cell. A point's cell in the
// augmented set is its cell clipped to the box as soon as its OWN image across every face the
// cell would cross is present (inside the box no image is nearer than its original, and beyond a
// face the point's own image across it is nearer than the point), so images are added where the
// cell still crosses a face - a Voronoi vertex (circumcentre of an incident cell) beyond it, or an
// unbounded cell - until none does. Starts from the images of points within one mean spacing of
// each face; the cells come out as with all 2 d N images (to rounding; tested). This class is the
// bookkeeping of that loop, shared by the 2-D and the dD triangulations: image f = 2 j + side of
// row i is X_i reflected across face (j, lo/hi).
class ClipImages {
 public:
  ClipImages(const Samples& X, const Box& box) : X_(X), box_(box), have_(std::size_t(X.rows()), 0) {
    const int d = int(X.cols());
    double vol = 1;
    for (const Axis& a : box.axes) vol *= a.hi - a.lo;
    const double spacing = std::pow(vol / double(X.rows()), 1.0 / d);
    for (const Axis& a : box.axes) tol_.push_back(1e-12 * (a.hi - a.lo));
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      for (int f = 0; f < 2 * d; ++f) {
        const Axis& a = box.axes[std::size_t(f / 2)];
        const double dist = f % 2 ? a.hi - X(i, f / 2) : X(i, f / 2) - a.lo;
        if (dist < spacing) { need_.emplace_back(i, f); have_[std::size_t(i)] |= 1u << f; }
      }
  }
  int faces() const { return 2 * int(X_.cols()); }
  unsigned all() const { return (1u << faces()) - 1; }
  // the coordinates of image (i, f)
  void image(Eigen::Index i, int f, double* c) const {
    for (Eigen::Index j = 0; j < X_.cols(); ++j) c[j] = X_(i, j);
    const Axis& a = box_.axes[std::size_t(f / 2)];
    c[f / 2] = 2 * (f % 2 ? a.hi : a.lo) - c[f / 2];
  }
  // the faces a Voronoi vertex lies beyond (NaN: all of them)
  unsigned beyond(const double* c) const {
    unsigned b = 0;
    for (std::size_t j = 0; j < box_.dim(); ++j) {
      if (!(c[j] >= box_.axes[j].lo - tol_[j])) b |= 1u << (2 * j);
      if (!(c[j] <= box_.axes[j].hi + tol_[j])) b |= 1u << (2 * j + 1);
    }
    return b;
  }
  // original k's cell crosses `faces`: queue its images across those it lacks
  void request(long k, unsigned faces) {
    const unsigned add = faces & ~have_[std::size_t(k)];
    for (int f = 0; f < this->faces(); ++f)
      if (add >> f & 1) need_.emplace_back(Eigen::Index(k), f);
    have_[std::size_t(k)] |= add;
  }
  // the images queued (first call: the seeds), and the queue emptied
  std::vector<std::pair<Eigen::Index, int>> take() { return std::exchange(need_, {}); }
  int max_rounds() const { return faces() + 1; }

 private:
  const Samples& X_;
  const Box& box_;
  std::vector<unsigned> have_;  // bit f: image f is in the triangulation
  std::vector<double> tol_;
  std::vector<std::pair<Eigen::Index, int>> need_;
};

// 2-D: with a periodic axis all images (translations, then reflections); otherwise only the
// mirror images that clip a cell (ClipImages).
std::vector<double> volumes_2d(const Samples& X, const Box& box, bool all_images = false) {
  const Eigen::Index n = X.rows();
  bool periodic = all_images;
  for (const Axis& a : box.axes) periodic |= a.kind == Axis::Kind::periodic;
  std::vector<std::pair<K2::Point_2, long>> pts;
  DT2 dt;
  if (periodic) {
    const Samples A = augmented(X, box);
    pts.reserve(std::size_t(A.rows()));
    for (Eigen::Index r = 0; r < A.rows(); ++r) pts.emplace_back(K2::Point_2(A(r, 0), A(r, 1)), r < n ? long(r) : -1L);
    dt.insert(pts.begin(), pts.end());
  } else {
    ClipImages clip(X, box);
    auto image = [&](Eigen::Index i, int f) {
      double c[2];
      clip.image(i, f, c);
      return K2::Point_2(c[0], c[1]);
    };
    for (Eigen::Index i = 0; i < n; ++i) pts.emplace_back(K2::Point_2(X(i, 0), X(i, 1)), long(i));
    for (const auto& [i, f] : clip.take()) pts.emplace_back(image(i, f), -1L);
    dt.insert(pts.begin(), pts.end());
    for (int round = 0;; ++round) {
      if (round > clip.max_rounds()) throw EntropyError("Voronoi: clipping did not converge (internal error)");
      for (auto fc = dt.all_faces_begin(); fc != dt.all_faces_end(); ++fc) {
        unsigned beyond = clip.all();  // unbounded cell: every face
        if (!dt.is_infinite(fc)) {
          bool has_orig = false;
          for (int k = 0; k < 3; ++k) has_orig |= fc->vertex(k)->info() >= 0;
          if (!has_orig) continue;
          const K2::Point_2 c = dt.circumcenter(fc);
          const double cc[2] = {c.x(), c.y()};
          if (!(beyond = clip.beyond(cc))) continue;
        }
        for (int k = 0; k < 3; ++k) {
          const auto vh = fc->vertex(k);
          if (!dt.is_infinite(vh) && vh->info() >= 0) clip.request(vh->info(), beyond);
        }
      }
      const auto need = clip.take();
      if (need.empty()) break;
      for (const auto& [i, f] : need) dt.insert(image(i, f))->info() = -1L;
    }
  }
  std::vector<double> v(std::size_t(n), -1);
  for (auto vh = dt.finite_vertices_begin(); vh != dt.finite_vertices_end(); ++vh) {
    const long i = vh->info();
    if (i < 0) continue;
    auto fc = dt.incident_faces(vh), done = fc;
    std::vector<K2::Point_2> poly;
    do {
      if (dt.is_infinite(fc)) throw EntropyError("Voronoi: unbounded cell of an original point (internal error)");
      poly.push_back(dt.circumcenter(fc));
    } while (++fc != done);
    double area = 0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const auto& p = poly[k];
      const auto& q = poly[(k + 1) % poly.size()];
      area += p.x() * q.y() - q.x() * p.y();
    }
    v[std::size_t(i)] = 0.5 * std::fabs(area);
  }
  for (double x : v)
    if (!(x > 0)) throw EntropyError("Voronoi: a point has no cell (duplicate after mirroring?)");
  return v;
}

// Cell volumes in D = 3, 4 dimensions: CGAL::Delaunay_triangulation with a static dimension,
// then per full cell the circumcentres of all its faces (each shared by many flags, computed
// once, in fixed-size arithmetic), then the signed flag sum (v, {v,v1}, ..., cell) for each
// original vertex. Circumcentres: full cell by the square system (p_i - p_0) . c = |p_i - p_0|^2/2
// (LU, partial pivoting); a face of m + 1 vertices within its affine hull by the QR factors of
// A = [p_i - p_0] (c - p_0 = Q R^-T rhs), never the Gram matrix A^T A, which squares the
// condition number of the flat faces that mirror images make near the box faces.
// (the kernel: Epick_d behind a floating-point filter, the same exact signs; voronoi_kernel.hpp)
template <int D>
struct Del {
  using K = detail::FilteredEpick<D>;
  using Vb = CGAL::Triangulation_vertex<K, long>;
  using Cb = CGAL::Triangulation_full_cell<K>;
  using Tds = CGAL::Triangulation_data_structure<CGAL::Dimension_tag<D>, Vb, Cb>;
  using DT = CGAL::Delaunay_triangulation<K, Tds>;
  using Vec = Eigen::Matrix<double, D, 1>;
  using Point = typename K::Point_d;
  static Point point(const double* c) { return Point(c, c + D); }
  static Vec vec(const Point& p) {
    Vec v;
    int j = 0;
    for (auto it = p.cartesian_begin(); j < D; ++it, ++j) v(j) = *it;
    return v;
  }
  // circumcentre of a full cell (square system, LU)
  static Vec centre(const std::array<Vec, D + 1>& P) {
    Eigen::Matrix<double, D, D> M;
    Vec rhs;
    for (int c = 0; c < D; ++c) {
      M.row(c) = (P[std::size_t(c + 1)] - P[0]).transpose();
      rhs(c) = 0.5 * M.row(c).squaredNorm();
    }
    return P[0] + M.partialPivLu().solve(rhs);
  }
};

// vertex data = the original row (images: -1), by a sorted lookup of the originals' coordinates
template <int D>
void assign_owners(typename Del<D>::DT& dt, const Samples& X) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(X.rows()));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    for (int j = 0; j < D; ++j)
      if (X(a, j) != X(b, j)) return X(a, j) < X(b, j);
    return false;
  });
  for (auto vh = dt.finite_vertices_begin(); vh != dt.finite_vertices_end(); ++vh) {
    const typename Del<D>::Vec c = Del<D>::vec(vh->point());
    auto it = std::lower_bound(order.begin(), order.end(), c, [&](Eigen::Index a, const typename Del<D>::Vec& q) {
      for (int k = 0; k < D; ++k)
        if (X(a, k) != q(k)) return X(a, k) < q(k);
      return false;
    });
    bool hit = it != order.end();
    for (int k = 0; hit && k < D; ++k) hit = X(*it, k) == c(k);
    vh->data() = hit ? long(*it) : -1L;
  }
}

// The D! orders of the D other vertices of a full cell (positions 0..D-1), in the lexicographic
// order of std::next_permutation, each with its parity (odd: an odd number of inversions)
template <int D>
const std::vector<std::pair<std::array<int, D>, bool>>& flag_orders() {
  static const auto orders = [] {
    std::vector<std::pair<std::array<int, D>, bool>> o;
    std::array<int, D> p;
    std::iota(p.begin(), p.end(), 0);
    do {
      int inv = 0;
      for (int a = 0; a < D; ++a)
        for (int b = a + 1; b < D; ++b) inv += p[std::size_t(a)] > p[std::size_t(b)];
      o.emplace_back(p, inv % 2 == 1);
    } while (std::next_permutation(p.begin(), p.end()));
    return o;
  }();
  return orders;
}

template <int D>
std::vector<double> flag_volumes(const typename Del<D>::DT& dt, Eigen::Index n) {
  using Vec = typename Del<D>::Vec;
  constexpr int NV = D + 1, NS = 1 << NV;
  std::vector<double> v(std::size_t(n), 0.0);
  double fact = 1;
  for (int j = 2; j <= D; ++j) fact *= j;
  const auto orient = dt.geom_traits().orientation_d_object();
  std::array<Vec, NV> P;
  std::array<long, NV> own;
  std::array<Vec, NS> cc;  // circumcentre of the face with vertex set mask (size >= 2)
  for (auto ch = dt.finite_full_cells_begin(); ch != dt.finite_full_cells_end(); ++ch) {
    bool has_orig = false;
    for (int k = 0; k < NV; ++k) {
      const auto vh = ch->vertex(k);
      own[std::size_t(k)] = vh->data();
      has_orig |= own[std::size_t(k)] >= 0;
      P[std::size_t(k)] = Del<D>::vec(vh->point());
    }
    if (!has_orig) continue;
    int orig_mask = 0;
    for (int k = 0; k < NV; ++k)
      if (own[std::size_t(k)] >= 0) orig_mask |= 1 << k;
    for (int mask = 1; mask < NS; ++mask) {
      if (!(mask & orig_mask)) continue;  // faces of flags start at an original vertex
      int idx[NV], m = 0;
      for (int k = 0; k < NV; ++k)
        if (mask >> k & 1) idx[m++] = k;
      if (m < 2) continue;
      const Vec& p0 = P[std::size_t(idx[0])];
      if (m == 2) { cc[std::size_t(mask)] = 0.5 * (p0 + P[std::size_t(idx[1])]); continue; }
      if (m == NV) { cc[std::size_t(mask)] = Del<D>::centre(P); continue; }
      // face of m - 1 < D edges a_c = p_c - p_0: orthonormal basis e by modified Gram-Schmidt
      // (A = E R), then R^T y = rhs, c - p0 = E y (the QR route, in fixed-size loops)
      Vec e[D];
      double R[D][D] = {}, rhs[D];
      for (int c = 1; c < m; ++c) {
        Vec a = P[std::size_t(idx[c])] - p0;
        rhs[c - 1] = 0.5 * a.squaredNorm();
        for (int k = 0; k < c - 1; ++k) {
          R[k][c - 1] = e[k].dot(a);
          a -= R[k][c - 1] * e[k];
        }
        R[c - 1][c - 1] = a.norm();
        e[c - 1] = a / R[c - 1][c - 1];
      }
      double y[D];
      Vec c0 = p0;
      for (int k = 0; k < m - 1; ++k) {  // forward substitution with R^T (lower triangular)
        double t = rhs[k];
        for (int l = 0; l < k; ++l) t -= R[l][k] * y[l];
        y[k] = t / R[k][k];
        c0 += y[k] * e[k];
      }
      cc[std::size_t(mask)] = c0;
    }
    // orientation of (P_0..P_D), exact (filtered); moving vertex k to the front takes k swaps
    std::array<typename Del<D>::Point, NV> cp;
    for (int k = 0; k < NV; ++k) cp[std::size_t(k)] = ch->vertex(k)->point();
    const int sigma0 = orient(cp.begin(), cp.end()) == CGAL::POSITIVE ? 1 : -1;
    for (int k = 0; k < NV; ++k) {
      if (own[std::size_t(k)] < 0) continue;
      int others[D];
      for (int m = 0, c = 0; m < NV; ++m)
        if (m != k) others[c++] = m;
      const int base = (k % 2 ? -sigma0 : sigma0);
      // the dual edges cc - P_k of the faces through k, each subtracted once for the D! flags
      std::array<Vec, NS> edge;
      for (int mask = 1; mask < NS; ++mask)
        if ((mask >> k & 1) && mask != 1 << k) edge[std::size_t(mask)] = cc[std::size_t(mask)] - P[std::size_t(k)];
      double sum = 0;
      for (const auto& [order, odd] : flag_orders<D>()) {  // the others' orders, lexicographic
        Eigen::Matrix<double, D, D> Dual;
        int mask = 1 << k;
        for (int s2 = 0; s2 < D; ++s2) {
          mask |= 1 << others[order[std::size_t(s2)]];
          Dual.col(s2) = edge[std::size_t(mask)];
        }
        sum += (odd ? -base : base) * Dual.determinant();
      }
      v[std::size_t(own[std::size_t(k)])] += sum / fact;
    }
  }
  for (double x : v)
    if (!(x > 0)) throw EntropyError("Voronoi: non-positive cell volume (degenerate triangulation)");
  return v;
}

// All mirror images (the augmented set A, originals first): any box, periodic axes included.
template <int D>
std::vector<double> volumes_all_images(const Samples& X, const Samples& A) {
  std::vector<typename Del<D>::Point> pts;
  pts.reserve(std::size_t(A.rows()));
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    double c[D];
    for (int j = 0; j < D; ++j) c[j] = A(r, j);
    pts.push_back(Del<D>::point(c));
  }
  typename Del<D>::DT dt(D);
  dt.insert(pts.begin(), pts.end());
  assign_owners<D>(dt, X);
  return flag_volumes<D>(dt, X.rows());
}

// Bounded box (no periodic axis): only the mirror images that clip a cell (ClipImages).
template <int D>
std::vector<double> volumes_selective(const Samples& X, const Box& box) {
  using Vec = typename Del<D>::Vec;
  const Eigen::Index n = X.rows();
  ClipImages clip(X, box);
  auto image = [&](Eigen::Index i, int f) {
    double c[D];
    clip.image(i, f, c);
    return Del<D>::point(c);
  };
  std::vector<typename Del<D>::Point> pts;
  pts.reserve(std::size_t(n) * 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    double c[D];
    for (int j = 0; j < D; ++j) c[j] = X(i, j);
    pts.push_back(Del<D>::point(c));
  }
  for (const auto& [i, f] : clip.take()) pts.push_back(image(i, f));
  typename Del<D>::DT dt(D);
  dt.insert(pts.begin(), pts.end());
  assign_owners<D>(dt, X);
  for (int round = 0; round <= clip.max_rounds(); ++round) {
    std::array<Vec, D + 1> P;
    for (auto ch = dt.full_cells_begin(); ch != dt.full_cells_end(); ++ch) {
      bool infinite = false, has_orig = false;
      for (int k = 0; k <= D; ++k) {
        const auto vh = ch->vertex(k);
        if (dt.is_infinite(vh)) { infinite = true; continue; }
        has_orig |= vh->data() >= 0;
      }
      if (!has_orig) continue;
      unsigned beyond = clip.all();  // unbounded cell: every face
      if (!infinite) {
        for (int k = 0; k <= D; ++k) P[std::size_t(k)] = Del<D>::vec(ch->vertex(k)->point());
        const Vec c = Del<D>::centre(P);
        if (!(beyond = clip.beyond(c.data()))) continue;
      }
      for (int k = 0; k <= D; ++k) {
        const auto vh = ch->vertex(k);
        if (!dt.is_infinite(vh) && vh->data() >= 0) clip.request(vh->data(), beyond);
      }
    }
    const auto need = clip.take();
    if (need.empty()) return flag_volumes<D>(dt, n);
    for (const auto& [i, f] : need) dt.insert(image(i, f))->data() = -1;
  }
  throw EntropyError("Voronoi: clipping did not converge (internal error)");
}

std::vector<double> volumes_dd(const Samples& X, const Box& box) {
  bool periodic = false;
  for (const Axis& a : box.axes) periodic |= a.kind == Axis::Kind::periodic;
  if (!periodic) {
    if (X.cols() == 3) return volumes_selective<3>(X, box);
    if (X.cols() == 4) return volumes_selective<4>(X, box);
  }
  const Samples A = augmented(X, box);
  if (X.cols() == 3) return volumes_all_images<3>(X, A);
  if (X.cols() == 4) return volumes_all_images<4>(X, A);
  throw EntropyError("Voronoi volumes: dimension " + std::to_string(X.cols()) + " not supported (1-4)");
}

}  // namespace

std::vector<double> detail::voronoi_volumes_all_images(const Samples& X, const Box& box) {
  if (X.cols() == 2) return volumes_2d(X, box, true);
  const Samples A = augmented(X, box);
  if (X.cols() == 3) return volumes_all_images<3>(X, A);
  if (X.cols() == 4) return volumes_all_images<4>(X, A);
  throw EntropyError("voronoi_volumes_all_images: d = 2, 3 or 4 only");
}

namespace {

void check_inside(const Samples& X, const Box& box, const char* who) {
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (std::size_t j = 0; j < box.dim(); ++j) {
      const Axis& a = box.axes[j];
      if (a.kind == Axis::Kind::periodic) continue;
      const double x = X(i, Eigen::Index(j));
      if (!(x > a.lo && x < a.hi)) {
        std::ostringstream m;
        m << who << ": value " << x << " (row " << i << ", column " << j << ") is "
          << (x == a.lo || x == a.hi ? "on the face of" : "outside") << " the box [" << a.lo << ", " << a.hi
          << "]; the Voronoi clipping needs points strictly inside";
        throw EntropyError(m.str());
      }
    }
}

std::vector<double> volumes_scaled(const Samples& Z, const Box& zbox) {
  if (Z.cols() == 1) return volumes_1d(Z, zbox.axes[0]);
  // d >= 2: the last results are kept, since H and H^cs of one sample usually map p the same
  // way (p's map; q^cs only widens its ranges) and would triangulate the same points twice. In 2-D,
  // where the CIs run, enough are kept for an estimate's CI: the KL replicate r's p subsample is
  // the entropy replicate r + 1's (seeds seed + 1 + r and seed + (r + 1)), so its cells are found
  // among the 20 entropy replicates' (and the KL replicates' q^cs cells) before they leave the
  // memo. A hit needs the same points and box, compared exactly.
  struct Memo { Samples Z; std::vector<double> lo, hi; std::vector<int> kind; std::vector<double> v; };
  static thread_local std::vector<Memo> memo;
  const std::size_t keep = Z.cols() == 2 ? 64 : 3;
  std::vector<double> lo, hi;
  std::vector<int> kind;
  for (const Axis& a : zbox.axes) { lo.push_back(a.lo); hi.push_back(a.hi); kind.push_back(int(a.kind)); }
  for (const Memo& m : memo)
    if (m.Z.rows() == Z.rows() && m.Z.cols() == Z.cols() && m.lo == lo && m.hi == hi && m.kind == kind && m.Z == Z)
      return m.v;
  std::vector<double> v = Z.cols() == 2 ? volumes_2d(Z, zbox) : volumes_dd(Z, zbox);
  while (memo.size() >= keep) memo.erase(memo.begin());
  memo.push_back({Z, lo, hi, kind, v});
  return v;
}

void prepare_checks(const Samples& X, const Box& box, const char* who, bool rows_distinct = false) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError(std::string(who) + ": box and sample dimensions differ");
  check_finite(X, who, std::size_t(X.cols()) + 2);
  refuse_integer(X, who);
  refuse_degenerate(X, who, rows_distinct);
}

}  // namespace

VoronoiConstants voronoi_constants(int d) {
  VoronoiConstants c;
  switch (d) {
    case 1: c.C = std::log(2.0) - digamma(2); c.B = digamma(3) - std::log(2.0); break;
    // Monte Carlo, unit torus (tests/bench/entropy_voronoi_constants, see ESTIMATORS.md)
    case 2: c.C = VORONOI_C2; c.C_se = VORONOI_C2_SE; c.B = VORONOI_B2; c.B_se = VORONOI_B2_SE; break;
    case 3: c.C = VORONOI_C3; c.C_se = VORONOI_C3_SE; c.B = VORONOI_B3; c.B_se = VORONOI_B3_SE; break;
    case 4: c.C = VORONOI_C4; c.C_se = VORONOI_C4_SE; c.B = VORONOI_B4; c.B_se = VORONOI_B4_SE; break;
    default: throw EntropyError("Voronoi estimator: constants known for d = 1..4 only");
  }
  return c;
}

std::vector<double> voronoi_volumes(const Samples& X, const Box& box) {
  prepare_checks(X, box, "Voronoi volumes");
  if (!box.finite()) throw EntropyError("Voronoi volumes: the box must be finite (use voronoi_box)");
  check_inside(X, box, "Voronoi volumes");
  return volumes_scaled(X, box);
}

namespace {

// Open axes are mapped onto (0, 1) by a CDF of the whitened coordinate, y = F(z): a smooth
// bijection, so h(X) = h(Y) + ln|det L| - E sum_open ln F'(z_j) (the Jacobian, averaged over the
// sample exactly) and KL is invariant (p's map applied to both).  Then every axis has a bounded
// box and the clipped cells do not absorb the empty space around an unbounded sample (with the
// data's bounding box the 3-D Gaussian bias was +0.2 nats at N = 1000).  F = normal CDF unless a
// whitened |z| >= 8 (heavy tails), then the Cauchy CDF 1/2 + atan(z)/pi (never rounds to 0 or 1).
// The map of a sample onto the box, built from one sample (ranges may include a second one) and
// applicable to any other: whitening, then per axis the CDF / half-bounded transform.
struct BoxMap {
  Whitening w;
  Box box;               // in mapped coordinates (every axis finite)
  enum class T { none, normal, cauchy, half_exp, half_cauchy };
  struct AxisMap { T t = T::none; bool from_lo = true; double end = 0, sc = 1; };
  std::vector<AxisMap> ax;
  std::string map;
};

BoxMap build_map(const Samples& X, const Samples* Y, const Box& box, const char* who) {
  const Eigen::Index d = X.cols();
  bool all_open = true;
  for (const auto& a : box.axes) all_open &= a.kind == Axis::Kind::open;
  BoxMap bm;
  bm.w = whitening(X, all_open, who);
  const Samples Z = bm.w.apply(X);
  Samples ZY;
  if (Y) ZY = bm.w.apply(*Y);
  bm.box = box;
  bm.ax.assign(std::size_t(d), {});
  double zmax = 0;
  for (Eigen::Index j = 0; j < d; ++j) {
    Axis& a = bm.box.axes[std::size_t(j)];
    if (a.kind != Axis::Kind::open) {
      const double sj = bm.w.L(j, j);
      a.lo = (a.lo - bm.w.mean(j)) / sj;
      a.hi = (a.hi - bm.w.mean(j)) / sj;
    }
    if (a.kind == Axis::Kind::bounded) {
      // a bounded end farther from the data than the data's own range is not a support edge the
      // sample resolves (e.g. Omega = [0, 20] for void ratios in [0.1, 2]): clipping there lets the
      // outer cells absorb the empty slab, so that end is treated as unbounded (mapped below)
      double mn = Z.col(j).minCoeff(), mx = Z.col(j).maxCoeff();
      if (Y) { mn = std::min(mn, ZY.col(j).minCoeff()); mx = std::max(mx, ZY.col(j).maxCoeff()); }
      const bool far_lo = a.lo < mn - (mx - mn), far_hi = a.hi > mx + (mx - mn);
      if (far_lo && far_hi) a = Axis{};  // open
      else if (far_lo) a.lo = -INFINITY;
      else if (far_hi) a.hi = INFINITY;
    }
    if (a.kind == Axis::Kind::open) {
      zmax = std::max(zmax, Z.col(j).cwiseAbs().maxCoeff());
      if (Y) zmax = std::max(zmax, ZY.col(j).cwiseAbs().maxCoeff());
    }
  }
  const bool cauchy = zmax >= 8;
  bm.map = cauchy ? "Cauchy CDF" : "normal CDF";
  for (Eigen::Index j = 0; j < d; ++j) {
    Axis& a = bm.box.axes[std::size_t(j)];
    if (a.kind != Axis::Kind::open) continue;
    bm.ax[std::size_t(j)].t = cauchy ? BoxMap::T::cauchy : BoxMap::T::normal;
    a = {0, 1, Axis::Kind::bounded};
  }
  // half-bounded axes ([lo, inf) e.g. void ratio >= 0, or (-inf, hi]): t = distance from the finite
  // end / its sample mean, y = 1 - e^{-t} (exponential CDF; half-Cauchy 2/pi atan t if some t >= 30),
  // so the finite end stays a face (y = 0) where the mirror clipping is exact.
  for (Eigen::Index j = 0; j < d; ++j) {
    Axis& a = bm.box.axes[std::size_t(j)];
    if (a.kind != Axis::Kind::bounded || (std::isfinite(a.lo) && std::isfinite(a.hi))) continue;
    if (!std::isfinite(a.lo) && !std::isfinite(a.hi)) { a.kind = Axis::Kind::open; continue; }
    BoxMap::AxisMap& m = bm.ax[std::size_t(j)];
    m.from_lo = std::isfinite(a.lo);
    m.end = m.from_lo ? a.lo : a.hi;
    auto dist = [&](double z) { return m.from_lo ? z - m.end : m.end - z; };
    double sc = 0, tmax = 0;
    for (Eigen::Index i = 0; i < Z.rows(); ++i) sc += dist(Z(i, j));
    sc /= double(Z.rows());
    if (!(sc > 0)) throw EntropyError(std::string(who) + ": all values on the finite bound of a half-bounded axis");
    for (Eigen::Index i = 0; i < Z.rows(); ++i) tmax = std::max(tmax, dist(Z(i, j)) / sc);
    if (Y) for (Eigen::Index i = 0; i < ZY.rows(); ++i) tmax = std::max(tmax, dist(ZY(i, j)) / sc);
    const bool hc = tmax >= 30;
    m.sc = sc;
    m.t = hc ? BoxMap::T::half_cauchy : BoxMap::T::half_exp;
    a = {0, 1, Axis::Kind::bounded};
    bm.map += hc ? "; half-Cauchy CDF on half-bounded axes" : "; exponential CDF on half-bounded axes";
  }
  return bm;
}

// S mapped by bm; log_jac (if given) = (1/N) sum_i ln|dy/dx|(s_i). *valid (if given) is false when
// S has a value the map was not built for (|z| >= 8 under the normal CDF, t >= 30 under the
// exponential one, or a mapped value on a face): the map of S itself would differ.
Samples apply_map(const BoxMap& bm, const Samples& S, double* log_jac, bool* valid) {
  Samples Z = bm.w.apply(S);
  double lj = 0;
  bool ok = true;
  for (Eigen::Index j = 0; j < Z.cols(); ++j) {
    const BoxMap::AxisMap& m = bm.ax[std::size_t(j)];
    for (Eigen::Index i = 0; i < Z.rows(); ++i) {
      const double z = Z(i, j);
      switch (m.t) {
        case BoxMap::T::none: break;
        case BoxMap::T::normal:
          ok &= std::abs(z) < 8;
          lj += -0.5 * z * z - 0.5 * std::log(2 * M_PI);
          Z(i, j) = 0.5 * std::erfc(-z / std::sqrt(2.0));
          break;
        case BoxMap::T::cauchy:
          lj += -std::log(M_PI) - std::log1p(z * z);
          Z(i, j) = 0.5 + std::atan(z) / M_PI;
          break;
        case BoxMap::T::half_exp: case BoxMap::T::half_cauchy: {
          const double t = (m.from_lo ? z - m.end : m.end - z) / m.sc;
          const bool hc = m.t == BoxMap::T::half_cauchy;
          ok &= hc || t < 30;
          lj += (hc ? std::log(2 / M_PI) - std::log1p(t * t) : -t) - std::log(m.sc);
          Z(i, j) = hc ? 2 / M_PI * std::atan(t) : -std::expm1(-t);
          break;
        }
      }
      if (m.t != BoxMap::T::none) ok &= Z(i, j) > 0 && Z(i, j) < 1;
    }
  }
  if (log_jac) *log_jac = lj / double(S.rows()) - bm.w.log_det;
  if (valid) *valid = ok;
  return Z;
}

// Open axes are mapped onto (0, 1) by a CDF of the whitened coordinate, y = F(z): a smooth
// bijection, so h(X) = h(Y) + ln|det L| - E sum_open ln F'(z_j) (the Jacobian, averaged over the
// sample exactly) and KL is invariant (p's map applied to both).  Then every axis has a bounded
// box and the clipped cells do not absorb the empty space around an unbounded sample (with the
// data's bounding box the 3-D Gaussian bias was +0.2 nats at N = 1000).  F = normal CDF unless a
// whitened |z| >= 8 (heavy tails), then the Cauchy CDF 1/2 + atan(z)/pi (never rounds to 0 or 1).
struct Mapped {
  Samples Z, ZY;
  Box box;
  double log_jac_p = 0;  // (1/N) sum_i ln|dy/dx|(x_i)
  std::string map;
};

Mapped map_to_box(const Samples& X, const Samples* Y, const Box& box, const char* who) {
  const BoxMap bm = build_map(X, Y, box, who);
  Mapped m;
  m.Z = apply_map(bm, X, &m.log_jac_p, nullptr);
  if (Y) m.ZY = apply_map(bm, *Y, nullptr, nullptr);
  m.box = bm.box;
  m.map = bm.map;
  return m;
}

void check_constrained_inside(const Samples& X, const Box& box, const char* who) {
  Box b = box;
  for (auto& a : b.axes)
    if (a.kind == Axis::Kind::open) { a.lo = -INFINITY; a.hi = INFINITY; }
  for (auto& a : b.axes)
    if (a.kind == Axis::Kind::periodic && !(std::isfinite(a.lo) && std::isfinite(a.hi)))
      throw EntropyError(std::string(who) + ": a periodic axis needs finite lo and hi");
  check_inside(X, b, who);
}

}  // namespace

VoronoiResult voronoi_entropy(const Samples& X, const Box& box, bool rows_distinct) {
  const char* who = "Voronoi entropy";
  prepare_checks(X, box, who, rows_distinct);
  const int d = int(X.cols());
  const VoronoiConstants k = voronoi_constants(d);
  check_constrained_inside(X, box, who);
  VoronoiResult r;
  r.n = std::size_t(X.rows());
  const Mapped m = map_to_box(X, nullptr, box, who);
  r.box = m.box;
  r.map = m.map;
  const std::vector<double> v = volumes_scaled(m.Z, m.box);
  double s = 0;
  for (double x : v) s += std::log(double(r.n) * x);
  r.raw_mean_log = s / double(r.n);
  r.value = r.raw_mean_log + k.C - m.log_jac_p;
  return r;
}

namespace {
// q's points with copies across periodic axes (the cell containing a p point is that of its
// nearest q point, wrapped), their owners, and the nearest-point search over them: a kd-tree, or in
// 1-D the sorted values (a binary search; a kd-tree there cost more than the whole KL else). The
// sorted search answers only where the nearest point is unique, which is then the kd-tree's answer
// too; where several are at the same (rounded) distance the kd-tree decides, as before.
struct QLookup {
  Samples QA;
  std::vector<std::size_t> owner;
  // order: ZY's rows in ascending order when known (1-D, no periodic axis: volumes_1d's), else sorted here
  QLookup(const Samples& ZY, const Box& box, const std::vector<std::size_t>* order = nullptr)
      : QA(ZY), owner(std::size_t(ZY.rows())) {
    std::iota(owner.begin(), owner.end(), 0);
    for (std::size_t j = 0; j < box.dim(); ++j)
      if (box.axes[j].kind == Axis::Kind::periodic) {
        const double L = box.axes[j].length();
        Samples B(QA.rows() * 3, QA.cols());
        B << QA, QA, QA;
        B.block(QA.rows(), Eigen::Index(j), QA.rows(), 1).array() += L;
        B.block(2 * QA.rows(), Eigen::Index(j), QA.rows(), 1).array() -= L;
        std::vector<std::size_t> o = owner;
        o.insert(o.end(), owner.begin(), owner.end());
        o.insert(o.end(), owner.begin(), owner.end());
        QA = B; owner = o;
      }
    if (QA.cols() != 1) { tree_ = std::make_unique<detail::KdTree>(QA); return; }
    if (order && QA.rows() == ZY.rows()) {
      for (std::size_t r : *order) { value_.push_back(QA(Eigen::Index(r), 0)); row_.push_back(std::uint32_t(r)); }
      return;
    }
    std::vector<std::pair<double, std::uint32_t>> kv(std::size_t(QA.rows()));
    for (Eigen::Index r = 0; r < QA.rows(); ++r) kv[std::size_t(r)] = {QA(r, 0), std::uint32_t(r)};
    std::sort(kv.begin(), kv.end());
    for (const auto& [v, r] : kv) { value_.push_back(v); row_.push_back(r); }
  }
  // the nearest row of QA to z (idx) and its squared distance, computed as the kd-tree does
  void nearest(const double* z, std::uint32_t& idx, double& d2) const {
    if (!value_.empty()) {
      const std::ptrdiff_t n = std::ptrdiff_t(value_.size());
      const std::ptrdiff_t r = std::lower_bound(value_.begin(), value_.end(), z[0]) - value_.begin();
      auto dist = [&](std::ptrdiff_t t) {
        if (t < 0 || t >= n) return double(INFINITY);
        const double diff = z[0] - value_[std::size_t(t)];
        return diff * diff;
      };
      const double best = std::min(dist(r - 1), dist(r));
      int at_best = 0;
      for (std::ptrdiff_t t = r - 2; t <= r + 1; ++t) at_best += dist(t) == best;
      if (at_best == 1 && std::isfinite(best)) {  // farther values are no nearer (rounding is monotone)
        idx = row_[std::size_t(dist(r - 1) == best ? r - 1 : r)];
        d2 = best;
        return;
      }
      if (!tree_) tree_ = std::make_unique<detail::KdTree>(QA);
    }
    tree_->knn(z, 1, &idx, &d2);
  }

 private:
  std::vector<double> value_;          // 1-D: QA's values, ascending
  std::vector<std::uint32_t> row_;     // and their rows
  mutable std::unique_ptr<detail::KdTree> tree_;  // d >= 2; in 1-D built on the first tie
};

// KL from the mapped p (Z, its cells vp) and q (cells vq, lookup), in the same coordinates
void kl_terms(VoronoiResult& r, const Samples& Z, const Box& box, const std::vector<double>& vp,
              const std::vector<double>& vq, const QLookup& ql, std::size_t m0, const VoronoiConstants& k) {
  double cross = 0, self = 0;
  std::uint32_t idx;
  double d2;
  for (Eigen::Index i = 0; i < Z.rows(); ++i) {
    Eigen::VectorXd z = Z.row(i).transpose();
    for (std::size_t j = 0; j < box.dim(); ++j)
      if (box.axes[j].kind == Axis::Kind::periodic) {
        const auto& a = box.axes[j];
        const double v = z(Eigen::Index(j));
        if (v < a.lo || v >= a.hi)  // wrap only outside: keeps exact coincidences with q points
          z(Eigen::Index(j)) = numeric::wrap(v, a.lo, a.length());
      }
    ql.nearest(z.data(), idx, d2);
    // a p point that IS a q point (p pooled into q^cs) sits in a typical, not a size-biased, cell
    if (d2 == 0) { cross += std::log(double(m0) * vq[ql.owner[idx]]) + k.C; ++r.coincident; }
    else cross += std::log(double(m0) * vq[ql.owner[idx]]) - k.B;
    self += std::log(double(r.n) * vp[std::size_t(i)]);
  }
  r.raw_mean_log = self / double(r.n);
  r.value = cross / double(r.n) - (r.raw_mean_log + k.C);
}
}  // namespace

VoronoiResult voronoi_kl(const Samples& X, const Samples& Y, const Box& box, bool rows_distinct) {
  const char* who = "Voronoi KL";
  if (X.cols() != Y.cols()) throw EntropyError("Voronoi KL: p and q have different dimensions");
  prepare_checks(X, box, who, rows_distinct);
  prepare_checks(Y, box, "Voronoi KL reference q", rows_distinct);
  const int d = int(X.cols());
  const VoronoiConstants k = voronoi_constants(d);
  check_constrained_inside(X, box, who);
  check_constrained_inside(Y, box, "Voronoi KL reference q");
  VoronoiResult r;
  r.n = std::size_t(X.rows());
  const Mapped mp = map_to_box(X, &Y, box, who);  // p's map for both (KL is invariant)
  r.box = mp.box;
  r.map = mp.map;
  const std::vector<double> vp = volumes_scaled(mp.Z, mp.box);
  if (d == 1 && mp.box.axes[0].kind != Axis::Kind::periodic) {  // q's order from its cells, for the lookup
    std::vector<std::size_t> order;
    const std::vector<double> vq = volumes_1d(mp.ZY, mp.box.axes[0], &order);
    kl_terms(r, mp.Z, mp.box, vp, vq, QLookup(mp.ZY, mp.box, &order), std::size_t(Y.rows()), k);
    return r;
  }
  const std::vector<double> vq = volumes_scaled(mp.ZY, mp.box);
  kl_terms(r, mp.Z, mp.box, vp, vq, QLookup(mp.ZY, mp.box), std::size_t(Y.rows()), k);
  return r;
}

struct VoronoiReference {
  BoxMap map;
  Box box;  // the box as given
  std::vector<double> vq;
  std::unique_ptr<QLookup> lookup;
  std::size_t m0 = 0;
  int d = 0;
};

std::shared_ptr<const VoronoiReference> voronoi_reference(const Samples& Y, const Box& box) {
  const char* who = "Voronoi KL reference q";
  prepare_checks(Y, box, who);
  voronoi_constants(int(Y.cols()));
  check_constrained_inside(Y, box, who);
  auto ref = std::make_shared<VoronoiReference>();
  ref->map = build_map(Y, nullptr, box, who);
  ref->box = box;
  ref->d = int(Y.cols());
  ref->m0 = std::size_t(Y.rows());
  const Samples ZY = apply_map(ref->map, Y, nullptr, nullptr);
  ref->vq = volumes_scaled(ZY, ref->map.box);
  ref->lookup = std::make_unique<QLookup>(ZY, ref->map.box);
  return ref;
}

VoronoiResult voronoi_kl(const Samples& X, const Samples& Y, const VoronoiReference& q) {
  const char* who = "Voronoi KL";
  if (int(X.cols()) != q.d) throw EntropyError("Voronoi KL: p and q have different dimensions");
  prepare_checks(X, q.box, who);
  check_constrained_inside(X, q.box, who);
  bool valid = true;
  const Samples Z = apply_map(q.map, X, nullptr, &valid);
  if (!valid) return voronoi_kl(X, Y, q.box);  // p reaches where q's map was not built for
  VoronoiResult r;
  r.n = std::size_t(X.rows());
  r.box = q.map.box;
  r.map = q.map.map + " (of q^cs)";
  kl_terms(r, Z, q.map.box, volumes_scaled(Z, q.map.box), q.vq, *q.lookup, q.m0, voronoi_constants(q.d));
  return r;
}

}  // namespace gran::entropy

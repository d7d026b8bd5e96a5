#include "entropy/voronoi.hpp"

#include "entropy/kdtree.hpp"

#include <CGAL/Delaunay_triangulation.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Epick_d.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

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

using KD = CGAL::Epick_d<CGAL::Dynamic_dimension_tag>;
using VbD = CGAL::Triangulation_vertex<KD, long>;
using CbD = CGAL::Triangulation_full_cell<KD>;
using TdsD = CGAL::Triangulation_data_structure<CGAL::Dynamic_dimension_tag, VbD, CbD>;
using DTD = CGAL::Delaunay_triangulation<KD, TdsD>;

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

std::vector<double> volumes_1d(const Samples& X, const Axis& a) {
  const std::size_t n = std::size_t(X.rows());
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> v(n);
  if (a.kind == Axis::Kind::periodic) {
    const double L = a.length();
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) w[i] = a.lo + std::fmod(std::fmod(X(Eigen::Index(i), 0) - a.lo, L) + L, L);
    std::sort(idx.begin(), idx.end(), [&](std::size_t p, std::size_t q) { return w[p] < w[q]; });
    for (std::size_t r = 0; r < n; ++r) {
      const double prev = r == 0 ? w[idx[n - 1]] - L : w[idx[r - 1]];
      const double next = r + 1 == n ? w[idx[0]] + L : w[idx[r + 1]];
      v[idx[r]] = 0.5 * (next - prev);
    }
    return v;
  }
  std::sort(idx.begin(), idx.end(), [&](std::size_t p, std::size_t q) { return X(Eigen::Index(p), 0) < X(Eigen::Index(q), 0); });
  for (std::size_t r = 0; r < n; ++r) {
    const double x = X(Eigen::Index(idx[r]), 0);
    const double left = r == 0 ? a.lo : 0.5 * (x + X(Eigen::Index(idx[r - 1]), 0));
    const double right = r + 1 == n ? a.hi : 0.5 * (x + X(Eigen::Index(idx[r + 1]), 0));
    v[idx[r]] = right - left;
  }
  return v;
}

std::vector<double> volumes_2d(const Samples& X, const Box& box) {
  const Samples A = augmented(X, box);
  const Eigen::Index n = X.rows();
  std::vector<std::pair<K2::Point_2, long>> pts;
  pts.reserve(std::size_t(A.rows()));
  for (Eigen::Index r = 0; r < A.rows(); ++r) pts.emplace_back(K2::Point_2(A(r, 0), A(r, 1)), r < n ? long(r) : -1L);
  DT2 dt(pts.begin(), pts.end());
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

// Circumcentre of the simplex with vertices P[0..k] (columns) in R^d, within its affine hull.
Eigen::VectorXd circumcentre(const std::vector<const Eigen::VectorXd*>& P) {
  const std::size_t k = P.size() - 1;
  if (k == 0) return *P[0];
  const Eigen::Index d = P[0]->size();
  Eigen::MatrixXd A(d, Eigen::Index(k));
  for (std::size_t c = 0; c < k; ++c) A.col(Eigen::Index(c)) = *P[c + 1] - *P[0];
  const Eigen::MatrixXd G = A.transpose() * A;
  const Eigen::VectorXd rhs = 0.5 * G.diagonal();
  return *P[0] + A * G.ldlt().solve(rhs);
}

std::vector<double> volumes_dd(const Samples& X, const Box& box) {
  const int d = int(X.cols());
  const Samples A = augmented(X, box);
  const Eigen::Index n = X.rows();
  std::vector<KD::Point_d> pts;
  pts.reserve(std::size_t(A.rows()));
  std::map<std::vector<double>, long> owner;
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    std::vector<double> c(A.row(r).data(), A.row(r).data() + 0);
    c.resize(std::size_t(d));
    for (int j = 0; j < d; ++j) c[std::size_t(j)] = A(r, j);
    pts.emplace_back(c.begin(), c.end());
    if (r < n) owner[c] = long(r);
  }
  DTD dt(d);
  dt.insert(pts.begin(), pts.end());
  for (auto vh = dt.finite_vertices_begin(); vh != dt.finite_vertices_end(); ++vh) {
    std::vector<double> c(vh->point().cartesian_begin(), vh->point().cartesian_end());
    auto it = owner.find(c);
    vh->data() = it == owner.end() ? -1L : it->second;
  }
  std::vector<double> v(std::size_t(n), 0.0);
  double fact = 1;
  for (int j = 2; j <= d; ++j) fact *= j;
  for (auto ch = dt.finite_full_cells_begin(); ch != dt.finite_full_cells_end(); ++ch) {
    bool has_orig = false;
    std::vector<Eigen::VectorXd> P(std::size_t(d) + 1);
    std::vector<long> own(std::size_t(d) + 1);
    for (int k = 0; k <= d; ++k) {
      const auto vh = ch->vertex(k);
      own[std::size_t(k)] = vh->data();
      has_orig |= own[std::size_t(k)] >= 0;
      P[std::size_t(k)] = Eigen::Map<const Eigen::VectorXd>(&*vh->point().cartesian_begin(), d);
    }
    if (!has_orig) continue;
    std::vector<const Eigen::VectorXd*> all;
    for (auto& p : P) all.push_back(&p);
    const Eigen::VectorXd cfull = circumcentre(all);
    for (int k = 0; k <= d; ++k) {
      if (own[std::size_t(k)] < 0) continue;
      std::vector<int> others;
      for (int m = 0; m <= d; ++m) if (m != k) others.push_back(m);
      std::sort(others.begin(), others.end());
      double sum = 0;
      do {
        // flag: {v}, {v, o1}, ..., full cell
        Eigen::MatrixXd Dual(d, d), Prim(d, d);
        std::vector<const Eigen::VectorXd*> face{&P[std::size_t(k)]};
        Eigen::VectorXd c0 = P[std::size_t(k)];
        for (int s = 0; s < d; ++s) {
          face.push_back(&P[std::size_t(others[std::size_t(s)])]);
          const Eigen::VectorXd cs = s + 1 == d ? cfull : circumcentre(face);
          Dual.col(s) = cs - c0;
          Prim.col(s) = P[std::size_t(others[std::size_t(s)])] - P[std::size_t(k)];
        }
        const double sp = Prim.determinant();
        sum += (sp > 0 ? 1 : -1) * Dual.determinant();
      } while (std::next_permutation(others.begin(), others.end()));
      v[std::size_t(own[std::size_t(k)])] += sum / fact;
    }
  }
  for (double x : v)
    if (!(x > 0)) throw EntropyError("Voronoi: non-positive cell volume (degenerate triangulation)");
  return v;
}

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

struct Scaled {
  Samples Z;
  Box box;
  double log_det = 0;
  Eigen::VectorXd mean, sd;
};

Scaled standardise(const Samples& X, const Box& box) {
  Scaled s;
  s.mean = X.colwise().mean().transpose();
  s.sd.resize(X.cols());
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    const Eigen::ArrayXd c = X.col(j).array() - s.mean(j);
    s.sd(j) = std::sqrt((c * c).sum() / double(X.rows() - 1));
    s.log_det += std::log(s.sd(j));
  }
  s.Z = (X.rowwise() - s.mean.transpose()) * s.sd.cwiseInverse().asDiagonal();
  s.box = box;
  for (std::size_t j = 0; j < box.dim(); ++j) {
    s.box.axes[j].lo = (box.axes[j].lo - s.mean(Eigen::Index(j))) / s.sd(Eigen::Index(j));
    s.box.axes[j].hi = (box.axes[j].hi - s.mean(Eigen::Index(j))) / s.sd(Eigen::Index(j));
  }
  return s;
}

std::vector<double> volumes_scaled(const Samples& Z, const Box& zbox) {
  if (Z.cols() == 1) return volumes_1d(Z, zbox.axes[0]);
  if (Z.cols() == 2) return volumes_2d(Z, zbox);
  return volumes_dd(Z, zbox);
}

void prepare_checks(const Samples& X, const Box& box, const char* who) {
  if (box.dim() != std::size_t(X.cols())) throw EntropyError(std::string(who) + ": box and sample dimensions differ");
  check_finite(X, who, std::size_t(X.cols()) + 2);
  refuse_integer(X, who);
  refuse_ties(X, who);
  whitening(X, true, who);  // throws on collinear joints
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

Box voronoi_box(const Samples& X, const Box& box, const Samples* Y) {
  Box b = box;
  const double n = double(X.rows()), d = double(X.cols());
  for (std::size_t j = 0; j < b.dim(); ++j) {
    Axis& a = b.axes[j];
    if (a.kind == Axis::Kind::periodic) continue;
    double mn = X.col(Eigen::Index(j)).minCoeff(), mx = X.col(Eigen::Index(j)).maxCoeff();
    if (Y) { mn = std::min(mn, Y->col(Eigen::Index(j)).minCoeff()); mx = std::max(mx, Y->col(Eigen::Index(j)).maxCoeff()); }
    const double pad = 0.5 * (mx - mn) * std::pow(n, -1.0 / d);
    if (!std::isfinite(a.lo)) a.lo = mn - pad;
    if (!std::isfinite(a.hi)) a.hi = mx + pad;
  }
  return b;
}

std::vector<double> voronoi_volumes(const Samples& X, const Box& box) {
  prepare_checks(X, box, "Voronoi volumes");
  if (!box.finite()) throw EntropyError("Voronoi volumes: the box must be finite (use voronoi_box)");
  check_inside(X, box, "Voronoi volumes");
  return volumes_scaled(X, box);
}

VoronoiResult voronoi_entropy(const Samples& X, const Box& box) {
  const char* who = "Voronoi entropy";
  prepare_checks(X, box, who);
  const int d = int(X.cols());
  const VoronoiConstants k = voronoi_constants(d);
  VoronoiResult r;
  r.n = std::size_t(X.rows());
  r.box = voronoi_box(X, box);
  check_inside(X, r.box, who);
  const Scaled s = standardise(X, r.box);
  const std::vector<double> v = volumes_scaled(s.Z, s.box);
  double m = 0;
  for (double x : v) m += std::log(double(r.n) * x);
  r.raw_mean_log = m / double(r.n);
  r.value = r.raw_mean_log + k.C + s.log_det;
  return r;
}

VoronoiResult voronoi_kl(const Samples& X, const Samples& Y, const Box& box) {
  const char* who = "Voronoi KL";
  if (X.cols() != Y.cols()) throw EntropyError("Voronoi KL: p and q have different dimensions");
  prepare_checks(X, box, who);
  prepare_checks(Y, box, "Voronoi KL reference q");
  const int d = int(X.cols());
  const VoronoiConstants k = voronoi_constants(d);
  VoronoiResult r;
  r.n = std::size_t(X.rows());
  r.box = voronoi_box(X, box, &Y);
  check_inside(X, r.box, who);
  check_inside(Y, r.box, "Voronoi KL reference q");
  const Scaled s = standardise(X, r.box);  // p's scaling for both (KL is invariant)
  const Samples ZY = (Y.rowwise() - s.mean.transpose()) * s.sd.cwiseInverse().asDiagonal();
  const std::vector<double> vp = volumes_scaled(s.Z, s.box), vq = volumes_scaled(ZY, s.box);
  // the q cell containing x_i: nearest q point (periodic axes: wrapped copies of q)
  std::size_t m0 = std::size_t(ZY.rows());
  Samples QA = ZY;
  std::vector<std::size_t> qowner(m0);
  std::iota(qowner.begin(), qowner.end(), 0);
  for (std::size_t j = 0; j < s.box.dim(); ++j)
    if (s.box.axes[j].kind == Axis::Kind::periodic) {
      const double L = s.box.axes[j].length();
      Samples B(QA.rows() * 3, QA.cols());
      B << QA, QA, QA;
      B.block(QA.rows(), Eigen::Index(j), QA.rows(), 1).array() += L;
      B.block(2 * QA.rows(), Eigen::Index(j), QA.rows(), 1).array() -= L;
      std::vector<std::size_t> o = qowner;
      o.insert(o.end(), qowner.begin(), qowner.end());
      o.insert(o.end(), qowner.begin(), qowner.end());
      QA = B; qowner = o;
    }
  detail::KdTree tq(QA);
  double cross = 0, self = 0;
  std::uint32_t idx;
  double d2;
  for (Eigen::Index i = 0; i < s.Z.rows(); ++i) {
    Eigen::VectorXd z = s.Z.row(i).transpose();
    for (std::size_t j = 0; j < s.box.dim(); ++j)
      if (s.box.axes[j].kind == Axis::Kind::periodic) {
        const auto& a = s.box.axes[j];
        z(Eigen::Index(j)) = a.lo + std::fmod(std::fmod(z(Eigen::Index(j)) - a.lo, a.length()) + a.length(), a.length());
      }
    tq.knn(z.data(), 1, &idx, &d2);
    cross += std::log(double(m0) * vq[qowner[idx]]);
    self += std::log(double(r.n) * vp[std::size_t(i)]);
  }
  r.raw_mean_log = self / double(r.n);
  r.value = (cross / double(r.n) - k.B) - (r.raw_mean_log + k.C);
  return r;
}

}  // namespace gran::entropy

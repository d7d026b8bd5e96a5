// Internal: a kd-tree (nanoflann 1.4) over the rows of a sample, Euclidean metric.
#pragma once
#include <nanoflann.hpp>

#include "entropy/common.hpp"

#include <memory>
#include <vector>

namespace gran::entropy::detail {

struct PointCloud {
  std::vector<double> x;  // row-major n x d
  std::size_t n = 0, d = 0;
  std::size_t kdtree_get_point_count() const { return n; }
  double kdtree_get_pt(std::size_t i, std::size_t j) const { return x[i * d + j]; }
  template <class B> bool kdtree_get_bbox(B&) const { return false; }
};

// d = 1..4 (every estimator's dimension in the study) use nanoflann's fixed-dimension index: the
// same tree, the same search order and the same distances (the metric sums the axes in the same
// order) as the dynamic one, without its per-query heap allocation of the distance vector
class KdTree {
 public:
  template <int DIM>
  using IndexD = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                     PointCloud, DIM, std::uint32_t>;
  using Index = IndexD<-1>;
  explicit KdTree(const Samples& Z) {
    cloud_.n = std::size_t(Z.rows());
    cloud_.d = std::size_t(Z.cols());
    cloud_.x.resize(cloud_.n * cloud_.d);
    for (std::size_t i = 0; i < cloud_.n; ++i)
      for (std::size_t j = 0; j < cloud_.d; ++j) cloud_.x[i * cloud_.d + j] = Z(Eigen::Index(i), Eigen::Index(j));
    const nanoflann::KDTreeSingleIndexAdaptorParams params(12);
    const int d = int(cloud_.d);
    switch (d) {
      case 1: i1_ = std::make_unique<IndexD<1>>(d, cloud_, params); break;
      case 2: i2_ = std::make_unique<IndexD<2>>(d, cloud_, params); break;
      case 3: i3_ = std::make_unique<IndexD<3>>(d, cloud_, params); break;
      case 4: i4_ = std::make_unique<IndexD<4>>(d, cloud_, params); break;
      default: index_ = std::make_unique<Index>(d, cloud_, params);
    }
  }
  std::size_t size() const { return cloud_.n; }
  const double* point(std::size_t i) const { return &cloud_.x[i * cloud_.d]; }
  // k nearest (squared distances, ascending).
  std::size_t knn(const double* q, std::size_t k, std::uint32_t* idx, double* d2) const {
    return with_index([&](const auto& ix) { return ix.knnSearch(q, k, idx, d2); });
  }
  // all points with squared distance <= r2.
  std::size_t radius(const double* q, double r2, std::vector<std::pair<std::uint32_t, double>>& out) const {
    nanoflann::SearchParams p;
    p.sorted = false;
    return with_index([&](const auto& ix) { return ix.radiusSearch(q, r2, out, p); });
  }

 private:
  template <class F>
  std::size_t with_index(F&& f) const {
    switch (cloud_.d) {
      case 1: return f(*i1_);
      case 2: return f(*i2_);
      case 3: return f(*i3_);
      case 4: return f(*i4_);
      default: return f(*index_);
    }
  }
  PointCloud cloud_;
  std::unique_ptr<IndexD<1>> i1_;
  std::unique_ptr<IndexD<2>> i2_;
  std::unique_ptr<IndexD<3>> i3_;
  std::unique_ptr<IndexD<4>> i4_;
  std::unique_ptr<Index> index_;
};

}  // namespace gran::entropy::detail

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

class KdTree {
 public:
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                    PointCloud, -1, std::uint32_t>;
  explicit KdTree(const Samples& Z) {
    cloud_.n = std::size_t(Z.rows());
    cloud_.d = std::size_t(Z.cols());
    cloud_.x.resize(cloud_.n * cloud_.d);
    for (std::size_t i = 0; i < cloud_.n; ++i)
      for (std::size_t j = 0; j < cloud_.d; ++j) cloud_.x[i * cloud_.d + j] = Z(Eigen::Index(i), Eigen::Index(j));
    index_ = std::make_unique<Index>(int(cloud_.d), cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(12));
  }
  std::size_t size() const { return cloud_.n; }
  const double* point(std::size_t i) const { return &cloud_.x[i * cloud_.d]; }
  // k nearest (squared distances, ascending).
  std::size_t knn(const double* q, std::size_t k, std::uint32_t* idx, double* d2) const {
    return index_->knnSearch(q, k, idx, d2);
  }
  // all points with squared distance <= r2.
  std::size_t radius(const double* q, double r2, std::vector<std::pair<std::uint32_t, double>>& out) const {
    nanoflann::SearchParams p;
    p.sorted = false;
    return index_->radiusSearch(q, r2, out, p);
  }

 private:
  PointCloud cloud_;
  std::unique_ptr<Index> index_;
};

}  // namespace gran::entropy::detail

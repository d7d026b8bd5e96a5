#include "study/boxes.hpp"

#include <algorithm>
#include <cmath>

#include "micro/quantities.hpp"

namespace gran::study {

using entropy::Axis;

StatedOmega stated_omega(const std::string& q) {
  using K = Axis::Kind;
  auto ax = [](double lo, double hi, K k) { Axis a; a.lo = lo; a.hi = hi; a.kind = k; return a; };
  if (q == "particles/coordination") return {ax(2, 12, K::bounded), true};
  if (q == "voids/valence") return {ax(3, 40, K::bounded), true};
  if (q == "contacts/journal") return {ax(0, 40, K::bounded), true};
  if (q == "contacts/orientation") return {ax(0, M_PI, K::periodic), false};
  if (q == "voids/void_ratio") return {ax(0, 20, K::bounded), false};
  if (q == "particles/stress_pressure" || q == "contacts/normal_force") return {ax(0, 20, K::bounded), false};
  if (q == "particles/stress_deviator" || q == "particles/stress_shear" || q == "contacts/tangential_force")
    return {ax(-20, 20, K::open), false};
  return {ax(-100, 100, K::open), false};  // movements (per unit strain, / d_mean)
}

Axis choose_axis(const StatedOmega& s, const DataRange& r, double pad) {
  Axis a = s.axis;
  if (r.n == 0 || a.kind == Axis::Kind::periodic) return a;
  if (s.discrete) {
    a.lo = std::min(a.lo, std::floor(r.min));
    a.hi = std::max(a.hi, std::ceil(r.max));
    return a;
  }
  const double w = r.max - r.min;
  if (a.kind == Axis::Kind::bounded) {
    a.lo = std::min(a.lo, r.min);  // the physical end (0); data below it would widen it
    a.hi = std::max(a.hi, r.max + pad * w);
    return a;
  }
  if (w > 0) { a.lo = r.min - pad * w; a.hi = r.max + pad * w; }
  else { a.lo = r.min - 0.5; a.hi = r.max + 0.5; }
  return a;
}

std::vector<DataBoxes> data_ranges(const std::vector<micro_file::MicroFile>& files) {
  std::vector<DataBoxes> out;
  for (const auto& q : micro::kQuantities) {
    if (q.kind == "auxiliary") continue;
    const std::string name = std::string(q.group) + "/" + std::string(q.name);
    DataBoxes b{name, stated_omega(name), {}};
    bool present = false;
    for (const auto& f : files) {
      if (!micro_file::has_quantity(f, name)) continue;
      present = true;
      for (std::size_t k = 0; k < f.frames(); ++k) {
        if (q.kind == "movement" && !f.has_movements[k]) continue;
        const Eigen::MatrixXd X = micro_file::frame(f, name, k);
        if (b.range.size() < std::size_t(X.cols())) b.range.resize(std::size_t(X.cols()));
        for (Eigen::Index j = 0; j < X.cols(); ++j)
          for (Eigen::Index i = 0; i < X.rows(); ++i) b.range[std::size_t(j)].add(X(i, j));
      }
    }
    if (present) out.push_back(b);
  }
  return out;
}

}  // namespace gran::study

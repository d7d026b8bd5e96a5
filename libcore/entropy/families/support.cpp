#include "entropy/family.hpp"

#include <algorithm>
#include <cmath>

namespace gran::entropy {

Value finite_value(double v) {
  Value x;
  x.v = v;
  x.ok = std::isfinite(v);
  if (!x.ok) x.flag = "non-finite value";
  return x;
}

Samples labelled(const Samples& S, const std::vector<std::uint32_t>& g) {
  Samples L(S.rows(), S.cols() + 1);
  L.leftCols(S.cols()) = S;
  for (Eigen::Index i = 0; i < S.rows(); ++i) L(i, S.cols()) = double(g[std::size_t(i)]);
  return L;
}
Samples split_labels(const Samples& L, std::vector<std::uint32_t>& g) {
  g.resize(std::size_t(L.rows()));
  for (Eigen::Index i = 0; i < L.rows(); ++i) g[std::size_t(i)] = std::uint32_t(L(i, L.cols() - 1));
  return Samples(L.leftCols(L.cols() - 1));
}
bool several(const std::vector<std::uint32_t>& g) {
  return std::any_of(g.begin(), g.end(), [&](std::uint32_t v) { return v != g[0]; });
}

}  // namespace gran::entropy

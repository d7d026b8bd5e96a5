// Monte Carlo of the Poisson-Voronoi constants C_d = -E ln V~ and B_d = E V~ ln V~ (V~ = cell
// volume at unit intensity): uniform points in [0,1]^d, cells from gran::entropy::voronoi_volumes
// (mirror-clipped), only cells of points farther than 0.2 from every face (unaffected by the
// boundary), normalised by their sample mean volume (control variate).  Replicate means give
// the standard errors.
// Build: target entropy_voronoi_constants; run: entropy_voronoi_constants d n reps
#include "entropy/voronoi.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace gran::entropy;

int main(int argc, char** argv) {
  const int d = argc > 1 ? std::atoi(argv[1]) : 2;
  const int n = argc > 2 ? std::atoi(argv[2]) : 20000;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 10;
  Box box = Box::open(std::size_t(d));
  for (auto& a : box.axes) a = {0, 1, Axis::Kind::bounded};
  std::vector<double> cs, bs;
  for (int r = 0; r < reps; ++r) {
    Rng rng(1000 + std::uint64_t(r));
    Samples X(n, d);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < d; ++j) X(i, j) = 0.001 + 0.998 * rng.uniform();
    const std::vector<double> v = voronoi_volumes(X, box);
    double sl = 0, svl = 0, sv = 0;
    long cnt = 0;
    for (int i = 0; i < n; ++i) {
      bool inner = true;
      for (int j = 0; j < d; ++j) inner &= X(i, j) > 0.2 && X(i, j) < 0.8;
      if (!inner) continue;
      const double vt = v[std::size_t(i)] * n / std::pow(0.998, d);  // intensity n / 0.998^d
      sl += std::log(vt); svl += vt * std::log(vt); sv += vt; ++cnt;
    }
    // control variate: normalise by the sample mean of the inner volumes (E V~ = 1 exactly)
    const double mv = sv / double(cnt);
    cs.push_back(-(sl / double(cnt) - std::log(mv)));
    bs.push_back(svl / sv - std::log(mv));  // size-biased mean of ln V~
    std::fprintf(stderr, "rep %d: inner %ld, mean V~ %.5f, C %.5f, B %.5f\n", r, cnt, sv / cnt, cs.back(), bs.back());
  }
  auto ms = [](const std::vector<double>& x, double& m, double& se) {
    m = 0; for (double t : x) m += t; m /= double(x.size());
    double s = 0; for (double t : x) s += (t - m) * (t - m);
    se = std::sqrt(s / double(x.size() - 1) / double(x.size()));
  };
  double c, cse, b, bse;
  ms(cs, c, cse); ms(bs, b, bse);
  std::printf("d %d n %d reps %d  C %.5f +- %.5f  B %.5f +- %.5f\n", d, n, reps, c, cse, b, bse);
}

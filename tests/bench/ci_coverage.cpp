// CI coverage benchmark (tests/bench/ci_coverage.sh): for each estimator family and dimension,
// T seeded samples of N points (correlated Gaussians, rho = 0.5; discrete: Zipf on 20 states), a
// CI from R replicates by both interval kinds of bootstrap.hpp (normal-t and quantile) from the
// same replicates (same seeds), through estimate_all as entropy-estimate runs it.  Prints a
// markdown table: Monte Carlo sd of the estimate, mean CI width of each kind against the ideal
// 2 z sd, and the coverage of the Monte Carlo mean (the interval's own target: an estimator's
// bias is not the CI's job) and of the truth.  H^cs rows: -KL(N(0, S) || N(1/2, 2 I)), M = N.
//   ci_coverage [T=100] [N=1000] [R=20]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "entropy/estimate.hpp"
#include "../entropy/samplers.hpp"

using namespace gran::entropy;
using namespace gran::entropy::test;

namespace {

struct Trial { double est, nlo, nhi, qlo, qhi; };

Samples zipf20(std::size_t n, std::uint64_t seed) {
  std::vector<double> c(21, 0.0);
  for (int s = 1; s <= 20; ++s) c[std::size_t(s)] = c[std::size_t(s - 1)] + 1.0 / s;
  Rng r(seed);
  Samples X(Eigen::Index(n), 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = r.uniform() * c[20];
    int s = 1;
    while (c[std::size_t(s)] < u) ++s;
    X(Eigen::Index(i), 0) = s;
  }
  return X;
}

double zipf20_entropy() {
  double z = 0, h = 0;
  for (int s = 1; s <= 20; ++s) z += 1.0 / s;
  for (int s = 1; s <= 20; ++s) { const double p = 1.0 / s / z; h -= p * std::log(p); }
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  const int T = argc > 1 ? std::atoi(argv[1]) : 100;
  const std::size_t N = argc > 2 ? std::size_t(std::atol(argv[2])) : 1000;
  const int R = argc > 3 ? std::atoi(argv[3]) : 20;
  struct Case { std::string family; int d; bool kl = false; };
  const std::vector<Case> cases = {{"plugin", 1}, {"binning", 1}, {"binning", 2}, {"kde", 1}, {"kde", 2}, {"kde", 3},
                                   {"spacing", 1}, {"voronoi", 1}, {"voronoi", 2}, {"knn", 1}, {"knn", 2}, {"knn", 3},
                                   // H^cs = -KL(p || q): p = N(0, S), q = N(1/2, 2 I), M = N
                                   {"binning", 1, true}, {"kde", 1, true}, {"kde", 2, true}, {"voronoi", 1, true},
                                   {"voronoi", 2, true}, {"knn", 1, true}, {"knn", 2, true}};
  std::printf("CI coverage at 95 %%: N = %zu, %d samples per row, %d replicates per CI (the study's default)\n\n", N, T, R);
  std::printf("| estimate | d | resampling, default interval | bias | MC sd | 2 x 1.96 sd | width normal-t | width quantile | "
              "covers MC mean: normal-t / quantile | covers truth: normal-t / quantile |\n");
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|---|---|\n");
  for (const Case& c : cases) {
    const Eigen::MatrixXd S = equicorrelated(c.d, 0.5);
    const Eigen::VectorXd mq = Eigen::VectorXd::Constant(c.d, 0.5);
    const Eigen::MatrixXd Sq = 2 * Eigen::MatrixXd::Identity(c.d, c.d);
    const double truth = c.kl ? -kl_normal(Eigen::VectorXd::Zero(c.d), S, mq, Sq)
                              : c.family == "plugin" ? zipf20_entropy() : h_normal(S);
    std::vector<Trial> tr;
    std::string method;
    for (int t = 0; t < T; ++t) {
      const std::uint64_t seed = 9000 + 1000 * std::uint64_t(c.d) + std::uint64_t(t);
      const Samples X = c.family == "plugin" ? zipf20(N, seed) : correlated(N, S, seed);
      Samples Y;
      if (c.kl) {
        Y = correlated(N, Sq, seed + 500000);
        Y.rowwise() += mq.transpose();
      }
      EstimateSpec spec;
      spec.estimators = {c.family};
      spec.bootstrap = R;
      spec.seed = std::uint64_t(t + 1);
      const Box box = Box::open(std::size_t(c.d));
      spec.ci_kind = CiKind::normal;
      const Samples* q = c.kl ? &Y : nullptr;
      const EstimateRecord a = estimate_all(X, q, box, spec)[0];
      spec.ci_kind = CiKind::quantile;
      const EstimateRecord b = estimate_all(X, q, box, spec)[0];
      method = a.ci_method;
      if (c.kl) {
        if (!a.Hcs.ok || !a.has_cs_ci || !b.has_cs_ci) continue;
        tr.push_back({a.Hcs.v, a.cs_ci_lo, a.cs_ci_hi, b.cs_ci_lo, b.cs_ci_hi});
      } else {
        if (!a.H.ok || !a.has_ci || !b.has_ci) continue;
        tr.push_back({a.H.v, a.ci_lo, a.ci_hi, b.ci_lo, b.ci_hi});
      }
    }
    const std::string name = c.family + (c.kl ? " H^cs" : " H");
    if (tr.size() < 2) { std::printf("| %s | %d | - | no CIs |\n", name.c_str(), c.d); continue; }
    double m = 0;
    for (const Trial& x : tr) m += x.est;
    m /= double(tr.size());
    double ss = 0, wn = 0, wq = 0;
    int cn = 0, cq = 0, tn = 0, tq = 0;
    for (const Trial& x : tr) {
      ss += (x.est - m) * (x.est - m);
      wn += x.nhi - x.nlo;
      wq += x.qhi - x.qlo;
      cn += x.nlo <= m && m <= x.nhi;
      cq += x.qlo <= m && m <= x.qhi;
      tn += x.nlo <= truth && truth <= x.nhi;
      tq += x.qlo <= truth && truth <= x.qhi;
    }
    const double k = double(tr.size()), sd = std::sqrt(ss / (k - 1));
    std::printf("| %s | %d | %s | %+.4f | %.4f | %.4f | %.4f | %.4f | %.0f %% / %.0f %% | %.0f %% / %.0f %% |\n",
                name.c_str(), c.d, method.c_str(), m - truth, sd, 3.92 * sd, wn / k, wq / k, 100 * cn / k,
                100 * cq / k, 100 * tn / k, 100 * tq / k);
    std::fflush(stdout);
  }
  return 0;
}

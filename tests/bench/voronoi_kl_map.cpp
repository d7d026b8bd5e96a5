// Which map to the box should the Voronoi KL use: p's (plain mode) or q^cs's (study mode, where
// q^cs's cells are prepared once per quantity and reused for all 43 snapshots)? KL is invariant
// under a common smooth map; the estimator is not (the outer cells are clipped differently).
// Known KLs between Gaussians (and Student-t 3 tails, KL by a 2e6-point Monte Carlo) at the study's
// sample sizes; bias and RMSE of each variant over seeded replicates, and the time per call.
//   usage: voronoi_kl_map [replicates=20]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "entropy/common.hpp"
#include "entropy/voronoi.hpp"

using namespace gran::entropy;

namespace {
// rows of N(m, s^2 I) or, with nu > 0, a multivariate Student-t(nu) of scale s (common chi^2)
Samples draw(Rng& g, std::size_t n, int d, double m, double s, double nu) {
  Samples X(Eigen::Index(n), d);
  for (std::size_t i = 0; i < n; ++i) {
    double w = 1;
    if (nu > 0) {
      double c = 0;
      for (int k = 0; k < int(nu); ++k) { const double z = g.normal(); c += z * z; }
      w = std::sqrt(nu / c);
    }
    for (int j = 0; j < d; ++j) X(Eigen::Index(i), j) = m + s * w * g.normal();
  }
  return X;
}
double log_t(const Eigen::VectorXd& x, int d, double m, double s, double nu) {
  const double r2 = (x.array() - m).square().sum() / (s * s);
  return std::lgamma((nu + d) / 2) - std::lgamma(nu / 2) - 0.5 * d * std::log(nu * M_PI) - d * std::log(s) -
         (nu + d) / 2 * std::log1p(r2 / nu);
}
}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 20;
  std::printf("| case | d | N_p | N_q | KL | p-map bias | p-map RMSE | q-map bias | q-map RMSE | p-map ms | q-map ms (q prepared once) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  struct Case { const char* name; int d; double mq, sq, nu; };
  const Case cases[] = {{"gauss shift+scale", 2, 0.5, 1.5, 0}, {"gauss shift+scale", 3, 0.5, 1.5, 0},
                        {"gauss shift+scale", 4, 0.5, 1.5, 0}, {"student-t3 scale", 4, 0.0, 1.5, 3}};
  for (const Case& c : cases) {
    const int d = c.d;
    // analytic KL (Gaussians) or Monte Carlo (Student-t)
    double kl;
    if (c.nu == 0) kl = d * (std::log(c.sq) + (1 + c.mq * c.mq) / (2 * c.sq * c.sq) - 0.5);
    else {
      Rng g(7);
      const Samples P = draw(g, 2000000, d, 0, 1, c.nu);
      double s = 0;
      for (Eigen::Index i = 0; i < P.rows(); ++i) {
        const Eigen::VectorXd x = P.row(i).transpose();
        s += log_t(x, d, 0, 1, c.nu) - log_t(x, d, c.mq, c.sq, c.nu);
      }
      kl = s / double(P.rows());
    }
    for (std::size_t np : {600, 1500}) {
      const std::size_t nq = 600 * 2;
      double bp = 0, sp = 0, bq = 0, sq = 0, tp = 0, tq = 0;
      Rng gq(1000 + d);
      const Samples Y = draw(gq, nq, d, c.mq, c.sq, c.nu);
      auto t0 = std::chrono::steady_clock::now();
      const auto ref = voronoi_reference(Y, Box::open(std::size_t(d)));
      tq += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (int r = 0; r < reps; ++r) {
        Rng g(std::uint64_t(10 * r + d + np));
        const Samples X = draw(g, np, d, 0, 1, c.nu);
        t0 = std::chrono::steady_clock::now();
        const double a = voronoi_kl(X, Y, Box::open(std::size_t(d))).value;
        auto t1 = std::chrono::steady_clock::now();
        const double b = voronoi_kl(X, Y, *ref).value;
        auto t2 = std::chrono::steady_clock::now();
        tp += std::chrono::duration<double>(t1 - t0).count();
        tq += std::chrono::duration<double>(t2 - t1).count();
        bp += a - kl; sp += (a - kl) * (a - kl);
        bq += b - kl; sq += (b - kl) * (b - kl);
      }
      std::printf("| %s | %d | %zu | %zu | %.3f | %+.3f | %.3f | %+.3f | %.3f | %.0f | %.0f |\n", c.name, d, np, nq, kl,
                  bp / reps, std::sqrt(sp / reps), bq / reps, std::sqrt(sq / reps), 1e3 * tp / reps, 1e3 * tq / reps);
      std::fflush(stdout);
    }
  }
  std::printf("\ncommand: voronoi_kl_map %d  (q-map time includes preparing q once, spread over the replicates)\n", reps);
  return 0;
}

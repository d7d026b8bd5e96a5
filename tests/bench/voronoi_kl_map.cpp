// Which map to the box should the Voronoi KL use: p's (plain mode) or q^cs's (study mode, where
// q^cs's cells are prepared once per quantity and reused for all 43 snapshots)? KL is invariant
// under a common smooth map; the estimator is not (the outer cells are clipped differently).
// Known KLs between Gaussians (and Student-t 3 tails, KL by a 2e6-point Monte Carlo) at the study's
// sample sizes; bias and RMSE of each variant over seeded replicates, and the time per call.
//   usage: voronoi_kl_map [replicates=20]
// Second mode, the dD Voronoi at the study's pooled N (ESTIMATORS.md "Voronoi at full scale"): the
// voronoi family through estimate_all with its cap on d >= 3 (voronoi_max_n_dd), H of p and
// H^cs = -KL(p || q) with q = N(0.5, 1.5^2 I) of 2N rows (q^cs pools two snapshots); p Gaussian
// N(0, I) or Student-t3 (h by Monte Carlo), bias against the exact values, time per estimate:
//   voronoi_kl_map --scale d N reps cap [gauss|t3] [h|kl]     (cap >= N: the full-N estimate)
// peak memory: run one (d, N) under /usr/bin/time -v.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "entropy/common.hpp"
#include "entropy/estimate.hpp"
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
// --scale: one (d, N, cap) row of H and H^cs bias, spread and time per estimate (estimate_all)
int scale(int d, std::size_t n, int reps, std::size_t cap, bool heavy, bool with_kl) {
  const double nu = heavy ? 3 : 0, mq = 0.5, sq = 1.5;
  double h = 0.5 * d * std::log(2 * M_PI * M_E), kl = d * (std::log(sq) + (1 + mq * mq) / (2 * sq * sq) - 0.5);
  if (heavy) {  // h = -E ln p and KL(t3 || t3 shifted and scaled) by a 1e6-point Monte Carlo
    Rng g(7);
    const Samples P = draw(g, 1000000, d, 0, 1, nu);
    double sh = 0, sk = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::VectorXd x = P.row(i).transpose();
      const double lp = log_t(x, d, 0, 1, nu);
      sh -= lp; sk += lp - log_t(x, d, mq, sq, nu);
    }
    h = sh / double(P.rows()); kl = sk / double(P.rows());
  }
  EstimateSpec spec;
  spec.estimators = {"voronoi"};
  spec.voronoi_max_n_dd = cap;
  double bh = 0, sh = 0, bk = 0, sk = 0, t = 0;
  std::string note;
  for (int r = 0; r < reps; ++r) {
    Rng gp(std::uint64_t(100 * r + d)), gq(std::uint64_t(100 * r + d + 50));
    const Samples X = draw(gp, n, d, 0, 1, nu), Y = draw(gq, 2 * n, d, mq, sq, nu);
    const EstimateRecord e = estimate_all(X, with_kl ? &Y : nullptr, Box::open(std::size_t(d)), spec).at(0);
    if (!e.error.empty() || !e.H.ok || (with_kl && !e.Hcs.ok)) {
      std::fprintf(stderr, "voronoi_kl_map: d %d N %zu rep %d: %s\n", d, n, r, e.error.empty() ? "not finite" : e.error.c_str());
      return 1;
    }
    bh += e.H.v - h; sh += (e.H.v - h) * (e.H.v - h);
    if (with_kl) { bk += e.Hcs.v + kl; sk += (e.Hcs.v + kl) * (e.Hcs.v + kl); }
    t += e.seconds;
    note = e.note;
  }
  auto sd = [reps](double s, double ss) { return reps > 1 ? std::sqrt(std::max(0.0, (ss - s * s / reps) / (reps - 1))) : 0.0; };
  std::printf("| %s | %d | %zu | %zu | %d | %+.4f | %.4f |", heavy ? "student-t3" : "gauss", d, n, cap, reps, bh / reps, sd(bh, sh));
  if (with_kl) std::printf(" %+.4f | %.4f |", bk / reps, sd(bk, sk));
  else std::printf(" - | - |");
  std::printf(" %.2f |\n", t / reps);
  std::fprintf(stderr, "note: %s\n", note.c_str());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--scale") {
    if (argc < 6) {
      std::fprintf(stderr, "usage: voronoi_kl_map --scale d N reps cap [gauss|t3] [h|kl]\n");
      return 2;
    }
    const bool heavy = argc > 6 && std::string(argv[6]) == "t3", kl = !(argc > 7 && std::string(argv[7]) == "h");
    std::printf("| case | d | N (q: 2N) | cap | reps | H bias | H sd | H^cs bias | H^cs sd | s per estimate |\n");
    return scale(std::atoi(argv[2]), std::size_t(std::atol(argv[3])), std::atoi(argv[4]), std::size_t(std::atol(argv[5])), heavy, kl);
  }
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

// Benchmark runner for tests/bench/entropy_bench.sh: reads a manifest of sample files written by
// entropy_bench.py (case, N, rep, p file, q file or "-"), runs each gran::entropy estimator
// in-process and prints CSV rows  tool,method,case,N,rep,estimate,time_ms  (time of the
// estimator only, like the peers' in-process timings).
// Optional second manifest of discrete (integer) samples: case, N, rep, file, alphabet size K;
// runs plug-in, Miller-Madow, Chao-Shen and NSB (with that K), each timed from the raw sample.
// `entropy_bench_run --spacing-sweep R`: RMSE (bias) of the m-spacing estimator for window
// constants c in m = max(2, round(c N^(1/3))) and m = sqrt(N), on our own seeded samplers
// (normal, uniform, exponential, bimodal, Cauchy; N = 500 ... 50000; R, R, R/2, R/4 replicates),
// independent of the bench's numpy samples (ESTIMATORS.md, "m-spacing window").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "entropy/binning.hpp"
#include "entropy/discrete.hpp"
#include "entropy/kde.hpp"
#include "entropy/knn.hpp"
#include "entropy/spacing.hpp"
#include "entropy/voronoi.hpp"
#include "../entropy/samplers.hpp"

using namespace gran::entropy;

static Samples load(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::vector<double> r;
    double x;
    while (s >> x) r.push_back(x);
    if (!r.empty()) rows.push_back(r);
  }
  Samples X(Eigen::Index(rows.size()), Eigen::Index(rows.empty() ? 0 : rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j) X(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return X;
}

static int spacing_sweep(int R) {
  using namespace gran::entropy::test;
  double bim = 0;  // entropy of 0.5 N(-2,1) + 0.5 N(2,1), midpoint rule on [-20, 20]
  for (int i = 0; i < 400000; ++i) {
    const double h = 40.0 / 400000, x = -20 + (i + 0.5) * h;
    const double f = 0.5 * (std::exp(-0.5 * (x + 2) * (x + 2)) + std::exp(-0.5 * (x - 2) * (x - 2))) / std::sqrt(2 * M_PI);
    if (f > 0) bim -= f * std::log(f) * h;
  }
  struct Case { const char* name; double truth; std::function<Samples(std::size_t, std::uint64_t)> gen; };
  const std::vector<Case> cases = {
      {"normal", 0.5 * std::log(2 * M_PI * M_E), [](std::size_t n, std::uint64_t s) { return normal(n, 1, s); }},
      {"uniform", 0, [](std::size_t n, std::uint64_t s) { return uniform(n, 1, s); }},
      {"exponential", 1, [](std::size_t n, std::uint64_t s) { return exponential(n, s); }},
      {"bimodal", bim, [](std::size_t n, std::uint64_t s) {
         Samples X = normal(n, 1, s);
         Rng side(s + 999);
         for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, 0) += side.uniform() < 0.5 ? -2 : 2;
         return X; }},
      {"cauchy", std::log(4 * M_PI), [](std::size_t n, std::uint64_t s) { return cauchy(n, s); }}};
  const std::vector<double> consts = {0.25, 0.35, 0.5, 0.7, 1.0, 0};  // 0: m = sqrt(N)
  auto m_of = [](double c, double n) {
    return std::max(2, int(std::floor((c > 0 ? c * std::cbrt(n) : std::sqrt(n)) + 0.5)));
  };
  std::printf("| case | N | reps |");
  for (double c : consts) { if (c > 0) std::printf(" c = %.2f |", c); else std::printf(" sqrt(N) |"); }
  std::printf("\n|---|---:|---:|");
  for (std::size_t k = 0; k < consts.size(); ++k) std::printf("---|");
  std::printf("\n");
  for (const auto& cs : cases)
    for (std::size_t n : {500, 2000, 10000, 50000}) {
      const int reps = n >= 50000 ? R / 4 : n >= 10000 ? R / 2 : R;
      std::vector<double> se(consts.size()), sb(consts.size());
      for (int r = 0; r < reps; ++r) {
        const Samples X = cs.gen(n, 1000 + 7 * std::uint64_t(r) + n);
        for (std::size_t k = 0; k < consts.size(); ++k) {
          const double e = m_spacing_entropy(X, {}, m_of(consts[k], double(n))).value - cs.truth;
          se[k] += e * e / reps; sb[k] += e / reps;
        }
      }
      std::printf("| %s | %zu | %d |", cs.name, n, reps);
      for (std::size_t k = 0; k < consts.size(); ++k)
        std::printf(" m=%d %.4f (%+.4f) |", m_of(consts[k], double(n)), std::sqrt(se[k]), sb[k]);
      std::printf("\n");
      std::fflush(stdout);
    }
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--spacing-sweep") return spacing_sweep(argc > 2 ? std::atoi(argv[2]) : 400);
  if (argc < 2) { std::fprintf(stderr, "usage: entropy_bench_run MANIFEST [DISCRETE_MANIFEST]\n"); return 2; }
  std::ifstream man(argv[1]);
  std::string cs, pf, qf;
  long n, rep;
  std::cout << "tool,method,case,N,rep,estimate,time_ms\n";
  if (argc > 2) {
    std::ifstream dman(argv[2]);
    double K;
    while (dman >> cs >> n >> rep >> pf >> K) {
      const Samples X = load(pf);
      auto run = [&](const std::string& method, const std::function<double()>& f) {
        const auto t0 = std::chrono::steady_clock::now();
        const double v = f();
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::printf("gran,%s,%s,%ld,%ld,%.10g,%.3f\n", method.c_str(), cs.c_str(), n, rep, v, ms);
      };
      run("plugin", [&] { return discrete_entropy(count_states(X)).plugin; });
      run("miller_madow", [&] { return discrete_entropy(count_states(X)).miller_madow; });
      run("chao_shen", [&] { return discrete_entropy(count_states(X)).chao_shen; });
      run("nsb", [&] { return nsb_entropy(count_states(X), K).value; });
    }
    std::fflush(stdout);
  }
  while (man >> cs >> n >> rep >> pf >> qf) {
    const Samples X = load(pf);
    const int d = int(X.cols());
    const Box box = Box::open(std::size_t(d));
    auto run = [&](const std::string& method, const std::function<double()>& f) {
      const auto t0 = std::chrono::steady_clock::now();
      double v;
      try { v = f(); } catch (const std::exception& e) {
        std::fprintf(stderr, "%s %s N=%ld: %s\n", method.c_str(), cs.c_str(), n, e.what());
        return;
      }
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::printf("gran,%s,%s,%ld,%ld,%.10g,%.3f\n", method.c_str(), cs.c_str(), n, rep, v, ms);
      std::fflush(stdout);
    };
    if (qf == "-") {
      run("binning_fd_mm", [&] { return binned_entropy(X, box).value; });
      run("kde_loo_plugin", [&] { return kde_entropy(X, box).value; });
      if (d == 1) run("m_spacing", [&] { return m_spacing_entropy(X).value; });
      if (d <= 2 || (d == 3 && n <= 2000) || (d == 4 && n <= 500))  // dD Delaunay of 2dN points: cost
        run("voronoi", [&] { return voronoi_entropy(X, box).value; });
      for (int k : {1, 4}) {
        KnnOptions o; o.k = k;
        run("knn_kl_k" + std::to_string(k), [&] { return knn_entropy(X, box, o).value; });
      }
    } else {
      const Samples Y = load(qf);
      run("binning_fd_mm", [&] { return binned_kl(X, Y, box).kl_bias_corrected; });
      run("kde_loo_plugin", [&] { return kde_kl(X, Y, box).value; });
      if (d <= 2) run("voronoi", [&] { return voronoi_kl(X, Y, box).value; });
      for (int k : {1, 4}) {
        KnnOptions o; o.k = k;
        run("knn_wkv_k" + std::to_string(k), [&] { return wkv_kl(X, Y, box, o).value; });
      }
    }
  }
  return 0;
}

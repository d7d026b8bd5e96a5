// Bench helper: mean q/p and e of a biaxial trajectory's bulk series over an eps11 window of one
// phase, plus the servo statistics recorded by biaxial-load and the peak q/p of the phase.
//   usage: dem_series_stats traj.h5 [phase=1] [eps_lo=0.2] [eps_hi=0.3]
//   prints: mean q/p, mean e, samples in the window, servo mean |p/p0-1|, servo max, peak q/p
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "formats/h5md.hpp"

int main(int argc, char** argv) {
  if (argc < 2) { std::fprintf(stderr, "usage: %s traj.h5 [phase] [lo] [hi]\n", argv[0]); return 2; }
  const auto t = gran::h5md::read_trajectory(argv[1]);
  const int phase = argc > 2 ? std::atoi(argv[2]) : 1;
  const double lo = argc > 3 ? std::atof(argv[3]) : 0.2, hi = argc > 4 ? std::atof(argv[4]) : 0.3;
  double qp = 0, e = 0, qp2 = 0, peak = -INFINITY;
  int n = 0;
  for (const auto& b : t.series) {
    if (b.phase != phase) continue;
    const double p = 0.5 * (b.stress(0, 0) + b.stress(1, 1));
    const double r = (b.stress(0, 0) - b.stress(1, 1)) / p;
    if (r > peak) peak = r;
    if (b.strain[0] < lo || b.strain[0] > hi) continue;
    qp += r; qp2 += r * r; e += b.void_ratio; ++n;
  }
  if (n == 0) { std::fprintf(stderr, "no samples in the window\n"); return 1; }
  const auto& par = t.parameters["biaxial-load"];
  std::printf("%.5f %.5f %d %.5f %.5f %.5f\n", qp / n, e / n, n,
              par["servo_error_forward"]["mean_abs"].get<double>(), par["servo_error_forward"]["max_abs"].get<double>(), peak);
  return 0;
}

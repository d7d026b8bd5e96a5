// Throughput helper for tests/bench/dem_throughput.sh: loads an assembly, tiles it k x k
// (676 -> 2704 -> 10816 disks), writes the LAMMPS data file of the SAME specimen for in.bench,
// and times our engine on the same work: forward biaxial loading at constant mean stress,
// kn = kt = kappa p0, mu = 0.5, dt given, no dashpots, `steps` steps, no snapshots or series.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dem/biaxial.hpp"
#include "dem/pair_force.hpp"
#include "dem/system.hpp"
#include "formats/h5md.hpp"
#include "formats/lammps_data.hpp"

int main(int argc, char** argv) {
  // --dem-target NAME first: restrict the SIMD dispatch of the pair pass to one Highway target
  // (AVX3, AVX2, SSE4, SSSE3, SCALAR), to time each path of the same binary
  if (argc >= 3 && std::string(argv[1]) == "--dem-target") {
    try {
      gran::dem::set_simd_target(argv[2]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dem_throughput: %s\n", e.what());
      return 2;
    }
    argv += 2;
    argc -= 2;
  }
  if (argc == 2 && std::string(argv[1]) == "--kernel") {  // which pair pass this build runs
    std::printf("%s\n", gran::dem::pair_pass_kernel().c_str());
    return 0;
  }
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s assembly.h5 tile steps dt out.data [kappa] [skin]\n", argv[0]);
    return 2;
  }
  const std::string in = argv[1];
  const int tile = std::atoi(argv[2]);
  const long steps = std::atol(argv[3]);
  const double dt = std::atof(argv[4]);
  const std::string data = argv[5];
  const double kappa = argc > 6 ? std::atof(argv[6]) : 1e4;
  const double skin = argc > 7 ? std::atof(argv[7]) : 0.1;
  const gran::h5md::Trajectory t = gran::h5md::read_frame(in, -1);
  const gran::Assembly& a = t.frames.back().assembly;
  gran::Assembly b;
  const double L1 = a.cell.H(0, 0), L2 = a.cell.H(1, 1);
  b.cell.H << tile * L1, 0, 0, tile * L2;
  for (int i = 0; i < tile; ++i)
    for (int j = 0; j < tile; ++j)
      for (std::size_t k = 0; k < a.size(); ++k) {
        b.radius.push_back(a.radius[k]);
        b.mass.push_back(a.mass[k]);
        b.inertia.push_back(a.inertia[k]);
        b.species.push_back(a.species[k]);
        b.position.push_back(a.position[k] + gran::Vec2(i * L1, j * L2));
        b.image.push_back(gran::Image{0, 0});
        b.velocity.push_back(gran::Vec2::Zero());
        b.angular_velocity.push_back(0.0);
        b.rotation.push_back(0.0);
      }
  gran::lammps::write_data(data, b, "dem_throughput tile " + std::to_string(tile));
  gran::dem::BiaxialParams p;
  p.kappa = kappa;
  p.dt = dt;
  p.skin = skin;
  p.damping = 0.02;
  p.snapshots_forward.clear();
  p.snapshots_reverse.clear();
  p.movement_increment = 0;
  p.series_every = 1L << 60;
  p.eps_max = 0.89;
  gran::dem::BiaxialRun run(b, {}, p);  // zero history, as LAMMPS starts
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  run.advance(steps);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // columns: N steps wall_s steps_per_wall_s cpu_s steps_per_cpu_s rebuilds pairs
  std::printf("%zu %ld %.4f %.1f %.4f %.1f %ld %zu\n", b.size(), steps, wall, steps / wall, cpu, steps / cpu,
              run.system().rebuilds(), run.system().pair_count());
  return 0;
}

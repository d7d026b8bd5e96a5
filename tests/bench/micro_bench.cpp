// Benchmark helper for tests/bench/micro_bench.sh: time per snapshot of topology + micro.
// Usage: micro_bench (--h5 FILE.h5 | --data FILE.data | --synthetic) [--tile K] [--reps R] [--out PREFIX]
//   Builds one snapshot (last frame of an H5MD assembly/trajectory, e.g. from gen-assembly; a
//   LAMMPS data file, e.g. the peer's assembly; or the synthetic jammed packing of 676 disks),
//   tiled K x K (676 x 16 = 10816 for K = 4), contacts from overlaps with f_n = kn delta
//   (kn = 1e4, as the peer; for --h5 and K = 1 the file's own contacts and forces) and
//   synthetic movements; times build_topology and
//   extract_micro (median of R runs, in-process, no I/O) and writes PREFIX.h5 (trajectory) and
//   PREFIX.data (LAMMPS data) for the tool-level and DEM-peer timings of the script.
// Prints one line: N topo_ms micro_ms nodes links voids rattler_fraction coordination' e
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "../micro/jammed.hpp"
#include "formats/h5md.hpp"
#include "formats/lammps_data.hpp"
#include "geometry/bulk.hpp"
#include "micro/micro.hpp"
#include "topology/topology.hpp"

using namespace gran;

namespace {

Assembly tile(const Assembly& a, int k) {
  Assembly t;
  t.cell.H = a.cell.H * k;
  for (int by = 0; by < k; ++by)
    for (int bx = 0; bx < k; ++bx)
      for (std::size_t p = 0; p < a.size(); ++p) {
        t.radius.push_back(a.radius[p]);
        t.mass.push_back(a.mass[p]);
        t.inertia.push_back(a.inertia[p]);
        t.species.push_back(a.species[p]);
        t.position.push_back(a.position[p] + a.cell.image_offset({bx, by}));
        t.image.push_back({0, 0});
        t.velocity.push_back(Vec2::Zero());
        t.angular_velocity.push_back(0);
        t.rotation.push_back(0);
      }
  return t;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string data, h5, out = "micro_bench";
  bool synthetic = false;
  int k = 1, reps = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) data = argv[++i];
    else if (a == "--h5" && i + 1 < argc) h5 = argv[++i];
    else if (a == "--synthetic") synthetic = true;
    else if (a == "--tile" && i + 1 < argc) k = std::atoi(argv[++i]);
    else if (a == "--reps" && i + 1 < argc) reps = std::atoi(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else {
      std::fprintf(stderr, "usage: micro_bench (--data FILE | --synthetic) [--tile K] [--reps R] [--out PREFIX]\n");
      return 2;
    }
  }
  if (int(!data.empty()) + int(!h5.empty()) + int(synthetic) != 1 || k < 1 || reps < 1) {
    std::fprintf(stderr, "micro_bench: give exactly one of --h5 FILE, --data FILE or --synthetic\n");
    return 2;
  }
  try {
    Snapshot own;
    if (!h5.empty()) own = h5md::read_frame(h5, -1).frames.at(0);
    const Assembly base = synthetic ? fixtures::jammed(676, 0.86, 1).assembly
                          : !h5.empty() ? own.assembly
                                        : lammps::read_data(data);
    Snapshot s;
    s.assembly = tile(base, k);
    Assembly& a = s.assembly;
    for (std::size_t p = 0; p < a.size(); ++p) geometry::wrap(a.cell, a.position[p], a.image[p]);
    double dmax = 0;
    for (double r : a.radius) dmax = std::max(dmax, 2 * r);
    fixtures::Grid g;
    fixtures::build_grid(a, dmax, g);
    if (!h5.empty() && k == 1) s.contacts = own.contacts;
    else fixtures::for_each_overlap(a, g, [&](int i, int j, const Vec2& l, const Image& sh) {
      Contact c;
      c.i = i;
      c.j = j;
      c.shift = sh;
      c.overlap = a.radius[i] + a.radius[j] - l.norm();
      c.fn = 1e4 * c.overlap;
      c.ft = 0.3 * c.fn * std::sin(0.7 * i + 1.3 * j);
      s.contacts.push_back(c);
    });
    std::sort(s.contacts.begin(), s.contacts.end(),
              [](const Contact& x, const Contact& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
    s.stress = geometry::bulk_stress(a, s.contacts);
    Mat2 L;
    L << -1.0, 0, 0, 0.9;
    s.movement_increment = 1e-4;
    for (std::size_t p = 0; p < a.size(); ++p) {
      s.displacement_rate.push_back(L * a.position[p] + 0.3 * Vec2(std::sin(1.1 * p), std::cos(0.7 * p)));
      s.rotation_rate.push_back(0.5 * std::sin(0.37 * p));
    }
    s.cell_rate = L * a.cell.H;

    using clk = std::chrono::steady_clock;
    std::vector<double> tt, tm;
    topology::Topology topo;
    micro::Micro m;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = clk::now();
      topo = topology::build_topology(s, "bench");
      const auto t1 = clk::now();
      m = micro::extract_micro(s, topo, "bench");
      const auto t2 = clk::now();
      tt.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      tm.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    h5md::Trajectory traj;
    traj.frames = {s};
    h5md::write_trajectory(out + ".h5", traj, "micro_bench");
    lammps::write_data(out + ".data", a, "micro_bench tile " + std::to_string(k));
    std::printf("%zu %.3f %.3f %d %d %d %.4f %.3f %.4f\n", a.size(), median(tt), median(tm), topo.inv.n_nodes,
                topo.inv.n_links, topo.inv.n_voids, m.bulk.rattler_fraction, m.bulk.coordination_rattler_free,
                m.bulk.void_ratio);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "micro_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}

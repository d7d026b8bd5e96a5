// Test helper: writes hand-made trajectories with gran::h5md::write_trajectory (until the DEM
// produces them). Usage: micro_make_trajectory KIND OUT.h5 [N] [SEED]
//   tri      triangular packing (6 x 4, voids across the boundary), 2 frames, affine movements
//   jammed   synthetic jammed packing of N disks (default 676), 1 frame, movements
//   loose    a single row of disks: faces wrap the torus (flagged)
//   missing  a contact naming a particle that does not exist
//   nan      a NaN normal force
//   empty    a frame with an empty contact list
//   nomove   no movements recorded
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

#include "../topology/fixtures.hpp"
#include "formats/h5md.hpp"
#include "geometry/bulk.hpp"
#include "jammed.hpp"

using namespace gran;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: micro_make_trajectory KIND OUT.h5 [N] [SEED]\n";
    return 2;
  }
  const std::string kind = argv[1], out = argv[2];
  const int n = argc > 3 ? std::atoi(argv[3]) : 676;
  const unsigned seed = argc > 4 ? static_cast<unsigned>(std::atoi(argv[4])) : 1;
  h5md::Trajectory t;
  auto lattice = [&]() {
    Snapshot s = fixtures::snapshot(fixtures::triangular(6, 4, 0.5, Vec2(-0.3, -0.2)), {});
    s.contacts = fixtures::find_contacts(s.assembly);
    Mat2 L;
    L << -1, 0.2, 0.1, 0.5;
    fixtures::affine_movements(s, L);
    s.stress = geometry::bulk_stress(s.assembly, s.contacts);
    return s;
  };
  if (kind == "tri") {
    Snapshot a = lattice(), b = lattice();
    b.step = 100;
    b.time = 1.0;
    b.phase = kForward;
    Mat2 L;
    L << -1, 0, 0, 1;
    fixtures::affine_movements(b, L);
    t.frames = {a, b};
  } else if (kind == "jammed") {
    t.frames = {fixtures::jammed(n, 0.86, seed)};
  } else if (kind == "loose") {
    Assembly a;
    a.cell.H << 6, 0, 0, 10;
    for (int x = 0; x < 6; ++x) fixtures::add_particle(a, Vec2(x + 0.5, 5), 0.5);
    Snapshot s = fixtures::snapshot(a, fixtures::find_contacts(a));
    fixtures::affine_movements(s, Mat2::Zero());
    t.frames = {s};
  } else if (kind == "missing") {
    Snapshot s = lattice();
    s.contacts[4].j = static_cast<int>(s.assembly.size());
    t.frames = {s};
  } else if (kind == "nan") {
    Snapshot s = lattice();
    s.contacts[2].fn = std::nan("");
    t.frames = {s};
  } else if (kind == "empty") {
    Snapshot s = lattice();
    s.contacts.clear();
    t.frames = {lattice(), s};
    t.frames[1].step = 50;
  } else if (kind == "nomove") {
    Snapshot s = lattice();
    s.movement_increment = 0;
    s.displacement_rate.clear();
    s.rotation_rate.clear();
    s.cell_rate.setZero();
    t.frames = {s};
  } else {
    std::cerr << "micro_make_trajectory: unknown kind '" << kind << "'\n";
    return 2;
  }
  try {
    h5md::write_trajectory(out, t, "micro_make_trajectory");
  } catch (const std::exception& e) {
    std::cerr << "micro_make_trajectory: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

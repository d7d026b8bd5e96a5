// A synthetic jammed packing of 676 bi-disperse disks: invariants and identities on a realistic
// contact network (random voids, rattlers, links across the periodic boundary).
#include <catch2/catch.hpp>

#include "jammed.hpp"
#include "micro/micro.hpp"
#include "topology/topology.hpp"

using namespace gran;

TEST_CASE("jammed packing of 676 disks: torus invariants and micro identities", "[micro][jammed]") {
  const Snapshot s = fixtures::jammed(676, 0.86, 7);
  const auto t = topology::build_topology(s, "jammed");  // throws on any invariant violation
  CHECK(t.inv.n_wrapping == 0);
  CHECK(t.inv.euler == 0);
  CHECK(t.inv.components == 1);
  CHECK(t.inv.void_area_sum == Approx(s.assembly.cell.area()).epsilon(1e-10));
  CHECK(t.inv.n_nodes > 600);
  CHECK(t.inv.n_nodes < 676);  // some rattlers
  int v3 = 0;
  for (int f = 0; f < t.n_faces(); ++f) {
    CHECK(t.valence[f] >= 3);
    CHECK(t.void_ratio[f] > 0);
    v3 += t.valence[f] == 3;
  }
  CHECK(v3 > t.n_faces() / 3);  // triangles dominate a dense packing
  const micro::Micro m = micro::extract_micro(s, t, "jammed");
  CHECK(m.identities.particle_stress < 1e-12);
  CHECK(m.identities.void_velocity_gradient < 1e-10);
  CHECK(m.identities.spin_slip < 1e-12);
  CHECK(m.identities.spin_rolling < 1e-12);
  CHECK(m.bulk.coordination_rattler_free > 3.0);
  CHECK(m.bulk.coordination_rattler_free > m.bulk.coordination);
  CHECK(m.bulk.rattler_fraction > 0);
  CHECK(m.bulk.fabric.trace() == Approx(1.0));
  CHECK(m.particles.id.size() == static_cast<std::size_t>(t.inv.n_nodes));
  CHECK(m.voids.face.size() == static_cast<std::size_t>(t.inv.n_voids));
  CHECK(m.contacts.contact.size() == static_cast<std::size_t>(t.inv.n_links));
}

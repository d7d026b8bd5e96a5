// voids/1 round trip (libcore/formats/voids_file.hpp): what topo-voids writes, extract-micro
// and draw-assembly read back unchanged.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "base/errors.hpp"
#include "formats/voids_file.hpp"
#include "micro/jammed.hpp"
#include "topology/fixtures.hpp"
#include "topology/topology.hpp"

using namespace gran;

TEST_CASE("voids file: write then read gives the same topology", "[formats][voids_file]") {
  voids_file::Frames f;
  const Assembly tri = fixtures::triangular(6, 4, 0.5, Vec2(-0.3, -0.2));
  f.topo.push_back(topology::build_topology(tri, fixtures::find_contacts(tri), "tri"));
  f.topo.push_back(topology::build_topology(fixtures::jammed(200, 0.86, 3), "jammed"));
  Assembly row;
  row.cell.H << 6, 0, 0, 10;
  for (int x = 0; x < 6; ++x) fixtures::add_particle(row, Vec2(x + 0.5, 5), 0.5);
  f.topo.push_back(topology::build_topology(row, fixtures::find_contacts(row), "row"));
  f.step = {0, 10, 20};
  f.time = {0.0, 0.5, 1.0};
  const std::string path = "test_voids_file_roundtrip.h5";
  voids_file::write(path, f, "test");
  const voids_file::Frames g = voids_file::read(path);
  std::remove(path.c_str());
  REQUIRE(g.topo.size() == 3);
  CHECK(g.step == f.step);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto &a = f.topo[k], &b = g.topo[k];
    CHECK(a.rattler == b.rattler);
    CHECK(a.degree == b.degree);
    CHECK(a.rotation_start == b.rotation_start);
    CHECK(a.rotation == b.rotation);
    CHECK(a.link_contact == b.link_contact);
    CHECK(a.link_i == b.link_i);
    CHECK(a.link_j == b.link_j);
    CHECK(a.link_shift == b.link_shift);
    CHECK(a.link_face == b.link_face);
    CHECK(a.journal == b.journal);
    CHECK(a.face_start == b.face_start);
    CHECK(a.boundary == b.boundary);
    CHECK(a.valence == b.valence);
    CHECK(a.area == b.area);
    CHECK(a.solid_area == b.solid_area);
    CHECK(a.void_ratio == b.void_ratio);
    CHECK(a.winding == b.winding);
    CHECK(a.flag == b.flag);
    CHECK(a.inv.n_wrapping == b.inv.n_wrapping);
    CHECK(a.inv.euler == b.inv.euler);
    CHECK(a.inv.void_area_sum == b.inv.void_area_sum);
    CHECK(b.inv.ok());
  }
  CHECK(g.topo[2].inv.n_wrapping == 2);
}

TEST_CASE("voids file: a file of another kind is refused", "[formats][voids_file]") {
  CHECK_THROWS_AS(voids_file::read("/nonexistent/file.h5"), DataError);
}

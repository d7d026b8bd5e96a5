// io room: checksums, H5MD round trip, validation of foreign/corrupt files, byte-identical writes,
// LAMMPS data interoperability.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "cli/errors.hpp"
#include "io/h5.hpp"
#include "io/h5md.hpp"
#include "io/lammps_data.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"

using namespace gran;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}

io::Trajectory small_trajectory() {
  io::Trajectory t;
  for (int k = 0; k < 2; ++k) {
    Snapshot s;
    s.step = 100 * k; s.time = 0.1 * k; s.phase = k;
    Assembly& a = s.assembly;
    a.cell.H << 4.0 - 0.1 * k, 0, 0, 3.0;
    a.radius = {0.5, 0.75, 0.5};
    for (double r : a.radius) { a.mass.push_back(M_PI * r * r); a.inertia.push_back(0.5 * M_PI * r * r * r * r); }
    a.species = {0, 1, 0};
    a.position = {Vec2(0.5, 0.5), Vec2(1.7, 0.6), Vec2(3.6, 2.9)};
    a.image = {Image{0, 0}, Image{1, -1}, Image{0, 2}};
    a.velocity = {Vec2(0.1, 0), Vec2(0, -0.2), Vec2(0.3, 0.4)};
    a.angular_velocity = {0.01, -0.02, 0.0};
    a.rotation = {0.1, 0.2, 0.3};
    Contact c; c.i = 0; c.j = 1; c.fn = 2.5; c.ft = -0.3; c.overlap = 0.01; c.ut = 1e-4; c.sliding = k == 1;
    Contact d; d.i = 0; d.j = 2; d.shift = {-1, -1}; d.fn = 1.0;
    s.contacts = {c, d};
    s.strain = Vec2(0.01 * k, -0.005 * k);
    s.stress << 1.1, 0.01, 0.01, 0.9;
    s.velocity_gradient << -1e-3, 0, 0, 5e-4;
    if (k == 1) {
      s.movement_increment = 1e-4;
      s.displacement_rate = {Vec2(1, 2), Vec2(3, 4), Vec2(5, 6)};
      s.rotation_rate = {0.5, 0.6, 0.7};
      s.cell_rate << -4, 0, 0, 2;
    }
    t.frames.push_back(s);
    BulkSample b; b.step = 50 * k; b.void_ratio = 0.2 + 0.01 * k; b.fabric << 0.5, 0, 0, 0.5; b.phase = 1;
    t.series.push_back(b);
  }
  t.parameters["probe"] = {{"seed", 7}, {"kappa", 1e4}};
  t.provenance = nlohmann::json::array({{{"tool", "probe"}}});
  return t;
}
}  // namespace

TEST_CASE("SHA-256 matches the FIPS 180-4 example vectors") {
  CHECK(io::sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(io::sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(io::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(io::sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("H5MD trajectory round trip keeps every field") {
  auto t = small_trajectory();
  io::write_trajectory("rt.h5", t, "probe");
  auto r = io::read_trajectory("rt.h5");
  REQUIRE(r.frames.size() == 2);
  for (int k = 0; k < 2; ++k) {
    const auto &a = t.frames[k], &b = r.frames[k];
    CHECK(b.step == a.step);
    CHECK(b.phase == a.phase);
    CHECK(b.assembly.cell.H == a.assembly.cell.H);
    CHECK(b.assembly.position == a.assembly.position);
    CHECK(b.assembly.image == a.assembly.image);
    CHECK(b.assembly.velocity == a.assembly.velocity);
    CHECK(b.assembly.angular_velocity == a.assembly.angular_velocity);
    CHECK(b.assembly.rotation == a.assembly.rotation);
    CHECK(b.assembly.radius == a.assembly.radius);
    CHECK(b.assembly.species == a.assembly.species);
    CHECK(b.stress == a.stress);
    CHECK(b.strain == a.strain);
    CHECK(b.velocity_gradient == a.velocity_gradient);
    REQUIRE(b.contacts.size() == 2);
    CHECK(b.contacts[0].fn == 2.5);
    CHECK(b.contacts[0].ut == 1e-4);
    CHECK(b.contacts[0].sliding == (k == 1));
    CHECK(b.contacts[1].shift == Image{-1, -1});
    CHECK(b.has_movements() == (k == 1));
  }
  CHECK(r.frames[1].displacement_rate[2] == Vec2(5, 6));
  CHECK(r.frames[1].cell_rate(0, 0) == -4);
  REQUIRE(r.series.size() == 2);
  CHECK(r.series[1].void_ratio == Approx(0.21));
  CHECK(r.parameters["probe"]["kappa"] == 1e4);
  CHECK(r.provenance[0]["tool"] == "probe");
  auto one = io::read_frame("rt.h5", -1);
  REQUIRE(one.frames.size() == 1);
  CHECK(one.frames[0].step == 100);
}

TEST_CASE("identical trajectories give identical bytes") {
  auto t = small_trajectory();
  io::write_trajectory("a.h5", t, "probe");
  io::write_trajectory("b.h5", t, "probe");
  CHECK(slurp("a.h5") == slurp("b.h5"));
}

TEST_CASE("foreign, truncated and corrupt files are refused with a clear message") {
  { std::ofstream("text.h5") << "this is not HDF5\n"; }
  CHECK_THROWS_WITH(io::read_trajectory("text.h5"), Catch::Contains("text.h5: not an HDF5 file"));
  CHECK_THROWS_WITH(io::read_trajectory("missing.h5"), Catch::Contains("missing.h5: No such file"));
  {
    io::H5Writer w("plain.h5");
    w.write("/x", std::vector<double>{1, 2, 3});
    w.commit();
  }
  CHECK_THROWS_WITH(io::read_trajectory("plain.h5"), Catch::Contains("not an H5MD file"));
  {
    io::H5Writer w("future.h5");
    w.attr("/h5md", "version", std::vector<std::int32_t>{1, 1});
    w.attr("/h5md/modules/granular", "version", std::vector<std::int32_t>{9, 0});
    w.commit();
  }
  CHECK_THROWS_WITH(io::read_trajectory("future.h5"), Catch::Contains("granular module version 9 is not supported"));
  io::write_trajectory("full.h5", small_trajectory(), "probe");
  std::string bytes = slurp("full.h5");
  { std::ofstream("trunc.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2); }
  CHECK_THROWS_AS(io::read_trajectory("trunc.h5"), cli::DataError);
}

TEST_CASE("invalid contents are refused: negative radius, contact naming a missing particle") {
  auto t = small_trajectory();
  t.frames[0].assembly.radius[1] = -0.5;
  t.frames[1].assembly.radius[1] = -0.5;
  io::write_trajectory("negr.h5", t, "probe");
  CHECK_THROWS_WITH(io::read_trajectory("negr.h5"), Catch::Contains("particle 1 has a non-positive"));
  t = small_trajectory();
  t.frames[1].contacts[1].j = 7;
  io::write_trajectory("badc.h5", t, "probe");
  CHECK_THROWS_WITH(io::read_trajectory("badc.h5"), Catch::Contains("names a missing particle"));
  t = small_trajectory();
  t.frames[0].contacts[0].fn = std::nan("");
  io::write_trajectory("nanf.h5", t, "probe");
  CHECK_THROWS_WITH(io::read_trajectory("nanf.h5"), Catch::Contains("non-finite force"));
}

TEST_CASE("a writer that is not committed leaves no file and keeps the old one") {
  { std::ofstream("keep.h5") << "old"; }
  {
    io::H5Writer w("keep.h5");
    w.write("/x", std::vector<double>{1});
  }  // destroyed without commit
  CHECK(slurp("keep.h5") == "old");
}

TEST_CASE("LAMMPS data: the shipped LAMMPS assembly loads with 2D masses") {
  auto a = io::read_lammps_data(std::string(TEST_DATA_DIR) + "/assembly_dense_mu0.2.data");
  REQUIRE(a.size() == 676);
  int small = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    small += a.species[i] == kSmall;
    // density column is m / (4/3 pi r^3): the disk mass pi r^2 (rho = 1) must come back
    CHECK(a.mass[i] == Approx(M_PI * a.radius[i] * a.radius[i]).epsilon(1e-12));
    CHECK(a.position[i].x() >= 0);
    CHECK(a.position[i].x() < a.cell.H(0, 0));
  }
  CHECK(small == 468);
  CHECK(a.cell.H(0, 0) == Approx(35.666092377677245 - 5.933907622322691));
  double e = a.void_ratio();
  CHECK(e > 0.15);
  CHECK(e < 0.3);
}

TEST_CASE("LAMMPS data: export then import is the identity") {
  auto t = small_trajectory();
  const Assembly& a = t.frames[0].assembly;
  io::write_lammps_data("x.data", a, "test");
  auto b = io::read_lammps_data("x.data");
  REQUIRE(b.size() == a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(b.position[i].x() == Approx(a.position[i].x()));
    CHECK(b.mass[i] == Approx(a.mass[i]));
    CHECK(b.species[i] == a.species[i]);
    CHECK(b.image[i] == a.image[i]);
    CHECK(b.velocity[i].y() == Approx(a.velocity[i].y()));
    CHECK(b.angular_velocity[i] == Approx(a.angular_velocity[i]));
  }
  { std::ofstream("bad.data") << "title\n\n3 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n\nAtoms # sphere\n\n1 1 1.0 1.5 0.1 0.1 0\n"; }
  CHECK_THROWS_WITH(io::read_lammps_data("bad.data"), Catch::Contains("header says 3 atoms"));
}

TEST_CASE("provenance time honours SOURCE_DATE_EPOCH") {
  setenv("SOURCE_DATE_EPOCH", "0", 1);
  CHECK(io::utc_now() == "1970-01-01T00:00:00Z");
  unsetenv("SOURCE_DATE_EPOCH");
  nlohmann::json chain = nlohmann::json::array({{{"tool", "a"}}});
  io::merge_chain(chain, nlohmann::json::array({{{"tool", "a"}}, {{"tool", "b"}}}));
  CHECK(chain.size() == 2);
}

TEST_CASE("an H5MD version other than 1.x is refused") {
  for (const auto& [v, name] : std::vector<std::pair<std::vector<std::int32_t>, std::string>>{
           {{2, 0}, "h5md2.h5"}, {{0, 9}, "h5md0.h5"}, {{1}, "h5md1.h5"}}) {
    io::H5Writer w(name);
    w.attr("/h5md", "version", v);
    w.attr("/h5md/modules/granular", "version", std::vector<std::int32_t>{1, 0});
    w.commit();
  }
  CHECK_THROWS_WITH(io::read_trajectory("h5md2.h5"),
                    "h5md2.h5: H5MD version 2.0 is not supported (this reader understands H5MD 1.x)");
  CHECK_THROWS_WITH(io::check_granular_file("h5md0.h5"), Catch::Contains("H5MD version 0.9 is not supported"));
  CHECK_THROWS_WITH(io::read_frame("h5md1.h5", -1), Catch::Contains("H5MD version 1 is not supported"));
  // our own files (H5MD 1.1) pass
  io::write_trajectory("h5md11.h5", small_trajectory(), "probe");
  CHECK_NOTHROW(io::check_granular_file("h5md11.h5"));
}

// formats room: H5MD round trip, validation of foreign/corrupt files, byte-identical writes, the
// H5MD 1.1 layout and the XDMF views, LAMMPS data interoperability.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

#include "base/errors.hpp"
#include "formats/h5md.hpp"
#include "formats/lammps_data.hpp"
#include "io/h5.hpp"

using namespace gran;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}

h5md::Trajectory small_trajectory() {
  h5md::Trajectory t;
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

TEST_CASE("H5MD trajectory round trip keeps every field") {
  auto t = small_trajectory();
  h5md::write_trajectory("rt.h5", t, "probe");
  auto r = h5md::read_trajectory("rt.h5");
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
  auto one = h5md::read_frame("rt.h5", -1);
  REQUIRE(one.frames.size() == 1);
  CHECK(one.frames[0].step == 100);
}

TEST_CASE("identical trajectories give identical bytes") {
  auto t = small_trajectory();
  h5md::write_trajectory("a.h5", t, "probe");
  h5md::write_trajectory("b.h5", t, "probe");
  CHECK(slurp("a.h5") == slurp("b.h5"));
}

TEST_CASE("foreign, truncated and corrupt files are refused with a clear message") {
  { std::ofstream("text.h5") << "this is not HDF5\n"; }
  CHECK_THROWS_WITH(h5md::read_trajectory("text.h5"), Catch::Contains("text.h5: not an HDF5 file"));
  CHECK_THROWS_WITH(h5md::read_trajectory("missing.h5"), Catch::Contains("missing.h5: No such file"));
  {
    io::H5Writer w("plain.h5");
    w.write("/x", std::vector<double>{1, 2, 3});
    w.commit();
  }
  CHECK_THROWS_WITH(h5md::read_trajectory("plain.h5"), Catch::Contains("not an H5MD file"));
  {
    io::H5Writer w("future.h5");
    w.attr("/h5md", "version", std::vector<std::int32_t>{1, 1});
    w.attr("/h5md/modules/granular", "version", std::vector<std::int32_t>{9, 0});
    w.commit();
  }
  CHECK_THROWS_WITH(h5md::read_trajectory("future.h5"), Catch::Contains("granular module version 9 is not supported"));
  h5md::write_trajectory("full.h5", small_trajectory(), "probe");
  std::string bytes = slurp("full.h5");
  { std::ofstream("trunc.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2); }
  CHECK_THROWS_AS(h5md::read_trajectory("trunc.h5"), DataError);
}

TEST_CASE("invalid contents are refused: negative radius, contact naming a missing particle") {
  auto t = small_trajectory();
  t.frames[0].assembly.radius[1] = -0.5;
  t.frames[1].assembly.radius[1] = -0.5;
  h5md::write_trajectory("negr.h5", t, "probe");
  CHECK_THROWS_WITH(h5md::read_trajectory("negr.h5"), Catch::Contains("particle 1 has a non-positive"));
  t = small_trajectory();
  t.frames[1].contacts[1].j = 7;
  h5md::write_trajectory("badc.h5", t, "probe");
  CHECK_THROWS_WITH(h5md::read_trajectory("badc.h5"), Catch::Contains("names a missing particle"));
  t = small_trajectory();
  t.frames[0].contacts[0].fn = std::nan("");
  h5md::write_trajectory("nanf.h5", t, "probe");
  CHECK_THROWS_WITH(h5md::read_trajectory("nanf.h5"), Catch::Contains("non-finite force"));
}

TEST_CASE("LAMMPS data: the shipped LAMMPS assembly loads with 2D masses") {
  auto a = lammps::read_data(std::string(TEST_DATA_DIR) + "/assembly_dense_mu0.2.data");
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
  lammps::write_data("x.data", a, "test");
  auto b = lammps::read_data("x.data");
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
  CHECK_THROWS_WITH(lammps::read_data("bad.data"), Catch::Contains("header says 3 atoms"));
}

TEST_CASE("an H5MD version other than 1.x is refused") {
  for (const auto& [v, name] : std::vector<std::pair<std::vector<std::int32_t>, std::string>>{
           {{2, 0}, "h5md2.h5"}, {{0, 9}, "h5md0.h5"}, {{1}, "h5md1.h5"}}) {
    io::H5Writer w(name);
    w.attr("/h5md", "version", v);
    w.attr("/h5md/modules/granular", "version", std::vector<std::int32_t>{1, 0});
    w.commit();
  }
  CHECK_THROWS_WITH(h5md::read_trajectory("h5md2.h5"),
                    "h5md2.h5: H5MD version 2.0 is not supported (this reader understands H5MD 1.x)");
  CHECK_THROWS_WITH(h5md::check_granular_file("h5md0.h5"), Catch::Contains("H5MD version 0.9 is not supported"));
  CHECK_THROWS_WITH(h5md::read_frame("h5md1.h5", -1), Catch::Contains("H5MD version 1 is not supported"));
  // our own files (H5MD 1.1) pass
  h5md::write_trajectory("h5md11.h5", small_trajectory(), "probe");
  CHECK_NOTHROW(h5md::check_granular_file("h5md11.h5"));
}

namespace {
using io::Shape;
// HDF5 facts a reader of the file sees (C API: the toolkit's reader hides them).
struct H5Facts {
  hid_t f;
  explicit H5Facts(const std::string& p) : f(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
  ~H5Facts() { H5Fclose(f); }
  H5S_class_t attr_space(const char* obj, const char* name) const {
    hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT), s = H5Aget_space(a);
    H5S_class_t c = H5Sget_simple_extent_type(s);
    H5Sclose(s); H5Aclose(a);
    return c;
  }
  bool attr_is_vlen(const char* obj, const char* name) const {
    hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT), t = H5Aget_type(a);
    bool v = H5Tis_variable_str(t) > 0;
    H5Tclose(t); H5Aclose(a);
    return v;
  }
  // chunk dims and maximum dims of a dataset
  std::pair<Shape, Shape> chunk(const char* ds) const {
    hid_t d = H5Dopen2(f, ds, H5P_DEFAULT), p = H5Dget_create_plist(d), s = H5Dget_space(d);
    int nd = H5Sget_simple_extent_ndims(s);
    Shape c(nd, 0), dims(nd), mx(nd);
    if (H5Pget_layout(p) == H5D_CHUNKED) H5Pget_chunk(p, nd, c.data());
    H5Sget_simple_extent_dims(s, dims.data(), mx.data());
    H5Sclose(s); H5Pclose(p); H5Dclose(d);
    return {c, mx};
  }
};

h5md::Trajectory trajectory_of(std::size_t N, std::size_t T) {
  h5md::Trajectory t;
  for (std::size_t k = 0; k < T; ++k) {
    Snapshot s;
    s.step = 10 * static_cast<long>(k); s.time = 0.5 * k; s.phase = 1;
    s.strain = Vec2(0.01 * k, 0);
    Assembly& a = s.assembly;
    a.cell.H << 40, 0, 0, 30;
    for (std::size_t i = 0; i < N; ++i) {
      a.radius.push_back(0.5); a.mass.push_back(M_PI / 4); a.inertia.push_back(M_PI / 32); a.species.push_back(0);
      a.position.emplace_back(0.1 * i, 0.01 * k); a.image.push_back({0, 0});
      a.velocity.emplace_back(k, i); a.angular_velocity.push_back(0); a.rotation.push_back(0);
    }
    for (std::size_t c = 0; c < k + 1; ++c) {  // frame k has k + 1 contacts
      Contact ct; ct.i = static_cast<int>(c); ct.j = static_cast<int>(c + 1); ct.fn = 100.0 * k + c;
      s.contacts.push_back(ct);
    }
    t.frames.push_back(s);
  }
  return t;
}
}  // namespace

TEST_CASE("H5MD 1.1: box dimension is a scalar integer, author settable, units module with unit strings") {
  auto t = small_trajectory();
  h5md::write_trajectory("anon.h5", t, "probe");
  t.author = "A. Researcher";
  h5md::write_trajectory("named.h5", t, "probe");
  io::H5Reader a("anon.h5"), r("named.h5");
  CHECK(a.attr_string("/h5md/author", "name") == h5md::kUnknownAuthor);
  CHECK(r.attr_string("/h5md/author", "name") == "A. Researcher");
  CHECK(h5md::read_trajectory("named.h5").author == "A. Researcher");
  H5Facts f("named.h5");
  CHECK(f.attr_space("/particles/all/box", "dimension") == H5S_SCALAR);
  CHECK(r.attr_ints("/particles/all/box", "dimension") == std::vector<std::int64_t>{2});
  CHECK(r.attr_ints("/h5md/modules/units", "version") == std::vector<std::int64_t>{1, 0});
  CHECK(f.attr_is_vlen("/h5md/modules/units", "system"));
  CHECK(f.attr_is_vlen("/particles/all/position/value", "unit"));
  CHECK(r.attr_string("/particles/all/position/value", "unit") == "d_s");
  CHECK(r.attr_string("/particles/all/position/time", "unit") == "t0");
  CHECK(r.attr_string("/particles/all/velocity/value", "unit") == "d_s t0-1");
  CHECK(r.attr_string("/particles/all/mass", "unit") == "rho d_s+2");
  CHECK(r.attr_string("/contacts/normal_force", "unit") == "p0 d_s");
  CHECK(r.attr_string("/frames/stress", "unit") == "p0");
  // every unit attribute of the file is an H5MD unit string over our symbols (no "length" words)
  std::vector<std::string> units;
  H5Ovisit(f.f, H5_INDEX_NAME, H5_ITER_INC,
           [](hid_t o, const char* name, const H5O_info_t* info, void* op) -> herr_t {
             if (info->type == H5O_TYPE_DATASET && H5Aexists_by_name(o, name, "unit", H5P_DEFAULT) > 0)
               static_cast<std::vector<std::string>*>(op)->push_back(name);
             return 0;
           },
           &units);
  REQUIRE(units.size() > 30);
  const std::regex factor("(1|(d_s|rho|p0|t0|rad)([+-][1-9][0-9]*)?)");
  for (auto& ds : units) {
    std::istringstream is(r.attr_string("/" + ds, "unit"));
    std::string tok;
    while (is >> tok) {
      INFO(ds + ": unit factor '" + tok + "'");
      CHECK(std::regex_match(tok, factor));
    }
  }
}

TEST_CASE("H5MD 1.1: time series have an unlimited time axis and one frame per chunk") {
  h5md::write_trajectory("big.h5", trajectory_of(300, 3), "probe");  // a frame of positions: 4800 bytes
  H5Facts f("big.h5");
  auto [c, mx] = f.chunk("/particles/all/position/value");
  CHECK(c == Shape{1, 300, 2});
  CHECK(mx[0] == H5S_UNLIMITED);
  CHECK(f.chunk("/particles/all/angular_velocity/value").first == Shape{1, 300});  // 2400 bytes: 1 frame
  CHECK(f.chunk("/particles/all/box/edges/value").first == Shape{256, 2});         // small rows: 4 KiB
  CHECK(f.chunk("/particles/all/position/time").second[0] == H5S_UNLIMITED);
  CHECK(f.chunk("/contacts/normal_force").second[0] == H5S_UNLIMITED);
  h5md::write_trajectory("few.h5", trajectory_of(3, 3), "probe");  // 48 bytes a frame: 85 frames a chunk
  CHECK(H5Facts("few.h5").chunk("/particles/all/position/value").first == Shape{85, 3, 2});
}

TEST_CASE("read_frame reads frame k alone, contacts included, equal to the full read") {
  h5md::write_trajectory("frames.h5", trajectory_of(300, 4), "probe");
  auto all = h5md::read_trajectory("frames.h5");
  for (long k : {0L, 2L, -1L}) {
    auto one = h5md::read_frame("frames.h5", k);
    REQUIRE(one.frames.size() == 1);
    const auto& want = all.frames[k < 0 ? 3 : k];
    const auto& got = one.frames[0];
    CHECK(got.step == want.step);
    CHECK(got.assembly.position == want.assembly.position);
    CHECK(got.assembly.velocity == want.assembly.velocity);
    CHECK(got.strain == want.strain);
    REQUIRE(got.contacts.size() == want.contacts.size());
    for (std::size_t c = 0; c < got.contacts.size(); ++c) CHECK(got.contacts[c].fn == want.contacts[c].fn);
  }
  CHECK(h5md::read_frame("frames.h5", 2).frames[0].contacts.back().fn == 202.0);  // hand value: 100 k + c
  CHECK(h5md::read_frame("frames.h5", 2).frames[0].assembly.position[5] == Vec2(0.5, 0.02));
  CHECK_THROWS_WITH(h5md::read_frame("frames.h5", 4), Catch::Contains("frame 4 out of range (file has 4)"));
}

TEST_CASE("a file of the previous layout (granular 1.0: one chunk, fixed shape, unit words) still reads") {
  const std::string old = std::string(TEST_DATA_DIR) + "/layout-1.0.h5";
  io::H5Reader r(old);
  REQUIRE(r.attr_ints("/h5md/modules/granular", "version") == std::vector<std::int64_t>{1, 0});
  auto t = h5md::read_trajectory(old);
  auto want = small_trajectory();
  REQUIRE(t.frames.size() == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(t.frames[k].assembly.position == want.frames[k].assembly.position);
    CHECK(t.frames[k].assembly.image == want.frames[k].assembly.image);
    CHECK(t.frames[k].contacts.size() == 2);
  }
  CHECK(h5md::read_frame(old, 1).frames[0].contacts[0].sliding);
  CHECK(t.author == "granular-toolkit user");
}

TEST_CASE("XDMF views: frame k of the particle arrays as datasets of their own") {
  h5md::write_trajectory("views.h5", trajectory_of(4, 3), "probe");
  io::H5Reader r("views.h5");
  Shape s;
  auto x = r.read_double("/xdmf/frame2/position", &s);
  CHECK(s == Shape{4, 2});
  CHECK(x == std::vector<double>{0, 0.02, 0.1, 0.02, 0.2, 0.02, 0.30000000000000004, 0.02});
  CHECK(r.read_double("/xdmf/frame1/velocity")[7] == 3.0);  // particle 3, v = (k, i)
  CHECK(r.read_int64("/xdmf/vertices", &s) == std::vector<std::int64_t>{0, 1, 2, 3});
  CHECK(s == Shape{4, 1});
}

TEST_CASE("loading-path strain: eps11 forward, 2 eps_max - eps11 in the reversal (hand values)") {
  auto t = trajectory_of(2, 5);
  const double e[] = {0.0, 0.1, 0.3, 0.2, 0.05};  // forward to 30 %, back to 5 %
  for (int k = 0; k < 5; ++k) t.frames[k].strain = Vec2(e[k], 0);
  auto s = h5md::path_strain_percent(t);
  REQUIRE(s.size() == 5);
  CHECK(s[1] == Approx(10));
  CHECK(s[2] == Approx(30));
  CHECK(s[3] == Approx(40));
  CHECK(s[4] == Approx(55));  // 2 * 30 - 5
}

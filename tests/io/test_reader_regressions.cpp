// Regression tests of the file readers against corrupt input (tests/fuzz/README.md): each case
// is one mutation of a valid file of the fuzz seeds (tests/fuzz/seeds.hpp) that once ran a
// reader or its consumer out of bounds, into undefined behaviour, or past a promise; each must
// now end in a DataError (std::runtime_error for the DEM state) naming what is wrong.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "../fuzz/seeds.hpp"
#include "base/errors.hpp"
#include "dem/biaxial.hpp"
#include "dem/system.hpp"
#include "formats/lammps_data.hpp"
#include "formats/micro_file.hpp"
#include "formats/voids_file.hpp"
#include "io/h5.hpp"
#include "micro/micro.hpp"
#include "topology/topology.hpp"

using namespace gran;
using Catch::Contains;

namespace {

std::string write_voids() {
  const std::string p = fuzz::scratch_path("voids.h5");
  voids_file::write(p, fuzz::seed_voids_frames(fuzz::seed_trajectory(true)), "test");
  return p;
}

std::string write_micro() {
  const std::string p = fuzz::scratch_path("micro.h5");
  micro_file::write(p, fuzz::seed_micro_frames(fuzz::seed_trajectory(true)), "test");
  return p;
}

std::string write_trajectory() {
  const std::string p = fuzz::scratch_path("trajectory.h5");
  h5md::write_trajectory(p, fuzz::seed_trajectory(true), "test");
  return p;
}

// Replaces dataset `ds` of file `path` by `values` with dimensions `dims` (int64 or double).
template <class T>
void replace(const std::string& path, const std::string& ds, const std::vector<T>& values, std::vector<hsize_t> dims) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(fid >= 0);
  const bool is_int = std::is_integral<T>::value;
  fuzz::detail::recreate(fid, ds, is_int ? H5T_STD_I64LE : H5T_IEEE_F64LE, dims,
                         is_int ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE, values.data());
  H5Fclose(fid);
}

std::vector<std::int64_t> ints(const std::string& path, const std::string& ds) {
  return io::H5Reader(path).read_int64(ds);
}

}  // namespace

TEST_CASE("voids file: offsets that decrease or do not start at 0 are refused", "[io][corrupt]") {
  const std::string p = write_voids();
  REQUIRE_NOTHROW(voids_file::read(p));
  std::vector<std::int64_t> po = ints(p, "/voids/particles/offset");
  REQUIRE(po == std::vector<std::int64_t>{0, 24, 48});
  replace(p, "/voids/particles/offset", std::vector<std::int64_t>{0, 50, 48}, {3});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("/voids/particles/offset decreases at frame 1"));
  replace(p, "/voids/particles/offset", std::vector<std::int64_t>{-4, 24, 48}, {3});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("/voids/particles/offset does not start at 0"));
}

TEST_CASE("voids file: a per-row array one row short is refused", "[io][corrupt]") {
  for (const char* ds : {"/voids/faces/flag", "/voids/particles/degree", "/voids/faces/solid_area"}) {
    const std::string p = write_voids();
    io::Shape sh;
    std::vector<double> v = io::H5Reader(p).read_double(ds, &sh);
    v.pop_back();
    replace(p, ds, v, {v.size()});
    INFO(ds);
    CHECK_THROWS_WITH(voids_file::read(p), Contains("array lengths disagree with the offsets"));
  }
}

TEST_CASE("voids file: invariants with one value too few, or counts that disagree with the arrays", "[io][corrupt]") {
  std::string p = write_voids();
  replace(p, "/voids/invariants/n_nodes", std::vector<double>{24}, {1});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("n_nodes has not one value per frame"));
  p = write_voids();
  replace(p, "/voids/invariants/n_links", std::vector<double>{73, 72}, {2});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("invariants disagree"));
  p = write_voids();
  replace(p, "/voids/invariants/n_faces", std::vector<double>{NAN, 48}, {2});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("invariant not an integer"));
}

TEST_CASE("voids file: a face walk that starts past the walks is refused", "[io][corrupt]") {
  // extract-micro reads boundary[face_start[f]] first: start = number of walks was read past the end
  const std::string p = write_voids();
  std::vector<std::int64_t> fs = ints(p, "/voids/faces/boundary_start");
  const std::size_t nb = ints(p, "/voids/boundary/offset")[1];
  fs[0] = static_cast<std::int64_t>(nb);
  replace(p, "/voids/faces/boundary_start", fs, {fs.size()});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("face start out of range in frame 0"));
}

TEST_CASE("micro file: decreasing offsets are refused by both readers", "[io][corrupt]") {
  const std::string p = write_micro();
  std::vector<std::int64_t> o = ints(p, "/micro/contacts/offset");
  REQUIRE(o == std::vector<std::int64_t>{0, 72, 144});
  replace(p, "/micro/contacts/offset", std::vector<std::int64_t>{0, 150, 144}, {3});
  const auto f = micro_file::open(p);
  CHECK_THROWS_WITH(micro_file::frame(f, "contacts/orientation", 1), Contains("decreases at frame 1"));
  CHECK_THROWS_WITH(micro_file::read_quantity(p, "contacts/orientation"), Contains("decreases at frame 1"));
}

TEST_CASE("micro file: a NaN phase and a joint naming a number are refused", "[io][corrupt]") {
  std::string p = write_micro();
  replace(p, "/micro/phase", std::vector<double>{NAN, 1}, {2});
  CHECK_THROWS_WITH(micro_file::open(p), Contains("/micro/phase holds a non-integer value"));
  p = write_micro();
  {
    const hid_t fid = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t g = H5Gopen2(fid, "/micro", H5P_DEFAULT);
    fuzz::detail::set_string_attr(g, "joints", "{\"contacts/force\": [1, 2]}", false);
    H5Gclose(g);
    H5Fclose(fid);
  }
  CHECK_THROWS_WITH(micro_file::open(p), Contains("members must be dataset names"));
}

TEST_CASE("H5MD: a string dataset or attribute holding two strings is refused", "[io][corrupt]") {
  // one fixed-length read into a buffer of one string overran it by the second
  const std::string p = write_trajectory();
  {
    const hid_t fid = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const std::string two = std::string(12, 'x') + std::string(12, 'y');
    const hid_t t = fuzz::detail::fixed_string(12);
    fuzz::detail::recreate(fid, "/provenance", t, {2}, t, two.data());
    H5Tclose(t);
    H5Fclose(fid);
  }
  CHECK_THROWS_WITH(h5md::read_trajectory(p), Contains("/provenance is not a single string"));
}

TEST_CASE("H5MD: a dataset declaring more values than it stores is refused before allocating", "[io][corrupt]") {
  const std::string p = write_trajectory();
  {
    const hid_t fid = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(fid, "/particles/all/radius", H5P_DEFAULT);
    const hsize_t huge = hsize_t(1) << 40;  // 8 TiB of doubles, never written (no storage)
    const hid_t sp = H5Screate_simple(1, &huge, nullptr);
    const hid_t d = H5Dcreate2(fid, "/particles/all/radius", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(d >= 0);
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(fid);
  }
  CHECK_THROWS_WITH(h5md::read_trajectory(p), Contains("/particles/all/radius declares 1099511627776 values but stores 0 bytes"));
}

TEST_CASE("a legitimately compressible field read into a wider type is not taken for a corrupt one", "[io][corrupt]") {
  // The winding numbers of a 10,816-disk study's voids: 361,056 int32 values, nearly all 0, which
  // shuffle + deflate store in ~1.7 kB (~800:1 of their 4-byte file type, inside deflate's
  // 1032:1). Read as int64 they are 2.9 MB; the old bound counted the memory type's bytes and
  // refused the file as "truncated or corrupt".
  const std::string p = fuzz::scratch_path("compressible.h5");
  const std::size_t n = 600000;  // more than the study's 361,056: deeper into the regime
  std::vector<std::int32_t> v(n, 0);
  for (std::size_t k = 0; k < n; k += 99991) v[k] = 1;
  {
    io::H5Writer w(p);
    w.write("/winding", v, {n / 2, 2});
    w.commit();
  }
  {  // the case is in the regime the old bound refused: 8-byte values beyond 1032 x stored + 1 MiB
    const hid_t fid = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(fid, "/winding", H5P_DEFAULT);
    const hsize_t stored = H5Dget_storage_size(d);
    H5Dclose(d);
    H5Fclose(fid);
    CHECK(n * sizeof(std::int64_t) > 1032 * stored + (hsize_t(1) << 20));
    CHECK(n * sizeof(std::int32_t) <= 1032 * stored + (hsize_t(1) << 20));
  }
  io::H5Reader r(p);
  io::Shape shape;
  const std::vector<std::int64_t> back = r.read_int64("/winding", &shape);
  REQUIRE(back.size() == n);
  CHECK(shape == io::Shape{n / 2, 2});
  CHECK(back[0] == 1);
  CHECK(back[1] == 0);
  CHECK(back[99991] == 1);
  std::remove(p.c_str());
}

TEST_CASE("H5MD: a bulk series stress of shape [S][1][1] is refused", "[io][corrupt]") {
  const std::string p = write_trajectory();
  replace(p, "/observables/stress/value", std::vector<double>{1, 2}, {2, 1, 1});
  CHECK_THROWS_WITH(h5md::read_trajectory(p), Contains("/observables/stress/value must be [S][2][2]"));
}

TEST_CASE("LAMMPS data: infinite boxes, far-away atoms and vanishing masses are refused", "[io][corrupt]") {
  const std::string head = "title\n\n2 atoms\n1 atom types\n";
  const std::string atoms = "\nAtoms # sphere\n\n1 1 1 1.5 0.5 0.5 0\n2 1 1 1.5 1.5 0.5 0\n";
  const std::string p = fuzz::scratch_path("in.data");
  auto read = [&](const std::string& text) {
    std::ofstream(p) << text;
    return lammps::read_data(p);
  };
  REQUIRE(read(head + "0 4 xlo xhi\n0 4 ylo yhi\n" + atoms).size() == 2);
  CHECK_THROWS_WITH(read(head + "-1e308 1e308 xlo xhi\n0 4 ylo yhi\n" + atoms), Contains("non-finite box bounds"));
  CHECK_THROWS_WITH(read(head + "0 4 xlo xhi\n0 4 ylo yhi\n\nAtoms\n\n1 1 1 1.5 1e300 0.5 0\n2 1 1 1.5 1.5 0.5 0\n"),
                    Contains("atom 1 lies implausibly far outside the box"));
  CHECK_THROWS_WITH(read(head + "0 4 xlo xhi\n0 4 ylo yhi\n\nAtoms\n\n1 1 1e-300 1.5 0.5 0.5 0\n2 1 1 1.5 1.5 0.5 0\n"),
                    Contains("zero or non-finite mass or inertia"));
}

TEST_CASE("DEM state: every length field shortened by one element is refused", "[io][corrupt]") {
  // A state of 3 disks, 3 listed pairs. For each 8-byte field equal to 3 (a vector length of the
  // particle or pair arrays) the length is decreased and one element removed, for elements of
  // 1, 4 and 8 bytes: the result must be refused (the state's reader checked the lengths of 5
  // of its 31 arrays: 23 of these states were accepted, and the next step read past them).
  Assembly a;
  a.cell.H << 4, 0, 0, 4;
  a.position = {Vec2(1, 1), Vec2(1.95, 1), Vec2(1.5, 1.8)};
  a.radius = {0.5, 0.5, 0.5};
  for (double r : a.radius) {
    a.mass.push_back(M_PI * r * r);
    a.inertia.push_back(0.5 * M_PI * r * r * r * r);
    a.species.push_back(0);
  }
  a.velocity.assign(3, Vec2::Zero());
  a.angular_velocity.assign(3, 0.0);
  a.rotation.assign(3, 0.0);
  a.image.assign(3, Image{0, 0});
  dem::DemParams prm;
  prm.skin = 0.1;
  dem::DemSystem s(a, prm);
  s.step();
  REQUIRE(s.pair_count() == 3);
  std::vector<char> buf;
  s.serialize(buf);
  int tried = 0, accepted = 0;
  for (std::size_t o = 0; o + 8 <= buf.size(); ++o) {
    std::uint64_t len;
    std::memcpy(&len, buf.data() + o, 8);
    if (len != 3) continue;
    for (std::size_t es : {1, 4, 8}) {
      if (o + 8 + es > buf.size()) continue;
      std::vector<char> b(buf);
      const std::uint64_t shorter = 2;
      std::memcpy(b.data() + o, &shorter, 8);
      b.erase(b.begin() + static_cast<long>(o + 8), b.begin() + static_cast<long>(o + 8 + es));
      dem::DemSystem t;
      std::size_t off = 0;
      ++tried;
      try {
        t.deserialize(b, off);
        ++accepted;
        t.step();  // (under the sanitizers: must stay inside the arrays)
      } catch (const std::runtime_error&) {
      }
    }
  }
  CHECK(tried > 60);
  CHECK(accepted == 0);
}

TEST_CASE("DEM state: empty arrays (no listed pairs) round-trip", "[io][corrupt]") {
  // found by fuzz_checkpoint: an empty vector was read by memcpy into its null data()
  // (undefined behaviour, reported by UBSan under make check-sanitize)
  Assembly a;
  a.cell.H << 10, 0, 0, 10;
  a.position = {Vec2(1, 1), Vec2(6, 6)};
  a.radius = {0.5, 0.5};
  for (double r : a.radius) {
    a.mass.push_back(M_PI * r * r);
    a.inertia.push_back(0.5 * M_PI * r * r * r * r);
    a.species.push_back(0);
  }
  a.velocity.assign(2, Vec2::Zero());
  a.angular_velocity.assign(2, 0.0);
  a.rotation.assign(2, 0.0);
  a.image.assign(2, Image{0, 0});
  dem::DemSystem s(a, dem::DemParams{});
  REQUIRE(s.pair_count() == 0);
  std::vector<char> buf, again;
  s.serialize(buf);
  dem::DemSystem t;
  std::size_t off = 0;
  t.deserialize(buf, off);
  CHECK(off == buf.size());
  t.serialize(again);
  CHECK(again == buf);
}

TEST_CASE("voids file: an image shift of -2^31 is refused", "[io][corrupt]") {
  // found by fuzz_voids (UBSan, 9475 executions): the reverse half-edge negates the link's shift
  const std::string p = write_voids();
  std::vector<std::int64_t> sh = ints(p, "/voids/links/shift");
  sh[0] = -2147483648LL;
  replace(p, "/voids/links/shift", sh, {sh.size() / 2, 2});
  CHECK_THROWS_WITH(voids_file::read(p), Contains("links/shift holds an implausible image shift"));
}

TEST_CASE("biaxial checkpoint state with a particle 1e23 cells away is refused", "[io][corrupt]") {
  // the input fuzz_checkpoint found (UBSan, 2405 executions): its next step's wrap cast the
  // reduced coordinate to int
  std::ifstream in(std::string(TEST_DATA_DIR) + "/fuzz_checkpoint_far_position.bin", std::ios::binary);
  const std::vector<char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(b.size() > 1000);
  dem::BiaxialRun run;
  std::size_t off = 0;
  CHECK_THROWS_WITH(run.deserialize(b, off), Contains("particle state"));
}

TEST_CASE("biaxial checkpoint state whose particle diverges in the next steps stops with an error", "[io][corrupt]") {
  // the input fuzz_checkpoint found (UBSan, 4880 executions): a finite but huge velocity moved a
  // particle 5e90 cells away within 3 steps, and the neighbour rebuild cast that to int
  std::ifstream in(std::string(TEST_DATA_DIR) + "/fuzz_checkpoint_diverged_velocity.bin", std::ios::binary);
  const std::vector<char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(b.size() > 1000);
  dem::BiaxialRun run;
  std::size_t off = 0;
  run.deserialize(b, off);
  CHECK_THROWS_WITH(run.advance(3), Contains("the state diverged"));
}

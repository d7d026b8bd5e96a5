// micro/1: what the writer puts in is what the typed reader gives back, frame by frame; a file
// of another schema is refused naming the file and the schema.
#include <catch2/catch.hpp>

#include <hdf5.h>

#include "base/errors.hpp"
#include "formats/micro_file.hpp"
#include "fuzz/seeds.hpp"
#include "micro/quantities.hpp"
#include "topology/topology.hpp"

using namespace gran;
using Catch::Contains;

namespace {

micro_file::Frames seed_frames() { return fuzz::seed_micro_frames(fuzz::seed_trajectory(true)); }

template <class V>
void check_column(const micro_file::MicroFile& r, const std::string& q, std::size_t k, const V& want) {
  const Eigen::MatrixXd X = micro_file::frame(r, q, k);
  REQUIRE(X.cols() == 1);
  REQUIRE(std::size_t(X.rows()) == want.size());
  for (std::size_t i = 0; i < want.size(); ++i) CHECK(X(Eigen::Index(i), 0) == double(want[i]));
}

}  // namespace

TEST_CASE("micro/1: write then read gives the frames back", "[formats]") {
  const micro_file::Frames f = seed_frames();
  REQUIRE(f.micro.size() == 2);
  const std::string p = fuzz::scratch_path("roundtrip-micro.h5");
  micro_file::write(p, f, "test");
  const micro_file::MicroFile r = micro_file::open(p);
  REQUIRE(r.frames() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(r.phase[k] == f.phase[k]);
    CHECK(r.eps11[k] == f.strain[k].x());
    CHECK(r.eps22[k] == f.strain[k].y());
    CHECK(r.has_movements[k] == 1);
    const micro::Micro& m = f.micro[k];
    REQUIRE(m.contacts.contact.size() > 0);
    check_column(r, "particles/id", k, m.particles.id);
    check_column(r, "particles/stress_pressure", k, m.particles.stress_pressure);
    check_column(r, "particles/spin", k, m.particles.spin);
    check_column(r, "voids/valence", k, m.voids.valence);
    check_column(r, "voids/rotation", k, m.voids.rotation);
    check_column(r, "contacts/orientation", k, m.contacts.orientation);
    check_column(r, "contacts/normal_force", k, m.contacts.normal_force);
    // a [rows][2] dataset: two columns per row
    const Eigen::MatrixXd J = micro_file::frame(r, "contacts/journal", k);
    REQUIRE(J.cols() == 2);
    REQUIRE(std::size_t(J.rows()) == m.contacts.journal.size());
    for (std::size_t i = 0; i < m.contacts.journal.size(); ++i) {
      CHECK(J(Eigen::Index(i), 0) == m.contacts.journal[i][0]);
      CHECK(J(Eigen::Index(i), 1) == m.contacts.journal[i][1]);
    }
  }
  // joints as written: the members of quantities.hpp's kJoints
  for (const auto& j : micro::kJoints) {
    std::vector<std::string> want;
    for (auto m : j.members)
      if (!m.empty()) want.emplace_back(m);
    CHECK(r.joints.at(std::string(j.name)) == want);
  }
  // the one-quantity view of study-report: first column of each frame with its strain
  const micro_file::QuantityFrames q = micro_file::read_quantity(p, "voids/void_ratio");
  REQUIRE(q.values.size() == 2);
  CHECK(q.strain[1] == f.strain[1].x());
  CHECK(q.phase[1] == f.phase[1]);
  CHECK(q.values[1] == f.micro[1].voids.void_ratio);
}

TEST_CASE("micro/1: a file of another schema is refused naming the file", "[formats]") {
  const std::string p = fuzz::scratch_path("schema-micro.h5");
  micro_file::write(p, seed_frames(), "test");
  {
    const hid_t fid = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t g = H5Gopen2(fid, "/micro", H5P_DEFAULT);
    fuzz::detail::set_string_attr(g, "schema", "micro/2", false);
    H5Gclose(g);
    H5Fclose(fid);
  }
  CHECK_THROWS_AS(micro_file::open(p), DataError);
  CHECK_THROWS_WITH(micro_file::open(p), Contains(p + ": /micro@schema is 'micro/2'"));
  // and a trajectory is not a micro file
  const std::string t = fuzz::scratch_path("not-micro.h5");
  h5md::write_trajectory(t, fuzz::seed_trajectory(true), "test");
  CHECK_THROWS_WITH(micro_file::open(t), Contains(t + ": no /micro group"));
}

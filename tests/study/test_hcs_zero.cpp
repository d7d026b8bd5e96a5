// The H^cs reaches-zero analysis of the study room on a hand-made entropy document (the values
// of tests/stats/test_tool.sh's first curve), and the boxes file written and read back.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <unistd.h>

#include "base/errors.hpp"
#include "formats/boxes_file.hpp"
#include "study/hcs_zero.hpp"

using namespace gran;
using Catch::Contains;
using json = nlohmann::json;

namespace {

std::string temp_path(const char* name) {
  const char* base = std::getenv("TMPDIR");
  return std::string(base && *base ? base : "/tmp") + "/gran-study-test-" + std::to_string(::getpid()) + "-" + name;
}

entropy_file::Document curve() {
  entropy_file::Document d;
  d.parameters = {{"resolved", {{"q_cs_frames", {{"forward", {{"frames", json::array({{{"recorded_strain_pct", 20.0}},
                                                                                        {{"recorded_strain_pct", 25.0}}})}}}}}}}};
  const double e[6] = {0.01, 0.05, 0.10, 0.15, 0.20, 0.25};
  const double lo[6] = {-2, -0.3, -0.4, -0.1, -0.05, -0.02}, hi[6] = {-1, 0.01, -0.05, 0.02, 0.03, 0.01};
  for (int k = 0; k < 6; ++k) {
    entropy_file::Record r;
    r.quantity = "contacts/force";
    r.estimator = "knn";
    r.phase = 1;
    r.strain = e[k];
    r.H_cs = 0.5 * (lo[k] + hi[k]);
    r.H_cs_ci = std::array<double, 2>{lo[k], hi[k]};
    d.results.push_back(r);
  }
  entropy_file::Record none = d.results[0];  // KL = inf: no H^cs, counted without CI
  none.strain = 0.30;
  none.H_cs.reset();
  none.H_cs_ci.reset();
  d.results.push_back(none);
  entropy_file::Record prep = d.results[0];  // preparation: not on the loading path
  prep.phase = 0;
  d.results.push_back(prep);
  return d;
}

}  // namespace

TEST_CASE("H^cs reaches zero at the first snapshot of the final covering run", "[study]") {
  const auto z = study::hcs_reaches_zero({{"dense", "e.json", curve()}});
  REQUIRE(z.rows.size() == 1);
  const auto& r = z.rows[0];
  CHECK(r.density == "dense");
  CHECK(r.file == "e.json");
  CHECK(r.phase == 1);
  // single touch at 5 %, excluded at 10 %, covered from 15 % on
  CHECK(r.reach.reached);
  CHECK(r.reach.strain == 0.15);
  CHECK(r.reach.last_excluding == 0.10);
  CHECK(r.reach.first_touch == 0.05);
  CHECK(r.reach.covering_run == 3);
  CHECK(r.reach.snapshots == 6);
  CHECK(r.reach.skipped == 1);
  CHECK_FALSE(r.in_reference_window);  // 15 % is before the q^cs window 20-25 %
  // before the window: 1, 5, 10, 15 % -> reached at 15 %, one covering snapshot
  REQUIRE(r.before);
  CHECK(r.before->strain == 0.15);
  CHECK(r.before->snapshots == 4);
  REQUIRE(z.agreement.size() == 1);
  CHECK(z.agreement[0].whole["agree"].is_null());  // one family
  CHECK(z.agreement[0].whole["families"] == 1);
}

TEST_CASE("a family whose CI covers 0 at none of its reference snapshots is marked biased and left out of the agreement",
          "[study]") {
  auto d = curve();
  // the knn curve covers 0 at 20 % and at 25 % (its two reference snapshots): 2 of 2
  // a kde curve above 0 everywhere (H^cs CI [0.01, 0.03]): 0 of 2 reference snapshots cover 0
  for (double e : {0.01, 0.05, 0.10, 0.15, 0.20, 0.25}) {
    entropy_file::Record r;
    r.quantity = "contacts/force";
    r.estimator = "kde";
    r.phase = 1;
    r.strain = e;
    r.H_cs = 0.02;
    r.H_cs_ci = std::array<double, 2>{0.01, 0.03};
    d.results.push_back(r);
  }
  const auto z = study::hcs_reaches_zero({{"dense", "e.json", d}});
  REQUIRE(z.rows.size() == 2);
  const auto& kde = z.rows[0].estimator == "kde" ? z.rows[0] : z.rows[1];
  const auto& knn = z.rows[0].estimator == "kde" ? z.rows[1] : z.rows[0];
  CHECK(kde.reach.reference_snapshots == 2);
  CHECK(kde.reach.reference_covered == 0);
  CHECK(kde.reach.reference_not_covered());
  CHECK_FALSE(kde.reach.reached);
  CHECK(knn.reach.reference_snapshots == 2);
  CHECK(knn.reach.reference_covered == 2);  // [-0.05, 0.03] and [-0.02, 0.01]
  CHECK_FALSE(knn.reach.reference_not_covered());
  REQUIRE(kde.before);
  CHECK(kde.before->reference_not_covered());  // biased before the window too
  // without the check, kde (not reached) and knn (15 %) would disagree; with it, kde takes no part
  REQUIRE(z.agreement.size() == 1);
  const auto& a = z.agreement[0].whole;
  CHECK(a["families"] == 1);
  CHECK(a["reference_not_covered"] == json::array({"kde"}));
  CHECK(a["agree"].is_null());
  CHECK(a["not_reached"].empty());
}

TEST_CASE("a family twice under one label is refused naming both files", "[study]") {
  CHECK_THROWS_WITH(study::hcs_reaches_zero({{"dense", "a.json", curve()}, {"dense", "b.json", curve()}}),
                    Contains("b.json: family knn of contacts/force is also in a.json under the label dense"));
  // under two labels the same curve is two densities
  CHECK(study::hcs_reaches_zero({{"dense", "a.json", curve()}, {"loose", "b.json", curve()}}).rows.size() == 2);
}

TEST_CASE("entropy-boxes/1: write then read gives the axes back; another schema is refused", "[study][formats]") {
  boxes_file::Document d;
  boxes_file::Entry a;
  a.axis.lo = -370;
  a.axis.hi = 290;
  a.axis.kind = entropy::Axis::Kind::open;
  a.data_min = -340;
  a.data_max = 260;
  a.n = 4;
  a.stated.lo = -100;
  a.stated.hi = 100;
  boxes_file::Entry j1 = a, j2 = a;  // a two-column quantity
  j1.axis.kind = j2.axis.kind = entropy::Axis::Kind::bounded;
  j1.axis.lo = 0;
  j1.axis.hi = 40;
  j2.axis.lo = 1;
  j2.axis.hi = 41;
  d.boxes = {{"particles/spin", {a}}, {"contacts/journal", {j1, j2}}};
  d.pad = 0.05;
  const std::string p = temp_path("boxes.json");
  boxes_file::write(p, d);
  const auto r = boxes_file::read(p);
  REQUIRE(r.size() == 2);
  CHECK(r.at("particles/spin")[0].lo == -370);
  CHECK(r.at("particles/spin")[0].hi == 290);
  CHECK(r.at("particles/spin")[0].kind == entropy::Axis::Kind::open);
  REQUIRE(r.at("contacts/journal").size() == 2);
  CHECK(r.at("contacts/journal")[1].lo == 1);
  CHECK(r.at("contacts/journal")[1].kind == entropy::Axis::Kind::bounded);
  std::ofstream(p) << R"({"schema": "entropy-estimate/1", "results": []})";
  CHECK_THROWS_AS(boxes_file::read(p), DataError);
  CHECK_THROWS_WITH(boxes_file::read(p), Contains(p + ": not a boxes file"));
  std::remove(p.c_str());
}

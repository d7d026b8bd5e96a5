// entropy-estimate/1 and stationarity-test/2: a document written and read back is the same
// document (typed fields and JSON); files of another tool or with a key of the wrong type are
// refused naming the file and what is wrong.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "base/errors.hpp"
#include "formats/entropy_file.hpp"
#include "formats/stationarity_file.hpp"
#include "fuzz/fuzz_util.hpp"

using namespace gran;
using Catch::Contains;
using json = nlohmann::json;

namespace {

void put(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

entropy_file::Document entropy_doc() {
  entropy_file::Document d;
  d.provenance = json::array({{{"tool", "entropy-estimate"}}});
  d.parameters = {{"estimators", "knn"},
                  {"resolved", {{"q_cs_frames", {{"forward", {{"frames", json::array({{{"specimen", 1}, {"file", "m.h5"}, {"frame", 7},
                                                                                         {"nominal_strain_pct", 25.0}, {"recorded_strain_pct", 25.00003}}})}}}}}}}};
  entropy_file::Record a;  // a study record with everything
  a.quantity = "contacts/force";
  a.joint = std::vector<std::string>{"normal_force", "tangential_force"};
  a.snapshot = 3;
  a.phase = 2;
  a.strain = 0.125;
  a.N = 400;
  a.M_cs = 800;
  a.dim = 2;
  a.estimator = "knn";
  a.variant = "k=4";
  a.H = -1.5;
  a.H_u = -7.25;
  a.H_cs = -0.0625;
  a.H_ci = std::array<double, 2>{-1.75, -1.25};
  a.H_cs_ci = std::array<double, 2>{NAN, 0.5};  // a bound that is not finite: null in the file
  a.ci_method = "normal";
  a.outside_omega = 2;
  a.H_cs_unsupported_mass = 0.01;
  a.flags = {{"H", "rows outside Omega"}, {"ci", "rows (fallback)"}};
  a.note = "h = 0.1";
  a.time_s = 0.5;
  entropy_file::Record b;  // a refusal in plain mode: most keys null
  b.quantity = "x.txt";
  b.estimator = "voronoi";
  b.reference = "y.txt";
  b.error = "collinear";
  d.results = {a, b};
  return d;
}

}  // namespace

TEST_CASE("entropy-estimate/1: write then read gives the document back", "[formats]") {
  const std::string p = fuzz::scratch_path("entropy.json");
  const entropy_file::Document d = entropy_doc();
  entropy_file::write(p, d);
  const entropy_file::Document r = entropy_file::read(p);
  // as text: the NaN bound is null on both sides (NaN != NaN as a JSON number in memory)
  CHECK(entropy_file::to_json(r).dump() == entropy_file::to_json(d).dump());
  REQUIRE(r.results.size() == 2);
  const auto& a = r.results[0];
  CHECK(*a.quantity == "contacts/force");
  CHECK(*a.joint == std::vector<std::string>{"normal_force", "tangential_force"});
  CHECK(*a.snapshot == 3);
  CHECK(*a.phase == 2);
  CHECK(*a.strain == 0.125);
  CHECK(a.N == 400);
  CHECK(a.M_cs == 800);
  CHECK(*a.H_cs == -0.0625);
  CHECK((*a.H_ci)[0] == -1.75);
  CHECK(std::isnan((*a.H_cs_ci)[0]));
  CHECK((*a.H_cs_ci)[1] == 0.5);
  CHECK(a.flags.at("ci") == "rows (fallback)");
  CHECK(*a.time_s == 0.5);
  const auto& b = r.results[1];
  CHECK(!b.snapshot);
  CHECK(!b.phase);
  CHECK(!b.strain);
  CHECK(!b.H);
  CHECK(!b.H_ci);
  CHECK(!b.time_s);
  CHECK(*b.error == "collinear");
  CHECK(*b.reference == "y.txt");
  const auto q = entropy_file::qcs_frames(r, 1);
  REQUIRE(q.size() == 1);
  CHECK(q[0].recorded_strain_pct == 25.00003);
  CHECK(q[0].file == "m.h5");
  CHECK(q[0].frame == 7);
  CHECK(entropy_file::qcs_frames(r, 2).empty());
  // the CSV of the same records: null CI bound and absent values empty, the flags joined
  const std::string c = entropy_file::csv(r.results, false);
  CHECK(c.find("\"contacts/force\",3,2,0.125,400,knn,-1.5,-7.25,-0.0625,-1.75,-1.25,,0.5,2,\"rows outside Omega\"\n") !=
        std::string::npos);
  CHECK(c.find("\"x.txt\",,,,0,voronoi,,,,,,,,0,\"collinear\"\n") != std::string::npos);
}

TEST_CASE("entropy-estimate/1: foreign or malformed files are refused naming the file", "[formats]") {
  const std::string p = fuzz::scratch_path("bad-entropy.json");
  put(p, R"({"schema": "stationarity-test/2", "results": {}})");
  CHECK_THROWS_AS(entropy_file::read(p), DataError);
  CHECK_THROWS_WITH(entropy_file::read(p), Contains(p + ": not an entropy-estimate output (schema \"stationarity-test/2\")"));
  put(p, R"({"results": 3})");
  CHECK_THROWS_WITH(entropy_file::read(p), Contains(p + ": not an entropy-estimate output (schema missing)"));
  put(p, R"({"schema": "entropy-estimate/1", "results": 3})");
  CHECK_THROWS_WITH(entropy_file::read(p), Contains(p + ": not an entropy-estimate output (no results array)"));
  put(p, R"({"schema": "entropy-estimate/1", "results": [{"quantity": "a/b", "phase": 1.5}]})");
  CHECK_THROWS_WITH(entropy_file::read(p), Contains(p + ": results[0].phase: expected an integer"));
  put(p, R"({"schema": "entropy-estimate/1", "results": [{"H_cs_ci": [1]}]})");
  CHECK_THROWS_WITH(entropy_file::read(p), Contains("results[0].H_cs_ci: expected [low, high]"));
  put(p, R"({"a":)");
  CHECK_THROWS_WITH(entropy_file::read(p), Contains(p + ": not a JSON object"));
}

TEST_CASE("stationarity-test/2: write then read gives the document back", "[formats]") {
  stationarity_file::Document d;
  d.parameters = {{"alpha", 0.05}};
  d.units = "fractions";
  d.results.dense = json{{"stationarity", {{"tests", json::array({{{"mean", {{"equal", false}}}}})}}}};
  stats::ZeroReach z;  // reached at 0.15, bracket (0.10, 0.15]
  z.reached = true;
  z.strain = 0.15;
  z.last_excluding = 0.10;
  z.first_touch = 0.05;
  z.covering_run = 3;
  z.snapshots = 6;
  z.skipped = 1;
  stats::ZeroReach never;  // not reached, no snapshot: NaNs everywhere
  stationarity_file::ZeroRow row{"e.json", "dense", "contacts/force", "knn", 1, z, true, never};
  stationarity_file::ZeroRow row2{"e.json", "loose", "voids/rotation", "binning", 2, never, false, std::nullopt};
  d.results.entropy_zero = std::vector<stationarity_file::ZeroRow>{row, row2};
  d.results.agreement = std::vector<stationarity_file::AgreementRow>{
      {"dense", "contacts/force", 1, json{{"agree", nullptr}, {"families", 1}}, json(nullptr)}};
  stationarity_file::collect_rejections(stationarity_file::results_json(d.results), d.results.rejected);
  REQUIRE(d.results.rejected == std::vector<std::string>{"/dense/stationarity/tests/0/mean"});

  const std::string p = fuzz::scratch_path("stationarity.json");
  stationarity_file::write(p, d);
  const stationarity_file::Document r = stationarity_file::read(p);
  CHECK(stationarity_file::to_json(r).dump() == stationarity_file::to_json(d).dump());
  CHECK(r.units == "fractions");
  CHECK(*r.results.dense == *d.results.dense);
  CHECK(!r.results.loose);
  CHECK(r.results.rejected == d.results.rejected);
  REQUIRE(r.results.entropy_zero->size() == 2);
  const auto& a = (*r.results.entropy_zero)[0];
  CHECK(a.density == "dense");
  CHECK(a.reach.reached);
  CHECK(a.reach.strain == 0.15);
  CHECK(a.reach.last_excluding == 0.10);
  CHECK(a.reach.first_touch == 0.05);
  CHECK(a.reach.covering_run == 3);
  CHECK(a.reach.snapshots == 6);
  CHECK(a.reach.skipped == 1);
  CHECK(a.in_reference_window);
  REQUIRE(a.before);
  CHECK(!a.before->reached);
  CHECK(std::isnan(a.before->strain));
  const auto& b = (*r.results.entropy_zero)[1];
  CHECK(b.phase == 2);
  CHECK(!b.before);
  REQUIRE(r.results.agreement->size() == 1);
  CHECK((*r.results.agreement)[0].whole == json{{"agree", nullptr}, {"families", 1}});
}

TEST_CASE("stationarity-test/2: foreign or malformed files are refused naming the file", "[formats]") {
  const std::string p = fuzz::scratch_path("bad-stationarity.json");
  put(p, R"({"schema": "entropy-estimate/1", "results": []})");
  CHECK_THROWS_AS(stationarity_file::read(p), DataError);
  CHECK_THROWS_WITH(stationarity_file::read(p), Contains(p + ": not a stationarity-test output (schema \"entropy-estimate/1\")"));
  put(p, R"({"schema": "stationarity-test/2", "results": {"dense": 3}})");
  CHECK_THROWS_WITH(stationarity_file::read(p), Contains(p + ": unexpected structure (results.dense: expected an object)"));
  put(p, R"({"schema": "stationarity-test/2", "results": {"entropy_zero": [{"density": "dense"}]}})");
  CHECK_THROWS_WITH(stationarity_file::read(p), Contains("unexpected structure (results.entropy_zero[0].quantity: expected a string)"));
}

// study-report's snapshot_bulk.csv (study/report_tables): the snapshots' own bulk measures, mean
// and sd over specimens per snapshot, specimens' snapshots matched by eps11; hand-computed values.
#include <catch2/catch.hpp>

#include <sstream>

#include "model/model.hpp"
#include "study/report_tables.hpp"

using namespace gran::report;
using gran::micro_file::QuantityFrames;

namespace {
QuantityFrames frames(std::vector<double> strain, std::vector<int> phase, std::vector<double> v) {
  QuantityFrames f;
  f.strain = std::move(strain);
  f.phase = std::move(phase);
  for (double x : v) f.values.push_back({x});
  return f;
}
std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
}  // namespace

TEST_CASE("snapshot bulk table: mean and sd over specimens per snapshot", "[study][report]") {
  const int F = gran::kForward, R = gran::kReverse;
  // two specimens whose snapshots overshoot the nominal strains by different fractions of a step
  const QuantityFrames a = frames({0, 0.005 + 1e-6, 0.01, 0.009, 0.0075}, {F, F, F, R, R}, {3.0, 2.0, 1.0, 5.0, 7.0});
  const QuantityFrames b = frames({0, 0.005 - 3e-6, 0.01, 0.009, 0.0075}, {F, F, F, R, R},
                                  {4.0, 4.0, std::nan(""), 5.0, 9.0});
  const auto rows = lines(snapshot_bulk_csv("dense", {{"coordination", {a, b}}}));
  REQUIRE(rows.size() == 5);
  // forward in increasing strain; eps11 = the specimens' mean, in percent
  CHECK(rows[0] == "dense,forward,0,coordination,2,3.5,0.7071067812");
  CHECK(rows[1] == "dense,forward,0.4999,coordination,2,3,1.414213562");
  // a non-finite value is left out: one specimen
  CHECK(rows[2] == "dense,forward,1,coordination,1,1,0");
  // reverse in decreasing strain (the path's order)
  CHECK(rows[3] == "dense,reverse,0.9,coordination,2,5,0");
  CHECK(rows[4] == "dense,reverse,0.75,coordination,2,8,1.414213562");
}

TEST_CASE("snapshot bulk table: snapshots farther apart than a step's strain stay apart", "[study][report]") {
  // the study's closest snapshots are 0.1 % apart (forward 30 %, reverse from 29.9 %)
  const QuantityFrames a = frames({0.299, 0.298}, {gran::kReverse, gran::kReverse}, {1.0, 2.0});
  const auto rows = lines(snapshot_bulk_csv("loose", {{"rattler_fraction", {a, a}}}));
  REQUIRE(rows.size() == 2);
  CHECK(rows[0] == "loose,reverse,29.9,rattler_fraction,2,1,0");
  CHECK(rows[1] == "loose,reverse,29.8,rattler_fraction,2,2,0");
}

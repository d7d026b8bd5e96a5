// The bulk series as the study reads it: under a rate schedule the samples within the slow
// stretch of a snapshot of their phase (before it and the recovery after) are marked and left
// out of the per-specimen series the stationarity tests take.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "formats/h5md.hpp"
#include "study/bulk_series.hpp"

using namespace gran;

namespace {

std::string temp_path(const char* name) {
  const char* base = std::getenv("TMPDIR");
  return std::string(base && *base ? base : "/tmp") + "/gran-bulk-series-test-" + std::to_string(::getpid()) + "-" + name;
}

// one snapshot (phase 1 at eps11 = 25 %) and samples around it; phase-2 sample at 24.98 % has no
// phase-2 snapshot near it
h5md::Trajectory scheduled(bool schedule) {
  h5md::Trajectory t;
  Snapshot s;
  s.phase = 1;
  Assembly& a = s.assembly;
  a.cell.H << 4.0, 0, 0, 3.0;
  a.radius = {0.5, 0.75};
  for (double r : a.radius) { a.mass.push_back(M_PI * r * r); a.inertia.push_back(0.5 * M_PI * r * r * r * r); }
  a.species = {0, 1};
  a.position = {Vec2(0.5, 0.5), Vec2(2.0, 1.5)};
  a.image = {Image{0, 0}, Image{0, 0}};
  a.velocity = {Vec2(0, 0), Vec2(0, 0)};
  a.angular_velocity = {0, 0};
  a.rotation = {0, 0};
  s.strain = Vec2(0.25, -0.2);
  s.stress << 1.2, 0, 0, 0.8;
  t.frames.push_back(s);
  const double e[] = {0.24, 0.2475, 0.2498, 0.2505, 0.2510, 0.26, 0.2498};
  const int ph[] = {1, 1, 1, 1, 1, 1, 2};
  for (int k = 0; k < 7; ++k) {
    BulkSample b;
    b.step = 10 * k;
    b.phase = ph[k];
    b.strain = Vec2(e[k], 0);
    b.stress << 1.2, 0, 0, 0.8;
    b.void_ratio = 0.2;
    t.series.push_back(b);
  }
  t.parameters["biaxial-load"] = {{"inertial-number", 1e-3}};
  if (schedule) {
    t.parameters["biaxial-load"]["slow-inertial-number"] = 3e-5;
    t.parameters["biaxial-load"]["slow-strain"] = 0.3;  // percent
  }
  return t;
}

}  // namespace

TEST_CASE("bulk series: under a rate schedule the slow stretch and the recovery after each snapshot are left out",
          "[study]") {
  const std::string p = temp_path("sched.h5");
  h5md::write_trajectory(p, scheduled(true), "probe");
  const auto b = study::read_bulk_series(p);
  std::remove(p.c_str());
  REQUIRE(b.size() == 7);
  // |eps11 - 25 %| <= 0.3 %: 24.75, 24.98, 25.05, 25.10 % (phase 1); not 24 or 26 %, nor the
  // phase-2 sample (no phase-2 snapshot)
  const bool expect[] = {false, true, true, true, true, false, false};
  for (int k = 0; k < 7; ++k) CHECK(b[std::size_t(k)].rate_transition == expect[k]);
  CHECK(b[0].stress_ratio == Approx(0.4));  // q/p = (1.2 - 0.8) / 1.0
  const auto s = study::specimen_series("x", b);
  REQUIRE(s.strain.size() == 3);
  CHECK(s.strain[0] == 0.24);
  CHECK(s.strain[1] == 0.26);
  CHECK(s.phase[2] == 2);
}

TEST_CASE("bulk series: without a schedule every sample is kept", "[study]") {
  const std::string p = temp_path("plain.h5");
  h5md::write_trajectory(p, scheduled(false), "probe");
  const auto b = study::read_bulk_series(p);
  std::remove(p.c_str());
  for (const auto& x : b) CHECK_FALSE(x.rate_transition);
  CHECK(study::specimen_series("x", b).strain.size() == 7);
}

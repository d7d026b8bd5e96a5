// The report's loading paragraph (study/report_markdown): states the rate, stiffness, step and
// damping the trajectories record, and flags a study loaded faster than the converged rate as a
// preview, saying whether even the bulk curves are off.
#include <catch2/catch.hpp>

#include "study/report_markdown.hpp"

using namespace gran::report;
using Catch::Contains;

TEST_CASE("report loading paragraph: preview only above the converged rate", "[study][report]") {
  Loading l;
  l.particles = {676};
  l.kappa = {1e4};
  l.dt_fraction = {0.1};
  l.damping = {0.1};
  SECTION("at the converged rate: no preview") {
    l.inertial_number = {kConvergedInertialNumber};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("676 disks; inertial number I = 3e-05, kappa = kn/p0 = 10000"));
    CHECK_THAT(s, Contains("kappa is part of the material"));
    CHECK_THAT(s, !Contains("Preview"));
    CHECK_THAT(s, !Contains("**Size.**"));
  }
  SECTION("above the size the rates were measured at: the size note, whatever the rate") {
    l.particles = {676, 10816};
    l.inertial_number = {kConvergedInertialNumber};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("676 / 10816 disks"));
    CHECK_THAT(s, Contains("**Size.** The converged rate was measured at 676 disks"));
    CHECK_THAT(s, !Contains("Preview"));
  }
  SECTION("between the bulk and the micro-structure limits: bulk holds, micro biased") {
    l.inertial_number = {1e-3};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("**Preview.** I = 0.001 is faster than I = 3e-05"));
    CHECK_THAT(s, Contains("the bulk curves (q/p, e) are quasi-static at this rate"));
  }
  SECTION("faster than the bulk limit: neither holds; mixed rates name the fastest") {
    l.inertial_number = {1e-4, 1e-2};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("I = 0.0001 / 0.01"));
    CHECK_THAT(s, Contains("**Preview.** I = 0.01"));
    CHECK_THAT(s, Contains("not quasi-static even for the bulk curves"));
  }
  SECTION("a rate schedule slow enough at the snapshots: stated, no preview") {
    l.inertial_number = {1e-3};
    l.snapshot_inertial_number = {kConvergedInertialNumber};
    l.slow_strain = {kScheduleSlowStrainPercent};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("inertial number I = 0.001 between snapshots and I = 3e-05 over the last 0.3 % of eps11 "
                           "before each snapshot"));
    CHECK_THAT(s, Contains("its critical-state q/p is 0.02-0.03 above the snapshots'"));
    CHECK_THAT(s, Contains("The study's contact network and critical-state values are the snapshots'"));
    CHECK_THAT(s, !Contains("Preview"));
    CHECK_THAT(s, !Contains("**Bulk curves.**"));
  }
  SECTION("a schedule whose slow stretch is shorter than measured: a preview") {
    l.inertial_number = {1e-3};
    l.snapshot_inertial_number = {kConvergedInertialNumber};
    l.slow_strain = {0.03, kScheduleSlowStrainPercent};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("**Preview.** A slow stretch of 0.03 % before each snapshot is shorter than the 0.3 %"));
  }
  SECTION("a schedule slow at the snapshots but fast between: the bulk series flagged") {
    l.inertial_number = {1e-2};
    l.snapshot_inertial_number = {kConvergedInertialNumber};
    l.slow_strain = {kScheduleSlowStrainPercent};
    const std::string s = loading_section(l);
    CHECK_THAT(s, !Contains("Preview"));
    CHECK_THAT(s, Contains("**Bulk curves.** Between snapshots the specimens are loaded at I = 0.01"));
  }
  SECTION("a schedule whose slow rate is itself fast: the preview names the snapshot rate") {
    l.inertial_number = {1e-3};
    l.snapshot_inertial_number = {1e-4};
    l.slow_strain = {1.0};
    const std::string s = loading_section(l);
    CHECK_THAT(s, Contains("**Preview.** I = 0.0001 at the snapshots is faster than I = 3e-05"));
    CHECK_THAT(s, Contains("the bulk curves (q/p, e) are quasi-static at this rate"));
  }
  SECTION("nothing recorded: n/a, no preview") {
    const std::string s = loading_section(Loading{});
    CHECK_THAT(s, Contains("n/a disks"));
    CHECK_THAT(s, !Contains("Preview"));
  }
}

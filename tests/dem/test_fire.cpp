#include <catch2/catch.hpp>

#include <algorithm>

#include "dem/compaction.hpp"
#include "dem/fire.hpp"
#include "dem/pair_force.hpp"
#include "dem/system.hpp"
#include "helpers.hpp"

using namespace gran;
using dem::DemSystem;
using dem::FireMinimiser;

static dem::DemParams frictionless(double kn) {
  dem::DemParams p;
  p.law.kn = kn;
  p.law.kt = kn;
  p.law.mu = 0;
  return p;
}

// Runs FIRE until the unbalanced-force ratio is below tol; returns the iterations (or -1).
static long minimise(DemSystem& s, FireMinimiser& f, double tol, long max_steps) {
  for (long k = 1; k <= max_steps; ++k) {
    f.step();
    if (s.unbalanced_force() < tol) return k;
  }
  return -1;
}

// Three disks of diameter 1 on a line in a periodic cell 2.7 wide (10 high): spacings 0.8, 0.9,
// 1.0. The elastic energy sum kn delta^2 / 2 with delta = 1 - spacing and spacings summing to 2.7
// is least at equal spacings 0.9: every overlap 0.1, every force kn 0.1 = 10 (kn = 100), energy
// 3 x 100 x 0.01 / 2 = 1.5, stress s11 = (1/A) sum l f = 3 x 0.9 x 10 / 27 = 1, s22 = 0. The
// masses are equal and the net force is zero, so the centroid (0.3 + 1.1 + 2.0) / 3 stays.
TEST_CASE("FIRE relaxes a compressed periodic chain of three disks to equal spacings (hand-computed)") {
  const Assembly a = make_assembly(diag(2.7, 10), {Vec2(0.3, 5), Vec2(1.1, 5), Vec2(2.0, 5)}, {0.5, 0.5, 0.5});
  DemSystem s(a, frictionless(100));
  FireMinimiser f(s);
  const long it = minimise(s, f, 1e-10, 20000);
  INFO("iterations " << it);
  REQUIRE(it > 0);
  CHECK(it < 2000);
  const std::vector<Contact> c = s.contacts();
  REQUIRE(c.size() == 3);
  for (const Contact& k : c) {
    CHECK(k.overlap == Approx(0.1).margin(1e-9));
    CHECK(k.fn == Approx(10).margin(1e-7));
  }
  CHECK(s.elastic_energy() == Approx(1.5).epsilon(1e-8));
  CHECK(s.stress()(0, 0) == Approx(1.0).epsilon(1e-8));
  CHECK(std::abs(s.stress()(1, 1)) < 1e-12);
  std::vector<double> x;
  for (std::size_t k = 0; k < 3; ++k) x.push_back(s.unwrapped_position(k)[0]);
  std::sort(x.begin(), x.end());
  const double centroid = (0.3 + 1.1 + 2.0) / 3;
  CHECK(x[0] == Approx(centroid - 0.9).margin(1e-9));
  CHECK(x[1] == Approx(centroid).margin(1e-9));
  CHECK(x[2] == Approx(centroid + 0.9).margin(1e-9));
}

// Two overlapping disks (centres 0.8 apart, diameter 1): the minimum is any separation >= 1 (zero
// energy). FIRE stops them as soon as they part (P = 0 once the force is gone), so they end at
// rest within one step's drift of touching.
TEST_CASE("FIRE pushes two overlapping disks apart to touching, at rest") {
  const Assembly a = make_assembly(diag(10, 10), {Vec2(4.6, 5), Vec2(5.4, 5)}, {0.5, 0.5});
  DemSystem s(a, frictionless(1e4));
  FireMinimiser f(s);
  long k = 0;
  while (s.contact_count() > 0 && k < 10000) { f.step(); ++k; }
  REQUIRE(s.contact_count() == 0);
  f.step();  // the first step without contact: P = 0, stopped
  const Assembly b = s.assembly();
  const double d = (b.position[1] - b.position[0]).norm();
  CHECK(d >= 1.0);
  CHECK(d < 1.0 + 0.05);
  CHECK(s.kinetic_energy() == 0.0);
  CHECK(s.elastic_energy() == 0.0);
}

TEST_CASE("FIRE refuses non-conservative contacts") {
  const Assembly a = make_assembly(diag(10, 10), {Vec2(4.6, 5), Vec2(5.4, 5)}, {0.5, 0.5});
  dem::DemParams p = frictionless(1e4);
  p.law.mu = 0.5;
  DemSystem s(a, p);
  CHECK_THROWS_AS(FireMinimiser(s), std::invalid_argument);
  dem::CompactionParams c = dem::compaction_preset("dense");
  c.mu_compaction = 0.2;  // FIRE seizing on
  CHECK_THROWS_AS(dem::compact(c), std::invalid_argument);
}

// The dense preset's FIRE seizing on a small specimen: FIRE takes over, reaches its criterion,
// and the result is the same bytes run again and with the scalar pair pass instead of SIMD.
TEST_CASE("dense preparation with FIRE: criterion reached, same seed same bytes, scalar = SIMD") {
  dem::CompactionParams c = dem::compaction_preset("dense");
  c.n_small = 69;
  c.n_large = 31;
  c.kappa = 1e3;
  c.seed = 3;
  const dem::CompactionResult r = dem::compact(c);
  CHECK(r.steps_damped < r.steps_compaction);  // FIRE ran
  CHECK(r.void_ratio_jammed > 0);
  CHECK(std::abs(r.void_ratio_seized - r.void_ratio_jammed) < 0.01);
  CHECK(r.unbalanced_seized < c.fire_unbalanced);  // FIRE's own criterion, at the end of stage 2
  CHECK(r.unbalanced_seized > 0);
  CHECK(r.unbalanced < c.relax_unbalanced);
  CHECK(std::abs(r.p_over_p0 - 1) < c.relax_tolerance);
  const dem::CompactionResult again = dem::compact(c);
  CHECK(again.assembly.position == r.assembly.position);
  CHECK(again.assembly.cell.H == r.assembly.cell.H);
  dem::set_scalar_pair_pass(true);
  const dem::CompactionResult scalar = dem::compact(c);
  dem::set_scalar_pair_pass(false);
  CHECK(scalar.assembly.position == r.assembly.position);
  CHECK(scalar.steps_compaction == r.steps_compaction);
  CHECK(scalar.time == r.time);
}

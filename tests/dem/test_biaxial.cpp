#include <catch2/catch.hpp>

#include <algorithm>

#include "dem/biaxial.hpp"
#include "dem/compaction.hpp"

using namespace gran;
using dem::BiaxialParams;
using dem::BiaxialRun;

// Small real specimens (250 disks, kappa 1e3, fast shrink) so each test takes seconds.
static dem::CompactionResult make_specimen(const std::string& preset) {
  dem::CompactionParams c = dem::compaction_preset(preset);
  c.n_small = 173;
  c.n_large = 77;
  c.kappa = 1e3;
  c.shrink_rate = 1e-2;
  if (preset == "loose") c.damping = 1.0;  // a strongly damped gas jams looser (e ~ 0.25)
  c.seed = 5;
  return dem::compact(c);
}
// made once per test process (deterministic, so sharing changes nothing)
static const dem::CompactionResult& specimen(const std::string& preset) {
  static const dem::CompactionResult d = make_specimen("dense"), l = make_specimen("loose");
  return preset == "dense" ? d : l;
}

static BiaxialParams fast_params() {
  BiaxialParams p;
  p.kappa = 1e3;
  p.inertial_number = 1e-3;
  p.series_every = 500;
  p.movement_increment = 1e-4;
  return p;
}

static double mean_qp(const std::vector<BulkSample>& s, int phase, double e_lo, double e_hi) {
  double sum = 0;
  int n = 0;
  for (const auto& b : s)
    if (b.phase == phase && b.strain[0] >= e_lo && b.strain[0] <= e_hi) {
      const double p = 0.5 * (b.stress(0, 0) + b.stress(1, 1));
      sum += (b.stress(0, 0) - b.stress(1, 1)) / p;
      ++n;
    }
  REQUIRE(n > 0);
  return sum / n;
}
static double mean_e(const std::vector<BulkSample>& s, int phase, double e_lo, double e_hi) {
  double sum = 0;
  int n = 0;
  for (const auto& b : s)
    if (b.phase == phase && b.strain[0] >= e_lo && b.strain[0] <= e_hi) { sum += b.void_ratio; ++n; }
  REQUIRE(n > 0);
  return sum / n;
}

// `a` restored into a fresh run through serialize/deserialize, the checkpoint's path
static BiaxialRun restored(const BiaxialRun& a) {
  std::vector<char> buf;
  a.serialize(buf);
  BiaxialRun b;
  std::size_t off = 0;
  b.deserialize(buf, off);
  CHECK(off == buf.size());
  return b;
}
// both runs continued to the end, in different chunks, end in the same bytes
static void check_same_end(BiaxialRun& a, BiaxialRun& b) {
  while (!a.finished()) a.advance(5000);
  while (!b.finished()) b.advance(7000);
  std::vector<char> ba, bb;
  a.serialize(ba);
  b.serialize(bb);
  CHECK(ba == bb);
}

TEST_CASE("compaction presets reach their void ratios on a small specimen") {
  const auto& d = specimen("dense");
  const auto& l = specimen("loose");
  CHECK(d.void_ratio < 0.19);
  CHECK(l.void_ratio > 0.23);
  CHECK(d.unbalanced < 1e-3);
  CHECK(std::abs(d.p_over_p0 - 1) < 2e-3);
  CHECK(l.assembly.size() == 250);
  // contacts carry the tangential history and obey Coulomb with the loading friction 0.5
  for (const auto& c : l.contacts) CHECK(std::abs(c.ft) <= 0.5 * c.fn * (1 + 1e-9));
}

TEST_CASE("servo holds the mean stress under imposed eps11") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.eps_max = 0.05;
  p.reverse = false;
  p.snapshots_forward = {0, 0.01, 0.05};
  BiaxialRun run(l.assembly, l.contacts, p);
  while (!run.finished()) run.advance(100000);
  const auto& st = run.servo_stats(kForward);
  CHECK(st.count > 10000);
  CHECK(st.mean_abs() < 0.01);  // stated tolerance: mean |p/p0 - 1| < 1 %, max < 5 %
  CHECK(st.max_abs < 0.05);
  CHECK(run.eps11() == Approx(0.05).margin(1e-4));
  // width really follows the constant engineering rate
  REQUIRE(run.frames().size() == 3);
  const auto& f1 = run.frames()[1];
  CHECK(f1.strain[0] == Approx(0.01).margin(1e-5));
  CHECK(f1.time == Approx(0.01 / run.rate()).epsilon(1e-3));
  // movements: total displacement over d_eps; cell_rate = dH/d_eps = -L1_0 in H11
  CHECK(f1.has_movements());
  CHECK(f1.movement_increment == Approx(1e-4).epsilon(0.02));
  CHECK(f1.cell_rate(0, 0) == Approx(-run.initial_edges()[0]).epsilon(1e-6));
}

TEST_CASE("rate schedule: slow over slow_strain before each snapshot, base rate elsewhere") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.eps_max = 0.012;
  p.eps_end = 0.004;
  p.snapshots_forward = {0, 0.01};
  p.snapshots_reverse = {0.005};
  p.slow_inertial_number = 2e-4;  // 5x slower than the base 1e-3
  p.slow_strain = 0.002;
  BiaxialRun run(l.assembly, l.contacts, p);
  CHECK(run.slow_rate() == Approx(run.rate() / 5).epsilon(1e-12));
  // the engineering rate is constant on each stretch, so the snapshot times follow by hand:
  // forward 0 -> 0.008 fast, 0.008 -> 0.010 slow; reverse 0.012 -> 0.007 fast, 0.007 -> 0.005 slow
  const double r = run.rate(), rs = run.slow_rate();
  // steps: fast strain 0.008 + 0.002 (0.010 -> 0.012) + 0.005 + 0.001 (0.005 -> 0.004), slow 0.004
  const double steps = (0.016 / r + 0.004 / rs) / run.dt();
  CHECK(static_cast<double>(run.total_steps_estimate()) == Approx(steps).margin(1));  // truncated
  CHECK(run.rate_now() == rs);  // eps11 = 0: the snapshot at 0 is still due
  // steps left in a phase from a given strain (the progress of a scheduled run)
  const double dt = run.dt();
  CHECK(run.steps_to_phase_end(0, kForward) == Approx((0.010 / r + 0.002 / rs) / dt));
  CHECK(run.steps_to_phase_end(0.009, kForward) == Approx((0.002 / r + 0.001 / rs) / dt));
  CHECK(run.steps_to_phase_end(0.012, kReverse) == Approx((0.006 / r + 0.002 / rs) / dt));
  CHECK(run.steps_to_phase_end(0.006, kReverse) == Approx((0.001 / r + 0.001 / rs) / dt));
  CHECK(run.steps_to_phase_end(0.004, kReverse) == 0);
  long steps_done = 0;
  while (!run.finished()) {
    const long before = run.step();
    run.advance(50);
    steps_done += run.step() - before;
  }
  CHECK(static_cast<double>(steps_done) == Approx(steps).epsilon(2e-3));  // first step past each target
  REQUIRE(run.frames().size() == 3);
  const auto& f1 = run.frames()[1];
  CHECK(f1.time == Approx(0.008 / r + 0.002 / rs).epsilon(1e-3));
  const auto& f2 = run.frames()[2];
  // forward 0.008 fast + 0.002 slow, 0.010 -> 0.012 fast (no snapshot ahead), reverse 0.005 fast + 0.002 slow
  CHECK(f2.time == Approx(0.008 / r + 0.002 / rs + 0.002 / r + 0.005 / r + 0.002 / rs).epsilon(1e-3));
  CHECK(run.rate_now() == r);  // done: no snapshot ahead
  CHECK(f2.movement_increment == Approx(1e-4).epsilon(0.02));
  // movements at the slow rate: the branch's cell rate per strain is the same (-L1_0), and the run
  // reached the snapshot at the slow rate
  CHECK(f1.cell_rate(0, 0) == Approx(-run.initial_edges()[0]).epsilon(1e-6));
  // the bulk series stays uniform in strain: one sample per series_every base-rate steps of strain
  const double de = p.series_every * r * run.dt();
  int fwd = 0;
  for (std::size_t k = 1; k < run.series().size(); ++k) {
    const auto& a = run.series()[k - 1];
    const auto& b = run.series()[k];
    if (a.phase != kForward || b.phase != kForward) continue;
    CHECK(b.strain[0] - a.strain[0] == Approx(de).epsilon(0.02));
    ++fwd;
  }
  CHECK(fwd == Approx(0.012 / de).margin(2));
  // inconsistent schedules are refused
  BiaxialParams bad = p;
  bad.slow_strain = 0;
  CHECK_THROWS_AS(BiaxialRun(l.assembly, l.contacts, bad), std::invalid_argument);
  bad = p;
  bad.slow_inertial_number = -1;
  CHECK_THROWS_AS(BiaxialRun(l.assembly, l.contacts, bad), std::invalid_argument);
}

TEST_CASE("rate schedule: a run resumes from a state inside a slow stretch to identical bytes") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.eps_max = 0.006;
  p.reverse = false;
  p.snapshots_forward = {0, 0.006};
  p.slow_inertial_number = 3e-4;
  p.slow_strain = 0.004;
  BiaxialRun a(l.assembly, l.contacts, p);
  while (a.eps11() < 0.003) a.advance(100);  // inside the slow stretch 0.002 .. 0.006
  REQUIRE(a.rate_now() == a.slow_rate());
  BiaxialRun b = restored(a);
  CHECK(b.rate_now() == b.slow_rate());
  check_same_end(a, b);
}

TEST_CASE("dense softens and dilates - loose does not - q/p changes sign after reversal") {
  const auto& d = specimen("dense");
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.eps_end = 0.20;  // short reversal is enough for the sign change
  p.snapshots_forward = {0, 0.3};
  p.snapshots_reverse = {0.25, 0.2};
  BiaxialRun rd(d.assembly, d.contacts, p), rl(l.assembly, l.contacts, p);
  while (!rd.finished()) rd.advance(1000000);
  while (!rl.finished()) rl.advance(1000000);
  const auto& sd = rd.series();
  const auto& sl = rl.series();
  // dense: a peak of q/p (running mean over 1 % of strain) in the first 5 % well above the
  // critical-state plateau (mean over 20-30 %); loose: no such peak
  auto peak = [](const std::vector<BulkSample>& s) {
    double best = -1;
    for (double lo = 0.0; lo <= 0.04; lo += 0.0025) best = std::max(best, mean_qp(s, kForward, lo, lo + 0.01));
    return best;
  };
  const double peak_d = peak(sd), peak_l = peak(sl);
  const double cs_d = mean_qp(sd, kForward, 0.2, 0.3), cs_l = mean_qp(sl, kForward, 0.2, 0.3);
  WARN("q/p peak/plateau: dense " << peak_d << " / " << cs_d << ", loose " << peak_l << " / " << cs_l
       << "; e0 / e(20-30%): dense " << sd.front().void_ratio << " / " << mean_e(sd, kForward, 0.2, 0.3)
       << ", loose " << sl.front().void_ratio << " / " << mean_e(sl, kForward, 0.2, 0.3));
  CHECK(cs_d < 0.8 * peak_d);  // softening
  CHECK(cs_l > 0.8 * peak_l);  // no marked peak: hardens to its plateau
  // dilation of dense, contraction of loose (void ratio, rigid-disk solid area)
  const double e0_d = sd.front().void_ratio, e0_l = sl.front().void_ratio;
  CHECK(mean_e(sd, kForward, 0.2, 0.3) > e0_d + 0.02);
  CHECK(mean_e(sl, kForward, 0.2, 0.3) < e0_l);
  // both critical states end near each other (within the noise of 250 disks)
  CHECK(std::abs(mean_e(sd, kForward, 0.2, 0.3) - mean_e(sl, kForward, 0.2, 0.3)) < 0.03);
  // reversal: extension of the width, q/p becomes negative
  CHECK(mean_qp(sd, kReverse, 0.20, 0.27) < -0.2);
  CHECK(mean_qp(sl, kReverse, 0.20, 0.27) < -0.2);
  CHECK(rd.frames().size() == 4);
}

TEST_CASE("biaxial run resumes from its serialized state to identical bytes") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.eps_max = 0.02;
  p.eps_end = 0.01;
  p.snapshots_forward = {0, 0.01, 0.02};
  p.snapshots_reverse = {0.015, 0.01};
  BiaxialRun a(l.assembly, l.contacts, p);
  a.advance(3000);
  BiaxialRun b = restored(a);
  check_same_end(a, b);
  CHECK(a.frames().size() == 5);
}

TEST_CASE("guards stop a run with step, strain and cause") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.kappa = 1e3;
  p.inertial_number = 0.5;  // far from quasi-static: kinetic energy / servo guard
  p.ke_limit = 1e-6;
  BiaxialRun run(l.assembly, l.contacts, p);
  try {
    while (!run.finished()) run.advance(100000);
    FAIL("no guard fired");
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    CHECK(m.find("step ") != std::string::npos);
    CHECK(m.find("eps11") != std::string::npos);
    CHECK(m.find("kinetic energy") != std::string::npos);
  }
}

TEST_CASE("guards are checked at the phase end of a run shorter than check_every") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.snapshots_forward = {0};
  p.reverse = false;
  p.movement_increment = 0;
  p.inertial_number = 1e-2;
  p.eps_max = 0.0005;           // a few dozen steps
  p.check_every = 1'000'000;    // the periodic check never comes
  p.ke_limit = 0;               // any motion exceeds it: only a guard check can notice
  BiaxialRun run(l.assembly, l.contacts, p);
  CHECK(run.total_steps_estimate() < 100);
  try {
    while (!run.finished()) run.advance(2000);
    FAIL("the phase end did not check the guards");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("kinetic energy") != std::string::npos);
  }
  // the same run with the guard at its default completes (the check itself is sound)
  p.ke_limit = BiaxialParams().ke_limit;
  BiaxialRun ok(l.assembly, l.contacts, p);
  while (!ok.finished()) ok.advance(2000);
  CHECK(ok.frames().size() == 1);
}

TEST_CASE("guards are checked at every snapshot") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.snapshots_forward = {0};   // the start state, before any step
  p.check_every = 1'000'000;
  p.ke_limit = -1;             // fires on any state
  BiaxialRun run(l.assembly, l.contacts, p);
  try {
    run.advance(1);
    FAIL("the snapshot did not check the guards");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("kinetic energy") != std::string::npos);
  }
  CHECK(run.frames().empty());  // refused before the frame was recorded
}

TEST_CASE("the servo runaway guard is checked every step") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.snapshots_forward = {0};
  p.reverse = false;
  p.movement_increment = 0;
  p.inertial_number = 1.0;      // the case: |p/p0 - 1| far above 0.5 within 57 steps
  p.eps_max = 0.025;
  p.check_every = 1'000'000;
  p.ke_limit = 1e9;             // only the servo guard can fire
  p.max_overlap = 1e9;
  BiaxialRun run(l.assembly, l.contacts, p);
  try {
    while (!run.finished()) run.advance(2000);
    FAIL("no guard fired");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("servo runaway") != std::string::npos);
  }
  CHECK(run.phase() == gran::kForward);  // stopped before the phase end
}

TEST_CASE("input overlaps deeper than max_overlap are counted, coincident centres refused") {
  const auto& l = specimen("loose");
  BiaxialParams p = fast_params();
  p.presettle_tolerance = 1e9;    // skip the pre-settling: only the census is tested here
  p.presettle_unbalanced = 1e9;
  {
    BiaxialRun clean(l.assembly, l.contacts, p);
    CHECK(clean.input_overlaps().count == 0);
  }
  Assembly a = l.assembly;
  a.position[1] = a.position[0] + Vec2(0.1 * a.radius[0], 0);  // nearly coincident with disk 0
  BiaxialRun run(a, {}, p);
  CHECK(run.input_overlaps().count >= 1);
  CHECK(run.input_overlaps().worst > 1.5);
  CHECK(std::min(run.input_overlaps().i, run.input_overlaps().j) == 0);
  CHECK(std::max(run.input_overlaps().i, run.input_overlaps().j) == 1);
  // the census survives a checkpoint
  std::vector<char> b;
  run.serialize(b);
  BiaxialRun back;
  std::size_t off = 0;
  back.deserialize(b, off);
  CHECK(back.input_overlaps().count == run.input_overlaps().count);
  a.position[1] = a.position[0];
  CHECK_THROWS_AS(BiaxialRun(a, {}, p), std::invalid_argument);
}

TEST_CASE("compaction refuses non-finite and extreme parameters instead of crashing") {
  dem::CompactionParams c = dem::compaction_preset("loose");
  c.n_small = 30;
  c.n_large = 20;
  for (double dl : std::vector<double>{INFINITY, NAN, 1e300, 1e3})  // inf and 1e300 crashed the gas placement
  {
    dem::CompactionParams q = c;
    q.d_large = dl;
    CHECK_THROWS_AS(dem::granular_gas(q), std::invalid_argument);
  }
  dem::CompactionParams q = c;
  q.d_small = INFINITY;
  CHECK_THROWS_AS(dem::granular_gas(q), std::invalid_argument);
  q = c;
  q.gas_speed = NAN;
  CHECK_THROWS_AS(dem::compact(q), std::invalid_argument);
  q = c;
  q.d_large = 100.0;  // the largest ratio accepted
  CHECK(dem::granular_gas(q).size() == 50);
}

#include "dem/biaxial.hpp"

#include "dem/bytes.hpp"
#include "dem/servo.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "geometry/bulk.hpp"

namespace gran::dem {

std::vector<double> default_forward_snapshots() {
  const double pct[] = {0, 0.1, 0.2, 0.4, 0.6, 1, 1.5, 2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 22, 25, 30};
  std::vector<double> v;
  for (double x : pct) v.push_back(x / 100);
  return v;
}

std::vector<double> default_reverse_snapshots() {
  const double pct[] = {29.9, 29.8, 29.6, 29.4, 29, 28.5, 28, 27, 26, 25, 24,
                        22, 20, 18, 16, 14, 12, 10, 8, 5, 1};
  std::vector<double> v;
  for (double x : pct) v.push_back(x / 100);
  return v;
}

namespace {
double d_min(const Assembly& a) {
  double r = INFINITY;
  for (double x : a.radius) r = std::min(r, x);
  return 2 * r;
}
}  // namespace

BiaxialRun::BiaxialRun(const Assembly& a, const std::vector<Contact>& history, const BiaxialParams& p)
    : p_(p) {
  if (!(p.inertial_number > 0) || !(p.kappa > 0) || !(p.p0 > 0))
    throw std::invalid_argument("inertial number, kappa and p0 must be > 0");
  if (!(p.slow_inertial_number >= 0) || !(p.slow_strain >= 0) || !std::isfinite(p.slow_strain))
    throw std::invalid_argument("slow inertial number and slow strain must be >= 0");
  if ((p.slow_inertial_number > 0) != (p.slow_strain > 0))
    throw std::invalid_argument("a rate schedule needs both a slow inertial number and a slow strain > 0");
  if (!(p.eps_max > 0 && p.eps_max < 0.9)) throw std::invalid_argument("eps_max must be in (0, 0.9)");
  if (p.reverse && !(p.eps_end < p.eps_max)) throw std::invalid_argument("eps_end must be < eps_max");
  if (!(p.movement_increment >= 0)) throw std::invalid_argument("movement increment must be >= 0");
  if (p.reverse && !std::isfinite(p.eps_end)) throw std::invalid_argument("eps_end must be finite");
  for (const auto* list : {&p.snapshots_forward, &p.snapshots_reverse})
    for (double e : *list)
      if (!std::isfinite(e)) throw std::invalid_argument("snapshot strains must be finite");
  if (std::abs(a.cell.H(0, 1)) > 0 || std::abs(a.cell.H(1, 0)) > 0)
    throw std::invalid_argument("biaxial loading needs a rectangular cell");
  DemParams dp;
  dp.law = stiffness_scaled_law(p.kappa, p.p0, p.kt_ratio, p.mu);
  dp.normal_damping_ratio = p.normal_damping_ratio;
  dp.damping = p.damping;
  dp.dt_fraction = p.dt_fraction;
  dp.dt = p.dt;
  dp.skin = p.skin;
  // the assembly's velocities are total; it is at rest or nearly (relaxed), L = 0 initially
  sys_ = DemSystem(a, dp, Mat2::Zero(), history);
  input_overlaps_ = sys_.overlaps_above(p.max_overlap);
  if (input_overlaps_.count > 0 && !(input_overlaps_.closest > 1e-12 * d_min(a)))
    throw std::invalid_argument("two disks have the same centre (no contact normal between them)");
  // pre-settling at p0 with this contact law (see header)
  auto settled = [&] {
    return std::abs(sys_.mean_stress() / p.p0 - 1) < p.presettle_tolerance &&
           sys_.unbalanced_force() < p.presettle_unbalanced;
  };
  if (!settled()) {
    sys_.set_damping(p.presettle_damping);
    const IsotropicBarostat barostat{p.p0, p.presettle_rate};
    for (long k = 1;; ++k) {
      barostat.apply(sys_);
      sys_.step();
      if (k % 100 == 0) {
        if (!sys_.finite()) throw std::runtime_error("pre-settling at p0: non-finite state");
        if (settled()) break;
        if (k > p.presettle_max_steps)
          throw std::runtime_error("pre-settling at p0 did not converge in " + std::to_string(k) + " steps");
      }
    }
    sys_.set_damping(p.damping);
    sys_.set_velocity_gradient(Mat2::Zero());
    presettle_steps_ = sys_.step_count();
  }
  L10_ = sys_.H()(0, 0);
  L20_ = sys_.H()(1, 1);
  double dsum = 0;
  for (double r : a.radius) dsum += 2 * r;
  d_mean_ = dsum / static_cast<double>(a.size());
  rate_ = p.inertial_number * std::sqrt(p.p0 / 1.0) / d_mean_;  // rho = 1
  slow_rate_ = p.slow_inertial_number * std::sqrt(p.p0 / 1.0) / d_mean_;
  std::sort(p_.snapshots_forward.begin(), p_.snapshots_forward.end());
  std::sort(p_.snapshots_reverse.begin(), p_.snapshots_reverse.end(), std::greater<double>());
  apply_servo(sys_, kForward, rate_now());
}

double BiaxialRun::eps11() const { return (L10_ - sys_.H()(0, 0)) / L10_; }
double BiaxialRun::eps22() const { return (L20_ - sys_.H()(1, 1)) / L20_; }

double BiaxialRun::q_over_p() const {
  const Mat2 s = sys_.stress();
  const double pm = 0.5 * (s(0, 0) + s(1, 1));
  return pm != 0 ? (s(0, 0) - s(1, 1)) / pm : 0.0;
}

namespace {
// Length of the union of the intervals [a_k, b_k] (the slow stretches of one phase).
double union_length(std::vector<std::pair<double, double>> iv) {
  std::sort(iv.begin(), iv.end());
  double total = 0, lo = 0, hi = -INFINITY;
  for (const auto& [a, b] : iv) {
    if (a > hi) { if (hi > lo) total += hi - lo; lo = a; hi = b; }
    else hi = std::max(hi, b);
  }
  if (hi > lo) total += hi - lo;
  return total;
}
}  // namespace

double BiaxialRun::steps_to_phase_end(double e, int phase) const {
  // the phase's path left, [lo, hi], and its slow stretches clipped to it
  const bool fwd = phase == kForward;
  if (!fwd && (phase != kReverse || !p_.reverse)) return 0;
  const double lo = fwd ? std::max(0.0, e) : p_.eps_end, hi = fwd ? p_.eps_max : std::min(e, p_.eps_max);
  if (!(hi > lo)) return 0;
  double slow = 0;
  if (slow_rate_ > 0) {
    std::vector<std::pair<double, double>> iv;
    for (double t : fwd ? p_.snapshots_forward : p_.snapshots_reverse) {
      const double a = std::max(lo, fwd ? t - p_.slow_strain : t), b = std::min(hi, fwd ? t : t + p_.slow_strain);
      if (b > a) iv.emplace_back(a, b);
    }
    slow = union_length(iv);
  }
  return (hi - lo - slow) / (rate_ * sys_.dt()) + (slow > 0 ? slow / (slow_rate_ * sys_.dt()) : 0.0);
}

long BiaxialRun::total_steps_estimate() const {
  return static_cast<long>(steps_to_phase_end(0, kForward) + steps_to_phase_end(p_.eps_max, kReverse));
}

double BiaxialRun::rate_now() const {
  if (!(slow_rate_ > 0)) return rate_;
  const double e = eps11();
  // slow within slow_strain before the next snapshot of this phase (and at it: the movements)
  if (phase_ == kForward && next_fwd_ < p_.snapshots_forward.size())
    return p_.snapshots_forward[next_fwd_] - e <= p_.slow_strain ? slow_rate_ : rate_;
  if (phase_ == kReverse && next_rev_ < p_.snapshots_reverse.size())
    return e - p_.snapshots_reverse[next_rev_] <= p_.slow_strain ? slow_rate_ : rate_;
  return rate_;
}

void BiaxialRun::apply_servo(DemSystem& s, int phase, double rate) const {
  const double L1 = s.H()(0, 0);
  const double sign = phase == kForward ? -1.0 : 1.0;  // forward: width shrinks
  const double L11 = sign * rate * L10_ / L1;            // constant engineering rate
  const double err = s.mean_stress() / p_.p0 - 1.0;
  // stiffness-scaled gain (PFC-style servo): fraction alpha of the error corrected per step
  const double L22 = -L11 + p_.servo_alpha * err / (p_.kappa * s.dt());
  Mat2 L = Mat2::Zero();
  L(0, 0) = L11;
  L(1, 1) = L22;
  s.set_velocity_gradient(L);
}

Snapshot BiaxialRun::state_of(const DemSystem& s, int phase) const {
  Snapshot f;
  f.step = s.step_count();
  f.time = s.time();
  f.phase = phase;
  f.assembly = s.assembly();
  f.contacts = s.contacts();
  f.velocity_gradient = s.L();
  f.strain = Vec2((L10_ - s.H()(0, 0)) / L10_, (L20_ - s.H()(1, 1)) / L20_);
  f.stress = s.stress();
  return f;
}

void BiaxialRun::take_snapshot(int phase) {
  Snapshot f = state_of(sys_, phase);
  if (p_.movement_increment > 0) {
    DemSystem c = sys_;  // branch: movements over the following d_eps, main run untouched
    const double e0 = f.strain[0];
    const std::size_t n = c.size();
    std::vector<Vec2> x0(n);
    std::vector<double> th0(n);
    for (std::size_t k = 0; k < n; ++k) { x0[k] = c.unwrapped_position(k); th0[k] = c.rotation(k); }
    const Mat2 H0 = c.H();
    double de = 0;
    long guard = 0;
    // at the rate the snapshot was reached at (the slow one under a schedule)
    const double rate = rate_now();
    const long limit = 10 * static_cast<long>(p_.movement_increment / (rate * c.dt())) + 10;
    while (de < p_.movement_increment) {
      apply_servo(c, phase, rate);
      c.step();
      de = std::abs((L10_ - c.H()(0, 0)) / L10_ - e0);
      if (++guard > limit) throw std::runtime_error("movement increment did not complete");
    }
    f.movement_increment = de;
    f.displacement_rate.resize(n);
    f.rotation_rate.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      f.displacement_rate[k] = (c.unwrapped_position(k) - x0[k]) / de;
      f.rotation_rate[k] = (c.rotation(k) - th0[k]) / de;
    }
    f.cell_rate = (c.H() - H0) / de;
  }
  frames_.push_back(std::move(f));
}

void BiaxialRun::sample() {
  BulkSample b;
  b.step = sys_.step_count();
  b.time = sys_.time();
  b.phase = phase_;
  b.stress = sys_.stress();
  b.strain = Vec2(eps11(), eps22());
  b.edges = Vec2(sys_.H()(0, 0), sys_.H()(1, 1));
  b.void_ratio = sys_.void_ratio();
  const Assembly a = sys_.assembly();
  const std::vector<Contact> cs = sys_.contacts();
  b.coordination = geometry::coordination(a.size(), cs);
  b.fabric = geometry::satake_fabric(a, cs);
  b.kinetic_energy = sys_.kinetic_energy();
  b.unbalanced_force = sys_.unbalanced_force();
  b.servo_error = p_over_p0() - 1.0;
  series_.push_back(b);
}

void BiaxialRun::check_guards() const {
  auto fail = [&](const std::string& cause) {
    std::ostringstream os;
    os << "step " << sys_.step_count() << ", eps11 = " << eps11() << ": " << cause;
    throw std::runtime_error(os.str());
  };
  if (!sys_.finite()) fail("non-finite positions, velocities or forces (NaN)");
  const double ov = sys_.max_overlap_ratio();
  if (ov > p_.max_overlap) {
    std::ostringstream os;
    os << "overlap " << ov << " of the smaller radius exceeds " << p_.max_overlap << " (too soft or too fast)";
    fail(os.str());
  }
  const double ke = sys_.kinetic_energy() / static_cast<double>(sys_.size()) / (p_.p0 * d_mean_ * d_mean_);
  if (ke > p_.ke_limit) {
    std::ostringstream os;
    os << "kinetic energy per particle " << ke << " p0 d^2 exceeds " << p_.ke_limit << " (explosion)";
    fail(os.str());
  }
  const double err = std::abs(p_over_p0() - 1.0);
  if (err > p_.servo_runaway) {
    std::ostringstream os;
    os << "servo runaway: |p/p0 - 1| = " << err << " > " << p_.servo_runaway;
    fail(os.str());
  }
}

void BiaxialRun::advance(long max_steps) {
  for (long k = 0; k < max_steps && phase_ != kDone; ++k) {
    // snapshots due at the current strain (the start state included)
    const double e = eps11();
    if (phase_ == kForward) {
      while (next_fwd_ < p_.snapshots_forward.size() && e >= p_.snapshots_forward[next_fwd_] - 1e-12) {
        check_guards();
        take_snapshot(kForward);
        ++next_fwd_;
      }
      if (e >= p_.eps_max) {
        check_guards();
        next_fwd_ = p_.snapshots_forward.size();
        phase_ = p_.reverse ? kReverse : kDone;
        if (phase_ == kReverse) {
          // snapshots above eps_max cannot be reached in reverse; skip them
          while (next_rev_ < p_.snapshots_reverse.size() && p_.snapshots_reverse[next_rev_] > e) ++next_rev_;
        }
        return;  // phase end: the caller may checkpoint
      }
    } else {
      while (next_rev_ < p_.snapshots_reverse.size() && e <= p_.snapshots_reverse[next_rev_] + 1e-12) {
        check_guards();
        take_snapshot(kReverse);
        ++next_rev_;
      }
      if (e <= p_.eps_end) {
        check_guards();
        phase_ = kDone;
        return;
      }
    }
    const double rate = rate_now();
    if (slow_rate_ > 0) {  // uniform in strain: the clock counts base-rate steps
      if (series_.empty() || series_clock_ >= static_cast<double>(p_.series_every) * (1 - 1e-12)) {
        sample();
        series_clock_ = 0;
      }
      series_clock_ += rate / rate_;
    } else if (sys_.step_count() % p_.series_every == 0) {
      sample();
    }
    apply_servo(sys_, phase_, rate);
    sys_.step();
    const double err = std::abs(p_over_p0() - 1.0);
    ServoStats& st = phase_ == kForward ? fwd_ : rev_;
    st.sum_abs += err;
    st.max_abs = std::max(st.max_abs, err);
    ++st.count;
    if (!(err <= p_.servo_runaway) || sys_.step_count() % p_.check_every == 0) check_guards();
  }
}

// ---------------------------------------------------------------- exact restart
using namespace bytes;  // put, put_vec, get, get_vec
namespace {
void put_assembly(std::vector<char>& o, const Assembly& a) {
  put(o, a.cell.H);
  put_vec(o, a.radius); put_vec(o, a.mass); put_vec(o, a.inertia); put_vec(o, a.species);
  put_vec(o, a.position); put_vec(o, a.image); put_vec(o, a.velocity);
  put_vec(o, a.angular_velocity); put_vec(o, a.rotation);
}
void get_assembly(const std::vector<char>& b, std::size_t& off, Assembly& a) {
  get(b, off, a.cell.H);
  get_vec(b, off, a.radius); get_vec(b, off, a.mass); get_vec(b, off, a.inertia); get_vec(b, off, a.species);
  get_vec(b, off, a.position); get_vec(b, off, a.image); get_vec(b, off, a.velocity);
  get_vec(b, off, a.angular_velocity); get_vec(b, off, a.rotation);
}
// Contact has padding: write field by field
void put_contacts(std::vector<char>& o, const std::vector<Contact>& cs) {
  put<std::uint64_t>(o, cs.size());
  for (const Contact& c : cs) {
    put(o, c.i); put(o, c.j); put(o, c.shift); put(o, c.fn); put(o, c.ft); put(o, c.overlap);
    put(o, c.ut); put<std::uint8_t>(o, c.sliding);
  }
}
void get_contacts(const std::vector<char>& b, std::size_t& off, std::vector<Contact>& cs) {
  std::uint64_t n = 0;
  get(b, off, n);
  if (n > b.size()) throw std::runtime_error("checkpoint truncated");
  cs.resize(n);
  for (Contact& c : cs) {
    std::uint8_t sl = 0;
    get(b, off, c.i); get(b, off, c.j); get(b, off, c.shift); get(b, off, c.fn); get(b, off, c.ft);
    get(b, off, c.overlap); get(b, off, c.ut); get(b, off, sl);
    c.sliding = sl != 0;
  }
}
}  // namespace

void BiaxialRun::serialize(std::vector<char>& o) const {
  put<std::uint32_t>(o, 0x42495833u);  // "BIX3"
  // parameters (scalars, then the snapshot lists)
  put(o, p_.p0); put(o, p_.kappa); put(o, p_.kt_ratio); put(o, p_.mu); put(o, p_.inertial_number);
  put(o, p_.slow_inertial_number); put(o, p_.slow_strain);
  put(o, p_.eps_max); put(o, p_.eps_end); put<std::uint8_t>(o, p_.reverse); put(o, p_.servo_alpha);
  put(o, p_.damping); put(o, p_.normal_damping_ratio); put(o, p_.dt_fraction); put(o, p_.dt); put(o, p_.skin);
  put_vec(o, p_.snapshots_forward); put_vec(o, p_.snapshots_reverse);
  put(o, p_.movement_increment); put(o, p_.series_every); put(o, p_.check_every);
  put(o, p_.max_overlap); put(o, p_.ke_limit); put(o, p_.servo_runaway);
  sys_.serialize(o);
  put(o, phase_); put(o, L10_); put(o, L20_); put(o, rate_); put(o, slow_rate_); put(o, series_clock_); put(o, d_mean_);
  put<std::uint64_t>(o, next_fwd_); put<std::uint64_t>(o, next_rev_); put(o, presettle_steps_);
  put(o, fwd_); put(o, rev_);
  put<std::uint64_t>(o, input_overlaps_.count); put(o, input_overlaps_.worst); put(o, input_overlaps_.i);
  put(o, input_overlaps_.j); put(o, input_overlaps_.closest);
  put<std::uint64_t>(o, frames_.size());
  for (const Snapshot& f : frames_) {
    put(o, f.step); put(o, f.time); put(o, f.phase);
    put_assembly(o, f.assembly);
    put_contacts(o, f.contacts);
    put(o, f.velocity_gradient); put(o, f.strain); put(o, f.stress);
    put(o, f.movement_increment); put_vec(o, f.displacement_rate); put_vec(o, f.rotation_rate);
    put(o, f.cell_rate);
  }
  put<std::uint64_t>(o, series_.size());
  for (const BulkSample& b : series_) {
    put(o, b.step); put(o, b.time); put(o, b.phase); put(o, b.stress); put(o, b.strain); put(o, b.edges);
    put(o, b.void_ratio); put(o, b.coordination); put(o, b.fabric); put(o, b.kinetic_energy);
    put(o, b.unbalanced_force); put(o, b.servo_error);
  }
  put<std::uint32_t>(o, 0x454e4421u);  // "END!"
}

void BiaxialRun::deserialize(const std::vector<char>& b, std::size_t& off) {
  std::uint32_t magic = 0;
  get(b, off, magic);
  // BIX2: the same block before the rate schedule existed (read as a run without one)
  const bool schedule = magic == 0x42495833u;
  if (!schedule && magic != 0x42495832u) throw std::runtime_error("not a biaxial state block (or one of an older version)");
  std::uint8_t rev = 0;
  get(b, off, p_.p0); get(b, off, p_.kappa); get(b, off, p_.kt_ratio); get(b, off, p_.mu);
  get(b, off, p_.inertial_number);
  p_.slow_inertial_number = p_.slow_strain = 0;
  if (schedule) { get(b, off, p_.slow_inertial_number); get(b, off, p_.slow_strain); }
  get(b, off, p_.eps_max); get(b, off, p_.eps_end); get(b, off, rev);
  p_.reverse = rev != 0;
  get(b, off, p_.servo_alpha); get(b, off, p_.damping); get(b, off, p_.normal_damping_ratio);
  get(b, off, p_.dt_fraction); get(b, off, p_.dt); get(b, off, p_.skin);
  get_vec(b, off, p_.snapshots_forward); get_vec(b, off, p_.snapshots_reverse);
  get(b, off, p_.movement_increment); get(b, off, p_.series_every); get(b, off, p_.check_every);
  get(b, off, p_.max_overlap); get(b, off, p_.ke_limit); get(b, off, p_.servo_runaway);
  sys_.deserialize(b, off);
  std::uint64_t nf = 0, nr = 0;
  get(b, off, phase_); get(b, off, L10_); get(b, off, L20_); get(b, off, rate_);
  slow_rate_ = series_clock_ = 0;
  if (schedule) { get(b, off, slow_rate_); get(b, off, series_clock_); }
  get(b, off, d_mean_);
  if (!(slow_rate_ >= 0) || !(p_.slow_strain >= 0) || !(series_clock_ >= 0) || !std::isfinite(series_clock_))
    throw std::runtime_error("checkpoint corrupt (rate schedule)");
  get(b, off, nf); get(b, off, nr); get(b, off, presettle_steps_);
  next_fwd_ = nf;
  next_rev_ = nr;
  get(b, off, fwd_); get(b, off, rev_);
  std::uint64_t no = 0;
  get(b, off, no); get(b, off, input_overlaps_.worst); get(b, off, input_overlaps_.i);
  get(b, off, input_overlaps_.j); get(b, off, input_overlaps_.closest);
  input_overlaps_.count = no;
  std::uint64_t n = 0;
  get(b, off, n);
  if (n > b.size()) throw std::runtime_error("checkpoint truncated");
  frames_.resize(n);
  for (Snapshot& f : frames_) {
    get(b, off, f.step); get(b, off, f.time); get(b, off, f.phase);
    get_assembly(b, off, f.assembly);
    get_contacts(b, off, f.contacts);
    get(b, off, f.velocity_gradient); get(b, off, f.strain); get(b, off, f.stress);
    get(b, off, f.movement_increment); get_vec(b, off, f.displacement_rate); get_vec(b, off, f.rotation_rate);
    get(b, off, f.cell_rate);
  }
  get(b, off, n);
  if (n > b.size()) throw std::runtime_error("checkpoint truncated");
  series_.resize(n);
  for (BulkSample& s : series_) {
    get(b, off, s.step); get(b, off, s.time); get(b, off, s.phase); get(b, off, s.stress); get(b, off, s.strain);
    get(b, off, s.edges); get(b, off, s.void_ratio); get(b, off, s.coordination); get(b, off, s.fabric);
    get(b, off, s.kinetic_energy); get(b, off, s.unbalanced_force); get(b, off, s.servo_error);
  }
  get(b, off, magic);
  if (magic != 0x454e4421u) throw std::runtime_error("checkpoint corrupt (end marker)");
  // what the final write reads: per-particle arrays of one length, contacts naming particles
  if (phase_ != kForward && phase_ != kReverse && phase_ != kDone) throw std::runtime_error("checkpoint corrupt (phase)");
  for (const Snapshot& f : frames_) {
    const Assembly& a = f.assembly;
    const std::size_t np = a.radius.size();
    if (a.mass.size() != np || a.inertia.size() != np || a.species.size() != np || a.position.size() != np ||
        a.image.size() != np || a.velocity.size() != np || a.angular_velocity.size() != np || a.rotation.size() != np ||
        (!f.displacement_rate.empty() && f.displacement_rate.size() != np) ||
        f.rotation_rate.size() != f.displacement_rate.size())
      throw std::runtime_error("checkpoint corrupt (frame arrays)");
    for (const Contact& c : f.contacts)
      if (c.i < 0 || c.j < 0 || static_cast<std::size_t>(c.i) >= np || static_cast<std::size_t>(c.j) >= np)
        throw std::runtime_error("checkpoint corrupt (frame contact)");
  }
}

}  // namespace gran::dem

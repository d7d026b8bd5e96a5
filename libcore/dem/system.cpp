#include "dem/system.hpp"

#include "dem/bytes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "dem/integrator.hpp"
#include "dem/pair_force.hpp"
#include "geometry/periodic.hpp"

namespace gran::dem {

namespace {
PairKernel g_pair_kernel = PairKernel::simd;

}  // namespace

void set_scalar_pair_pass(bool scalar) { g_pair_kernel = scalar ? PairKernel::scalar : PairKernel::simd; }
std::string pair_pass_kernel() {
  return g_pair_kernel == PairKernel::scalar ? std::string("scalar") : "simd " + simd_target();
}

double critical_time_step(double kn, double kt, double m_min) {
  const double w2 = std::max(2.0 * kn / m_min, 6.0 * kt / m_min);
  return 2.0 / std::sqrt(w2);
}

DemSystem::DemSystem(const Assembly& a, const DemParams& p, const Mat2& L,
                     const std::vector<Contact>& history)
    : p_(p), H_(a.cell.H), L_(L) {
  const std::size_t n = a.size();
  if (n < 2) throw std::invalid_argument("DEM needs at least 2 particles");
  if (a.position.size() != n || a.mass.size() != n || a.inertia.size() != n)
    throw std::invalid_argument("assembly arrays of unequal length");
  if (!(std::abs(H_.determinant()) > 0)) throw std::invalid_argument("degenerate cell matrix");
  for (std::size_t k = 0; k < n; ++k)
    if (!(a.radius[k] > 0) || !(a.mass[k] > 0) || !(a.inertia[k] > 0))
      throw std::invalid_argument("particle " + std::to_string(k) + ": radius, mass and inertia must be > 0");
  const Mat2 Hinv = H_.inverse();
  // Internal order: Morton (Z) order of 2-diameter bins in reduced coordinates, so that
  // neighbours in space are neighbours in memory (the pair passes gather far less across cache
  // lines on large specimens). Reduced coordinates change only by non-affine motion, so the order
  // stays good over a whole loading path. ext_[k] = id in the assembly of internal particle k.
  {
    double dmax = 0;
    for (double r : a.radius) dmax = std::max(dmax, 2 * r);
    const Vec2 wdt = geometry::face_widths(a.cell);
    const int nbx = std::max(1, std::min(65535, static_cast<int>(wdt[0] / (2 * dmax))));
    const int nby = std::max(1, std::min(65535, static_cast<int>(wdt[1] / (2 * dmax))));
    std::vector<std::uint64_t> key(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 sr = Hinv * a.position[k];
      const double fx = sr[0] - std::floor(sr[0]), fy = sr[1] - std::floor(sr[1]);
      const auto bx = static_cast<std::uint32_t>(std::min(nbx - 1, static_cast<int>(fx * nbx)));
      const auto by = static_cast<std::uint32_t>(std::min(nby - 1, static_cast<int>(fy * nby)));
      std::uint64_t m = 0;
      for (int b = 0; b < 16; ++b) m |= ((std::uint64_t{bx} >> b & 1) << (2 * b)) | ((std::uint64_t{by} >> b & 1) << (2 * b + 1));
      key[k] = m;
    }
    ext_.resize(n);
    for (std::size_t k = 0; k < n; ++k) ext_[k] = static_cast<int>(k);
    std::stable_sort(ext_.begin(), ext_.end(), [&](int x, int y) { return key[x] < key[y]; });
    int_.resize(n);
    for (std::size_t k = 0; k < n; ++k) int_[ext_[k]] = static_cast<int>(k);
  }
  r_.resize(n);
  m_.resize(n);
  inv_m_.resize(n);
  inv_I_.resize(n);
  double m_min = INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    const int e = ext_[k];
    r_[k] = a.radius[e];
    m_[k] = a.mass[e];
    inv_m_[k] = 1.0 / m_[k];
    inv_I_[k] = 1.0 / a.inertia[e];
    m_min = std::min(m_min, m_[k]);
    rmax_ = std::max(rmax_, r_[k]);
  }
  if (p_.dt <= 0) p_.dt = p_.dt_fraction * critical_time_step(p_.law.kn, p_.law.kt, m_min);
  if (p_.normal_damping_ratio > 0)
    p_.law.cn = 2.0 * p_.normal_damping_ratio * std::sqrt(p_.law.kn * 0.5 * m_min);
  sx_.resize(n); sy_.resize(n); ux_.resize(n); uy_.resize(n); w_.resize(n); theta_.resize(n);
  imx_.resize(n); imy_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int e = ext_[k];
    const Vec2 s = Hinv * a.position[e];
    sx_[k] = s[0];
    sy_[k] = s[1];
    const Vec2 v = a.velocity.empty() ? Vec2::Zero() : Vec2(a.velocity[e] - L_ * a.position[e]);
    ux_[k] = v[0];
    uy_[k] = v[1];
    w_[k] = a.angular_velocity.empty() ? 0.0 : a.angular_velocity[e];
    theta_[k] = a.rotation.empty() ? 0.0 : a.rotation[e];
    imx_[k] = a.image.empty() ? 0 : a.image[e][0];
    imy_[k] = a.image.empty() ? 0 : a.image[e][1];
  }
  fx_.assign(n, 0); fy_.assign(n, 0); tq_.assign(n, 0);
  rebuild();
  // seed the tangential history from the given contacts (key i < j, shift of j seen from i,
  // relative to the wrapped positions of the assembly = our positions after rebuild's wrap)
  if (!history.empty()) {
    for (const Contact& c : history) {
      if (c.i < 0 || c.j < 0 || c.i >= static_cast<int>(n) || c.j >= static_cast<int>(n))
        throw std::invalid_argument("contact particle id out of range");
      int i = int_[c.i], j = int_[c.j], kx = c.shift[0], ky = c.shift[1];
      if (i > j) { std::swap(i, j); kx = -kx; ky = -ky; }
      // positions given were wrapped, rebuild() may have re-wrapped by wrapx_/wrapy_
      kx += wrapx_[j] - wrapx_[i];
      ky += wrapy_[j] - wrapy_[i];
      for (int q = old_start_[i]; q < old_start_[i + 1]; ++q)
        if (pj_[q] == j && pkx_[q] == kx && pky_[q] == ky) { put_[q] = c.ut; break; }
    }
  }
  // forces at t = 0 without a tangential increment (pure evaluation of the stored state)
  const double dt = p_.dt;
  p_.dt = 0;
  pack_records(arrays());
  compute_forces(0.0);
  p_.dt = dt;
}

// ---------------------------------------------------------------- neighbour list
void DemSystem::rebuild() {
  const std::size_t n = r_.size();
  ++rebuilds_;
  const Cell cell = [&] { Cell c; c.H = H_; return c; }();
  const double cut = 2.0 * rmax_ + p_.skin;
  if (geometry::half_width(cell) <= cut)
    throw std::runtime_error("cell too small for the contact cutoff (half width " +
                             std::to_string(geometry::half_width(cell)) + " <= " + std::to_string(cut) + ")");
  // wrap reduced coordinates into [0,1), remembering the wraps to re-key the old history
  wrapx_.resize(n);
  wrapy_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double fxk = std::floor(sx_[k]), fyk = std::floor(sy_[k]);
    // a particle more than 1e9 cell widths away (or NaN) means the state diverged; casting its
    // wrap count to int would be undefined (found by fuzz_checkpoint: a huge finite velocity)
    if (!(std::abs(fxk) < 1e9) || !(std::abs(fyk) < 1e9))
      throw std::runtime_error("particle " + std::to_string(k) + " is " + std::to_string(std::max(std::abs(fxk), std::abs(fyk))) +
                               " cell widths away: the state diverged");
    int wx = static_cast<int>(fxk), wy = static_cast<int>(fyk);
    sx_[k] -= fxk;
    sy_[k] -= fyk;
    if (sx_[k] >= 1.0) { sx_[k] -= 1.0; ++wx; }
    if (sy_[k] >= 1.0) { sy_[k] -= 1.0; ++wy; }
    wrapx_[k] = wx;
    wrapy_[k] = wy;
    imx_[k] += wx;
    imy_[k] += wy;
  }
  // candidate pairs
  npi_.clear(); npj_.clear(); npkx_.clear(); npky_.clear();
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  const double sk = p_.skin;
  auto consider = [&](int i, int j, int kx, int ky) {
    const double dx = sx_[j] + kx - sx_[i], dy = sy_[j] + ky - sy_[i];
    const double lx = h00 * dx + h01 * dy, ly = h10 * dx + h11 * dy;
    const double rc = r_[i] + r_[j] + sk;
    if (lx * lx + ly * ly < rc * rc) {
      if (i < j) { npi_.push_back(i); npj_.push_back(j); npkx_.push_back(kx); npky_.push_back(ky); }
      else { npi_.push_back(j); npj_.push_back(i); npkx_.push_back(-kx); npky_.push_back(-ky); }
    }
  };
  const Vec2 wdt = geometry::face_widths(cell);
  const int nbx = static_cast<int>(wdt[0] / cut), nby = static_cast<int>(wdt[1] / cut);
  if (nbx >= 3 && nby >= 3) {
    // cell list in reduced coordinates: bins of reduced size >= cut / face width
    bin_head_.assign(static_cast<std::size_t>(nbx) * nby, -1);
    bin_next_.resize(n);
    for (int k = static_cast<int>(n) - 1; k >= 0; --k) {
      const int bx = std::min(nbx - 1, static_cast<int>(sx_[k] * nbx));
      const int by = std::min(nby - 1, static_cast<int>(sy_[k] * nby));
      const int b = by * nbx + bx;
      bin_next_[k] = bin_head_[b];
      bin_head_[b] = k;
    }
    static const int stencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};  // half stencil
    for (int by = 0; by < nby; ++by)
      for (int bx = 0; bx < nbx; ++bx) {
        const int b = by * nbx + bx;
        for (int i = bin_head_[b]; i >= 0; i = bin_next_[i])
          for (int j = bin_next_[i]; j >= 0; j = bin_next_[j]) consider(i, j, 0, 0);
        for (const auto& st : stencil) {
          int cx = bx + st[0], cy = by + st[1], kx = 0, ky = 0;
          if (cx < 0) { cx += nbx; kx = -1; } else if (cx >= nbx) { cx -= nbx; kx = 1; }
          if (cy >= nby) { cy -= nby; ky = 1; }
          const int c = cy * nbx + cx;
          for (int i = bin_head_[b]; i >= 0; i = bin_next_[i])
            for (int j = bin_head_[c]; j >= 0; j = bin_next_[j]) consider(i, j, kx, ky);
        }
      }
  } else {
    // small cell: all pairs, nearest image in reduced coordinates (unique: half width > cut)
    for (int i = 0; i < static_cast<int>(n); ++i)
      for (int j = i + 1; j < static_cast<int>(n); ++j) {
        const int kx = -static_cast<int>(std::nearbyint(sx_[j] - sx_[i]));
        const int ky = -static_cast<int>(std::nearbyint(sy_[j] - sy_[i]));
        consider(i, j, kx, ky);
      }
  }
  // sort candidates by (i, j, kx, ky): counting sort on i, insertion sort within each i
  const std::size_t np = npi_.size();
  std::vector<int>& start = bin_next_;  // reuse as scratch? no: keep separate below
  (void)start;
  std::vector<int> cnt(n + 1, 0);
  for (std::size_t q = 0; q < np; ++q) ++cnt[npi_[q] + 1];
  for (std::size_t k = 0; k < n; ++k) cnt[k + 1] += cnt[k];
  std::vector<int> order(np);
  {
    std::vector<int> pos(cnt.begin(), cnt.end() - 1);
    for (std::size_t q = 0; q < np; ++q) order[pos[npi_[q]]++] = static_cast<int>(q);
  }
  auto less = [&](int a, int b) {
    if (npj_[a] != npj_[b]) return npj_[a] < npj_[b];
    if (npkx_[a] != npkx_[b]) return npkx_[a] < npkx_[b];
    return npky_[a] < npky_[b];
  };
  for (std::size_t k = 0; k < n; ++k)
    std::sort(order.begin() + cnt[k], order.begin() + cnt[k + 1], less);
  // new list with history carried over from the old one (old shifts re-keyed by the wraps)
  std::vector<int> ni(np), nj(np), nkx(np), nky(np);
  nput_.assign(np, 0.0);
  for (std::size_t q = 0; q < np; ++q) {
    const int o = order[q];
    ni[q] = npi_[o]; nj[q] = npj_[o]; nkx[q] = npkx_[o]; nky[q] = npky_[o];
  }
  if (!pi_.empty()) {
    for (std::size_t q = 0; q < np; ++q) {
      const int i = ni[q];
      for (int o = old_start_[i]; o < old_start_[i + 1]; ++o) {
        const int j = pj_[o];
        if (j != nj[q]) continue;
        if (pkx_[o] + wrapx_[j] - wrapx_[i] == nkx[q] && pky_[o] + wrapy_[j] - wrapy_[i] == nky[q]) {
          nput_[q] = put_[o];
          break;
        }
      }
    }
  }
  pi_.swap(ni); pj_.swap(nj); pkx_.swap(nkx); pky_.swap(nky);
  put_.swap(nput_);
  pfn_.assign(np, 0.0);
  pft_.assign(np, 0.0);
  pslide_.assign(np, 0);
  derive_pair_copies();
  na_ = 0;  // no force pass on this list yet
  act_fresh_ = true;
  old_start_.assign(cnt.begin(), cnt.end());
  sx0_ = sx_;
  sy0_ = sy_;
  H0_ = H_;
}

// hot-loop copies of the pair list (shift as doubles, radii per pair) and the particle -> pair
// lists: functions of pi_, pj_, pkx_, pky_ and r_ only (rebuild, and again after a restart)
void DemSystem::derive_pair_copies() {
  const std::size_t np = pi_.size();
  pkxd_.resize(np); pkyd_.resize(np); prs_.resize(np); pri_.resize(np); prj_.resize(np);
  for (std::size_t q = 0; q < np; ++q) {
    pkxd_[q] = pkx_[q];
    pkyd_[q] = pky_[q];
    pri_[q] = r_[pi_[q]];
    prj_[q] = r_[pj_[q]];
    prs_[q] = pri_[q] + prj_[q];
  }
  build_particle_pairs();
}

// particle -> pair lists (CSR) for the gather pass of compute_forces: particle k's entries
// ppair_[pstart_[k] .. pstart_[k+1]) are q (k = i of pair q) or np + q (k = j), in increasing q:
// direct offsets into the side-major per-pair outputs (i side at q, j side at np + q).
// Derived from pi_/pj_ only.
void DemSystem::build_particle_pairs() {
  const std::size_t n = r_.size(), np = pi_.size();
  pstart_.assign(n + 1, 0);
  for (std::size_t q = 0; q < np; ++q) { ++pstart_[pi_[q] + 1]; ++pstart_[pj_[q] + 1]; }
  for (std::size_t k = 0; k < n; ++k) pstart_[k + 1] += pstart_[k];
  pfill_.assign(pstart_.begin(), pstart_.end() - 1);
  ppair_.resize(2 * np);
  for (std::size_t q = 0; q < np; ++q) {
    ppair_[pfill_[pi_[q]]++] = static_cast<int>(q);
    ppair_[pfill_[pj_[q]]++] = static_cast<int>(np + q);
  }
}

// touching pairs act_[0..na_) of the last force pass, from its flags (made only when observed:
// contacts, energies, guards and checkpoints are rare next to force passes)
void DemSystem::refresh_active() const {
  if (act_fresh_) return;
  const std::size_t np = pi_.size();
  act_.resize(np);
  std::size_t na = 0;
  for (std::size_t q = 0; q < np; ++q) {
    act_[na] = static_cast<int>(q);
    na += touch_[q];
  }
  na_ = na;
  act_fresh_ = true;
}

// Safe while no pair outside the list can touch: with F = H H0^-1 and sigma its smallest singular
// value, |l| >= sigma |l0| - 2 dmax, |l0| >= R + skin, so the list is valid while
// sigma (R + skin) - 2 dmax >= R for the largest R = 2 rmax (and R = 0 when sigma >= 1).
bool DemSystem::need_rebuild() const {
  const Mat2 F = H_ * H0_.inverse();
  const Mat2 C = F.transpose() * F;
  const double tr = C.trace(), det = C.determinant();
  const double lmin = 0.5 * (tr - std::sqrt(std::max(0.0, tr * tr - 4 * det)));
  const double sigma = std::sqrt(std::max(0.0, lmin));
  const double budget = sigma * p_.skin - std::max(0.0, 1.0 - sigma) * 2.0 * rmax_;
  if (budget <= 0) return true;
  const double lim2 = 0.25 * budget * budget;
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  const std::size_t n = r_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = sx_[k] - sx0_[k], dy = sy_[k] - sy0_[k];
    const double ex = h00 * dx + h01 * dy, ey = h10 * dx + h11 * dy;
    if (ex * ex + ey * ey >= lim2) return true;
  }
  return false;
}

// ---------------------------------------------------------------- forces
// particle records of the pair pass (pair_force.hpp), 64-byte aligned in rec_
double* DemSystem::records() {
  const std::size_t n = r_.size();
  if (rec_.size() < kRecordDoubles * n + 8) rec_.assign(kRecordDoubles * n + 8, 0.0);
  double* R = rec_.data();
  return R + (64 - reinterpret_cast<std::uintptr_t>(R) % 64) % 64 / sizeof(double);
}

ParticleArrays DemSystem::arrays() {
  ParticleArrays a;
  a.n = r_.size();
  a.ux = ux_.data(); a.uy = uy_.data(); a.w = w_.data(); a.sx = sx_.data(); a.sy = sy_.data();
  a.theta = theta_.data();
  a.fx = fx_.data(); a.fy = fy_.data(); a.torque = tq_.data();
  a.inv_m = inv_m_.data(); a.inv_I = inv_I_.data(); a.radius = r_.data();
  a.sx0 = sx0_.data(); a.sy0 = sy0_.data();
  a.records = records();
  return a;
}

StepConstants DemSystem::step_constants() const {
  StepConstants c;
  c.dt = p_.dt;
  c.h = 0.5 * p_.dt;
  c.damping = p_.damping;
  c.L[0] = L_(0, 0); c.L[1] = L_(0, 1); c.L[2] = L_(1, 0); c.L[3] = L_(1, 1);
  c.H[0] = H_(0, 0); c.H[1] = H_(0, 1); c.H[2] = H_(1, 0); c.H[3] = H_(1, 1);
  const Mat2 Hi = H_.inverse();
  c.Hinv[0] = Hi(0, 0); c.Hinv[1] = Hi(0, 1); c.Hinv[2] = Hi(1, 0); c.Hinv[3] = Hi(1, 1);
  return c;
}

void DemSystem::compute_forces(double h) {
  const std::size_t n = r_.size();
  const std::size_t np = pi_.size();
  if (touch_.size() < np) touch_.resize(np);
  if (pfx_.size() < 2 * np) { pfx_.resize(2 * np); pfy_.resize(2 * np); }
  if (pt_.size() < 2 * np) pt_.resize(2 * np);
  // pass 1: every listed pair through the contact law (pair_force.hpp), masked by the touching
  // flag: pairs of the list out of contact get zero force and lose their history. Computing the
  // ~15 % of listed pairs that do not touch costs less than compacting them first.
  PairJob job;
  job.np = np;
  job.pi = pi_.data();
  job.pj = pj_.data();
  job.kx = pkxd_.data();
  job.ky = pkyd_.data();
  job.records = records();  // written by the last kick_drift or pack_records
  job.H[0] = H_(0, 0); job.H[1] = H_(0, 1); job.H[2] = H_(1, 0); job.H[3] = H_(1, 1);
  job.L[0] = L_(0, 0); job.L[1] = L_(0, 1); job.L[2] = L_(1, 0); job.L[3] = L_(1, 1);
  job.law = p_.law;
  job.dt = p_.dt;
  job.ut = put_.data();
  job.fn = pfn_.data();
  job.ft = pft_.data();
  job.touch = touch_.data();
  job.sliding = pslide_.data();
  job.fx = pfx_.data();
  job.fy = pfy_.data();
  job.torque = pt_.data();
  run_pair_pass(job, g_pair_kernel);
  // pass 2: per particle, gather its pairs from the particle -> pair lists built at rebuild (CSR
  // of direct offsets into the side-major outputs, increasing q): no scattered read-modify-write.
  // Two running sums per component halve the add-latency chain.
  const int* __restrict PS = pstart_.data();
  const int* __restrict PE = ppair_.data();
  const double* __restrict GX = pfx_.data();
  const double* __restrict GY = pfy_.data();
  const double* __restrict GT = pt_.data();
  double* __restrict FX = fx_.data();
  double* __restrict FY = fy_.data();
  double* __restrict TQ = tq_.data();
  for (std::size_t k = 0; k < n; ++k) {
    double fx0 = 0, fy0 = 0, tq0 = 0, fx1 = 0, fy1 = 0, tq1 = 0;
    const int e1 = PS[k + 1];
    int e = PS[k];
    for (; e + 1 < e1; e += 2) {
      const int o0 = PE[e], o1 = PE[e + 1];
      fx0 += GX[o0]; fy0 += GY[o0]; tq0 += GT[o0];
      fx1 += GX[o1]; fy1 += GY[o1]; tq1 += GT[o1];
    }
    if (e < e1) {
      const int o0 = PE[e];
      fx0 += GX[o0]; fy0 += GY[o0]; tq0 += GT[o0];
    }
    FX[k] = fx0 + fx1;
    FY[k] = fy0 + fy1;
    TQ[k] = tq0 + tq1;
  }
  s11_ = job.stress[0]; s12_ = job.stress[1]; s21_ = job.stress[2]; s22_ = job.stress[3];
  act_fresh_ = false;  // the list of touching pairs is made from the touching flags when observed
  if (h > 0) closing_kick(arrays(), step_constants());  // the closing half kick of velocity Verlet
}

void DemSystem::step() {
  const double dt = p_.dt;
  // cell update H(t+dt) = (I + L dt) H(t); then kick and drift of the fluctuations in the new cell
  H_ = (Mat2::Identity() + dt * L_) * H_;
  // skin budget of the list (see need_rebuild)
  const Mat2 F = H_ * H0_.inverse();
  const Mat2 C = F.transpose() * F;
  const double tr = C.trace(), det = C.determinant();
  const double sigma = std::sqrt(std::max(0.0, 0.5 * (tr - std::sqrt(std::max(0.0, tr * tr - 4 * det)))));
  const double budget = sigma * p_.skin - std::max(0.0, 1.0 - sigma) * 2.0 * rmax_;
  const double dmax2 = kick_drift(arrays(), step_constants());  // also writes the records
  ++step_;
  time_ += dt;
  if (budget <= 0 || dmax2 >= 0.25 * budget * budget) {
    rebuild();
    pack_records(arrays());  // positions were wrapped
  }
  compute_forces(0.5 * dt);  // forces at t + dt, then the closing half kick
}

// ---------------------------------------------------------------- observation
Mat2 DemSystem::stress() const {
  Mat2 s;
  s << s11_, s12_, s21_, s22_;
  return s / std::abs(H_.determinant());
}

double DemSystem::void_ratio() const {
  double as = 0;
  for (double r : r_) as += M_PI * r * r;
  return (std::abs(H_.determinant()) - as) / as;
}

double DemSystem::kinetic_energy() const {
  double e = 0;
  for (std::size_t k = 0; k < r_.size(); ++k)
    e += 0.5 * m_[k] * (ux_[k] * ux_[k] + uy_[k] * uy_[k]) + 0.5 * w_[k] * w_[k] / inv_I_[k];
  return e;
}

double DemSystem::elastic_energy() const {
  double e = 0;
  refresh_active();
  for (std::size_t k = 0; k < na_; ++k) {
    const int q = act_[k];
    const double delta = pfn_[q] / p_.law.kn;  // exact without dashpot
    e += 0.5 * p_.law.kn * delta * delta + 0.5 * p_.law.kt * put_[q] * put_[q];
  }
  return e;
}

std::size_t DemSystem::contact_count() const {
  std::size_t m = 0;
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  for (std::size_t q = 0; q < pi_.size(); ++q) {
    const int i = pi_[q], j = pj_[q];
    const double dx = sx_[j] + pkx_[q] - sx_[i], dy = sy_[j] + pky_[q] - sy_[i];
    const double lx = h00 * dx + h01 * dy, ly = h10 * dx + h11 * dy;
    const double rs = r_[i] + r_[j];
    if (lx * lx + ly * ly < rs * rs) ++m;
  }
  return m;
}

double DemSystem::unbalanced_force() const {
  double fc = 0;
  std::size_t m = 0;
  refresh_active();
  for (std::size_t k = 0; k < na_; ++k) {
    const int q = act_[k];
    if (pfn_[q] > 0) { fc += std::hypot(pfn_[q], pft_[q]); ++m; }
  }
  if (m == 0 || fc == 0) return 0.0;
  double fnet = 0;
  for (std::size_t k = 0; k < r_.size(); ++k) fnet += std::hypot(fx_[k], fy_[k]);
  return (fnet / static_cast<double>(r_.size())) / (fc / static_cast<double>(m));
}

double DemSystem::max_overlap_ratio() const { return overlaps_above(INFINITY).worst; }

DemSystem::OverlapCensus DemSystem::overlaps_above(double ratio) const {
  OverlapCensus c;
  refresh_active();
  for (std::size_t k = 0; k < na_; ++k) {
    const int q = act_[k];
    const int i = pi_[q], j = pj_[q];
    const double dx = sx_[j] + pkx_[q] - sx_[i], dy = sy_[j] + pky_[q] - sy_[i];
    const Vec2 l = H_ * Vec2(dx, dy);
    const double d = l.norm();
    const double x = (r_[i] + r_[j] - d) / std::min(r_[i], r_[j]);
    c.closest = std::min(c.closest, d);
    if (x > ratio) ++c.count;
    if (x > c.worst) { c.worst = x; c.i = ext_[i]; c.j = ext_[j]; }
  }
  return c;
}

bool DemSystem::finite() const {
  for (std::size_t k = 0; k < r_.size(); ++k)
    if (!std::isfinite(sx_[k]) || !std::isfinite(sy_[k]) || !std::isfinite(ux_[k]) ||
        !std::isfinite(uy_[k]) || !std::isfinite(w_[k]) || !std::isfinite(fx_[k]) ||
        !std::isfinite(fy_[k]))
      return false;
  return H_.allFinite();
}

Vec2 DemSystem::unwrapped_position(std::size_t id) const {
  const int k = int_[id];
  return H_ * Vec2(sx_[k] + imx_[k], sy_[k] + imy_[k]);
}

Assembly DemSystem::assembly() const {
  const std::size_t n = r_.size();
  Assembly a;
  a.cell.H = H_;
  a.radius.resize(n);
  a.mass.resize(n);
  a.inertia.resize(n);
  a.species.resize(n);
  a.position.resize(n);
  a.image.resize(n);
  a.velocity.resize(n);
  a.angular_velocity.resize(n);
  a.rotation.resize(n);
  double rmin = *std::min_element(r_.begin(), r_.end());
  for (std::size_t k = 0; k < n; ++k) {  // internal k -> assembly id e
    const int e = ext_[k];
    a.radius[e] = r_[k];
    a.mass[e] = m_[k];
    a.inertia[e] = 1.0 / inv_I_[k];
    a.species[e] = r_[k] > rmin * (1 + 1e-9) ? kLarge : kSmall;
    Vec2 s(sx_[k], sy_[k]);
    Image im{imx_[k], imy_[k]};
    geometry::wrap_reduced(s, im);
    a.position[e] = H_ * s;
    a.image[e] = im;
    a.velocity[e] = L_ * a.position[e] + Vec2(ux_[k], uy_[k]);
    a.angular_velocity[e] = w_[k];
    a.rotation[e] = theta_[k];
  }
  return a;
}

std::vector<Contact> DemSystem::contacts() const {
  std::vector<Contact> out;
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  refresh_active();
  for (std::size_t k = 0; k < na_; ++k) {  // touching pairs of the last force pass
    const int q = act_[k];
    const int i = pi_[q], j = pj_[q];
    const double dx = sx_[j] + pkx_[q] - sx_[i], dy = sy_[j] + pky_[q] - sy_[i];
    const double lx = h00 * dx + h01 * dy, ly = h10 * dx + h11 * dy;
    const double rs = r_[i] + r_[j];
    Contact c;
    c.i = ext_[i];
    c.j = ext_[j];
    // shift relative to the wrapped positions written by assembly()
    c.shift = {pkx_[q] + static_cast<int>(std::floor(sx_[j])) - static_cast<int>(std::floor(sx_[i])),
               pky_[q] + static_cast<int>(std::floor(sy_[j])) - static_cast<int>(std::floor(sy_[i]))};
    // key i < j in assembly ids: swapping the ends negates n, t and the shift; fn, ft, ut, overlap
    // (force on j = fn n + ft t) are unchanged
    if (c.i > c.j) { std::swap(c.i, c.j); c.shift = {-c.shift[0], -c.shift[1]}; }
    c.fn = pfn_[q];
    c.ft = pft_[q];
    c.overlap = rs - std::sqrt(lx * lx + ly * ly);
    c.ut = put_[q];
    c.sliding = pslide_[q] != 0;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const Contact& x, const Contact& y) {
    if (x.i != y.i) return x.i < y.i;
    if (x.j != y.j) return x.j < y.j;
    if (x.shift[0] != y.shift[0]) return x.shift[0] < y.shift[0];
    return x.shift[1] < y.shift[1];
  });
  return out;
}

// ---------------------------------------------------------------- exact restart
using namespace bytes;  // put, put_vec, get, get_vec

void DemSystem::serialize(std::vector<char>& o) const {
  put<std::uint32_t>(o, 0x44454d32u);  // "DEM2"
  put(o, p_);
  put(o, H_); put(o, L_); put(o, H0_);
  put(o, step_); put(o, time_); put(o, rebuilds_); put(o, rmax_);
  put(o, s11_); put(o, s12_); put(o, s21_); put(o, s22_);
  put_vec(o, ext_);
  put_vec(o, r_); put_vec(o, m_); put_vec(o, inv_m_); put_vec(o, inv_I_);
  put_vec(o, sx_); put_vec(o, sy_); put_vec(o, ux_); put_vec(o, uy_); put_vec(o, w_); put_vec(o, theta_);
  put_vec(o, imx_); put_vec(o, imy_); put_vec(o, fx_); put_vec(o, fy_); put_vec(o, tq_);
  put_vec(o, pi_); put_vec(o, pj_); put_vec(o, pkx_); put_vec(o, pky_);
  put_vec(o, put_); put_vec(o, pfn_); put_vec(o, pft_); put_vec(o, pslide_);
  put_vec(o, sx0_); put_vec(o, sy0_); put_vec(o, old_start_);
  refresh_active();
  put_vec(o, pkxd_); put_vec(o, pkyd_); put_vec(o, prs_); put_vec(o, act_); put<std::uint64_t>(o, na_);
}

void DemSystem::deserialize(const std::vector<char>& b, std::size_t& off) {
  std::uint32_t magic = 0;
  get(b, off, magic);
  if (magic != 0x44454d32u) throw std::runtime_error("not a DEM state block (or one of an older version)");
  get(b, off, p_);
  get(b, off, H_); get(b, off, L_); get(b, off, H0_);
  get(b, off, step_); get(b, off, time_); get(b, off, rebuilds_); get(b, off, rmax_);
  get(b, off, s11_); get(b, off, s12_); get(b, off, s21_); get(b, off, s22_);
  get_vec(b, off, ext_);
  get_vec(b, off, r_); get_vec(b, off, m_); get_vec(b, off, inv_m_); get_vec(b, off, inv_I_);
  get_vec(b, off, sx_); get_vec(b, off, sy_); get_vec(b, off, ux_); get_vec(b, off, uy_);
  get_vec(b, off, w_); get_vec(b, off, theta_);
  get_vec(b, off, imx_); get_vec(b, off, imy_); get_vec(b, off, fx_); get_vec(b, off, fy_); get_vec(b, off, tq_);
  get_vec(b, off, pi_); get_vec(b, off, pj_); get_vec(b, off, pkx_); get_vec(b, off, pky_);
  get_vec(b, off, put_); get_vec(b, off, pfn_); get_vec(b, off, pft_); get_vec(b, off, pslide_);
  get_vec(b, off, sx0_); get_vec(b, off, sy0_); get_vec(b, off, old_start_);
  get_vec(b, off, pkxd_); get_vec(b, off, pkyd_); get_vec(b, off, prs_); get_vec(b, off, act_);
  std::uint64_t na = 0;
  get(b, off, na);
  na_ = na;
  act_fresh_ = true;
  // Every array the steps index must have its length (one entry per particle or per listed
  // pair), and every stored index must point inside them: a corrupt state is refused here, not
  // read out of bounds in the next step.
  const std::size_t n = r_.size(), np = pi_.size();
  auto sized = [](std::size_t want, auto&... v) { return ((v.size() == want) && ...); };
  if (!sized(n, m_, inv_m_, inv_I_, sx_, sy_, ux_, uy_, w_, theta_, imx_, imy_, fx_, fy_, tq_, sx0_, sy0_) ||
      !sized(np, pj_, pkx_, pky_, put_, pfn_, pft_, pslide_, pkxd_, pkyd_, prs_) || old_start_.size() != n + 1 ||
      na_ > act_.size() || act_.size() > np)
    throw std::runtime_error("checkpoint DEM state inconsistent");
  if (old_start_[0] != 0 || static_cast<std::size_t>(old_start_[n]) != np)
    throw std::runtime_error("checkpoint DEM state inconsistent (pair list rows)");
  for (std::size_t k = 0; k < n; ++k)
    if (old_start_[k + 1] < old_start_[k]) throw std::runtime_error("checkpoint DEM state inconsistent (pair list rows)");
  for (std::size_t k = 0; k < na_; ++k)
    if (act_[k] < 0 || static_cast<std::size_t>(act_[k]) >= np)
      throw std::runtime_error("checkpoint DEM state inconsistent (touching pair out of range)");
  // reduced coordinates stay near [0, 1) (wrapped at every rebuild); a value of 1e23 is a corrupt
  // state whose next wrap casts it to int (found by fuzz_checkpoint)
  if (!H_.allFinite() || !(std::abs(H_.determinant()) > 0) || !L_.allFinite())
    throw std::runtime_error("checkpoint DEM state inconsistent (cell)");
  for (std::size_t k = 0; k < n; ++k)
    if (!(std::abs(sx_[k]) < 1e6) || !(std::abs(sy_[k]) < 1e6) || !std::isfinite(ux_[k]) || !std::isfinite(uy_[k]) ||
        !std::isfinite(w_[k]))
      throw std::runtime_error("checkpoint DEM state inconsistent (particle state)");
  if (ext_.size() != n) throw std::runtime_error("checkpoint DEM state inconsistent (particle order)");
  int_.assign(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    if (ext_[k] < 0 || ext_[k] >= static_cast<int>(n) || int_[ext_[k]] >= 0)
      throw std::runtime_error("checkpoint DEM state inconsistent (particle order)");
    int_[ext_[k]] = static_cast<int>(k);
  }
  for (std::size_t q = 0; q < pi_.size(); ++q)
    if (pi_[q] < 0 || pj_[q] < 0 || pi_[q] >= static_cast<int>(n) || pj_[q] >= static_cast<int>(n))
      throw std::runtime_error("checkpoint DEM state inconsistent (pair index out of range)");
  derive_pair_copies();  // the same values as written (pure functions of the list and radii)
}

}  // namespace gran::dem

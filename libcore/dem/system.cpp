// DemSystem: the engine's state and its step (construction, force pass, velocity Verlet step).
// Its pieces, along HOOMD-blue's lines: neighbour_list.cpp (Verlet list, history carry-over),
// pair_force.cpp (the contact law over every listed pair, scalar or SIMD), integrator.cpp
// (half kicks and drift), observation.cpp (stress, energies, contacts, assembly), restart.cpp
// (exact checkpoint block).
#include "dem/system.hpp"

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
  // stays good over a whole loading path. external_[k] = id in the assembly of internal particle k.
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
    external_.resize(n);
    for (std::size_t k = 0; k < n; ++k) external_[k] = static_cast<int>(k);
    std::stable_sort(external_.begin(), external_.end(), [&](int x, int y) { return key[x] < key[y]; });
    internal_.resize(n);
    for (std::size_t k = 0; k < n; ++k) internal_[external_[k]] = static_cast<int>(k);
  }
  r_.resize(n);
  m_.resize(n);
  inv_m_.resize(n);
  inv_I_.resize(n);
  double m_min = INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    const int e = external_[k];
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
  image_x_.resize(n); image_y_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int e = external_[k];
    const Vec2 s = Hinv * a.position[e];
    sx_[k] = s[0];
    sy_[k] = s[1];
    const Vec2 v = a.velocity.empty() ? Vec2::Zero() : Vec2(a.velocity[e] - L_ * a.position[e]);
    ux_[k] = v[0];
    uy_[k] = v[1];
    w_[k] = a.angular_velocity.empty() ? 0.0 : a.angular_velocity[e];
    theta_[k] = a.rotation.empty() ? 0.0 : a.rotation[e];
    image_x_[k] = a.image.empty() ? 0 : a.image[e][0];
    image_y_[k] = a.image.empty() ? 0 : a.image[e][1];
  }
  fx_.assign(n, 0); fy_.assign(n, 0); torque_.assign(n, 0);
  rebuild();
  // seed the tangential history from the given contacts (key i < j, shift of j seen from i,
  // relative to the wrapped positions of the assembly = our positions after rebuild's wrap)
  if (!history.empty()) {
    for (const Contact& c : history) {
      if (c.i < 0 || c.j < 0 || c.i >= static_cast<int>(n) || c.j >= static_cast<int>(n))
        throw std::invalid_argument("contact particle id out of range");
      int i = internal_[c.i], j = internal_[c.j], kx = c.shift[0], ky = c.shift[1];
      if (i > j) { std::swap(i, j); kx = -kx; ky = -ky; }
      // positions given were wrapped, rebuild() may have re-wrapped by wrapx_/wrapy_
      kx += wrapx_[j] - wrapx_[i];
      ky += wrapy_[j] - wrapy_[i];
      for (int q = old_start_[i]; q < old_start_[i + 1]; ++q)
        if (pair_j_[q] == j && pair_kx_[q] == kx && pair_ky_[q] == ky) { spring_[q] = c.ut; break; }
    }
  }
  // forces at t = 0 without a tangential increment (pure evaluation of the stored state)
  const double dt = p_.dt;
  p_.dt = 0;
  pack_records(arrays());
  compute_forces(0.0);
  p_.dt = dt;
}

// ---------------------------------------------------------------- forces
// particle records of the pair pass (pair_force.hpp), 64-byte aligned in records_
double* DemSystem::records() {
  const std::size_t n = r_.size();
  if (records_.size() < kRecordDoubles * n + 8) records_.assign(kRecordDoubles * n + 8, 0.0);
  double* R = records_.data();
  return R + (64 - reinterpret_cast<std::uintptr_t>(R) % 64) % 64 / sizeof(double);
}

ParticleArrays DemSystem::arrays() {
  ParticleArrays a;
  a.n = r_.size();
  a.ux = ux_.data(); a.uy = uy_.data(); a.w = w_.data(); a.sx = sx_.data(); a.sy = sy_.data();
  a.theta = theta_.data();
  a.fx = fx_.data(); a.fy = fy_.data(); a.torque = torque_.data();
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
  const std::size_t np = pair_i_.size();
  if (pair_touch_.size() < np) pair_touch_.resize(np);
  if (side_fx_.size() < 2 * np) { side_fx_.resize(2 * np); side_fy_.resize(2 * np); }
  if (side_torque_.size() < 2 * np) side_torque_.resize(2 * np);
  // pass 1: every listed pair through the contact law (pair_force.hpp), masked by the touching
  // flag: pairs of the list out of contact get zero force and lose their history. Computing the
  // ~15 % of listed pairs that do not touch costs less than compacting them first.
  PairJob job;
  job.np = np;
  job.pi = pair_i_.data();
  job.pj = pair_j_.data();
  job.kx = shift_x_.data();
  job.ky = shift_y_.data();
  job.records = records();  // written by the last kick_drift or pack_records
  job.H[0] = H_(0, 0); job.H[1] = H_(0, 1); job.H[2] = H_(1, 0); job.H[3] = H_(1, 1);
  job.L[0] = L_(0, 0); job.L[1] = L_(0, 1); job.L[2] = L_(1, 0); job.L[3] = L_(1, 1);
  job.law = p_.law;
  job.dt = p_.dt;
  job.ut = spring_.data();
  job.fn = pair_fn_.data();
  job.ft = pair_ft_.data();
  job.touch = pair_touch_.data();
  job.sliding = pair_sliding_.data();
  job.fx = side_fx_.data();
  job.fy = side_fy_.data();
  job.torque = side_torque_.data();
  run_pair_pass(job, g_pair_kernel);
  // pass 2: per particle, gather its pairs from the particle -> pair lists built at rebuild (CSR
  // of direct offsets into the side-major outputs, increasing q): no scattered read-modify-write.
  // Two running sums per component halve the add-latency chain.
  const int* __restrict PS = particle_start_.data();
  const int* __restrict PE = particle_pairs_.data();
  const double* __restrict GX = side_fx_.data();
  const double* __restrict GY = side_fy_.data();
  const double* __restrict GT = side_torque_.data();
  double* __restrict FX = fx_.data();
  double* __restrict FY = fy_.data();
  double* __restrict TQ = torque_.data();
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
  touching_fresh_ = false;  // the list of touching pairs is made from the touching flags when observed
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

void DemSystem::set_time_step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("time step must be finite and > 0");
  p_.dt = dt;
}

// ---------------------------------------------------------------- FIRE primitives
// Plain sums in internal order (no SIMD, no reassociation): the same bits on every target.
double DemSystem::power() const {
  double P = 0;
  for (std::size_t k = 0; k < r_.size(); ++k) P += fx_[k] * ux_[k] + fy_[k] * uy_[k] + torque_[k] * w_[k];
  return P;
}

void DemSystem::mix_velocities(double alpha) {
  double vv = 0, ff = 0;
  for (std::size_t k = 0; k < r_.size(); ++k) {
    vv += ux_[k] * ux_[k] + uy_[k] * uy_[k];
    ff += fx_[k] * fx_[k] + fy_[k] * fy_[k];
  }
  if (ff == 0) return;  // no force: nothing to steer towards
  const double keep = 1.0 - alpha, steer = alpha * std::sqrt(vv / ff);
  for (std::size_t k = 0; k < r_.size(); ++k) {
    ux_[k] = keep * ux_[k] + steer * fx_[k];
    uy_[k] = keep * uy_[k] + steer * fy_[k];
  }
}

void DemSystem::stop_particles() {
  std::fill(ux_.begin(), ux_.end(), 0.0);
  std::fill(uy_.begin(), uy_.end(), 0.0);
  std::fill(w_.begin(), w_.end(), 0.0);
}

}  // namespace gran::dem

#include "dem/system.hpp"

#include "dem/bytes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "geometry/periodic.hpp"

#if defined(__AVX512F__) && !defined(GRAN_DEM_NO_AVX512)
#include <immintrin.h>
#define GRAN_DEM_AVX512 1
#endif

namespace gran::dem {

namespace {
bool g_generic_pair_pass = false;
#if GRAN_DEM_AVX512
// kSpread[m]: byte l of the word is bit l of the lane mask m (mask -> eight 0/1 flag bytes)
struct SpreadTable {
  std::uint64_t v[256];
  SpreadTable() {
    for (int m = 0; m < 256; ++m) {
      v[m] = 0;
      for (int l = 0; l < 8; ++l) v[m] |= static_cast<std::uint64_t>((m >> l) & 1) << (8 * l);
    }
  }
};
const SpreadTable kSpread;
#endif
}  // namespace

void set_generic_pair_pass(bool generic) { g_generic_pair_pass = generic; }
const char* pair_pass_kernel() {
#if GRAN_DEM_AVX512
  return g_generic_pair_pass ? "generic (omp simd)" : "avx512 (records + transpose)";
#else
  return "generic (omp simd)";
#endif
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

#if GRAN_DEM_AVX512
// The pair pass of compute_forces in AVX-512 intrinsics, eight pairs per iteration (the last group
// masked); adds the stress sums. Same arithmetic as the generic loop (which runs on other CPUs)
// but no gathers: each particle's state is one 64-byte record (sx, sy, ux, uy, w, w, r, r), two
// aligned loads per pair give rec_j - rec_i (with w_j, w_i and the radii r_j, r_i kept), and an
// 8 x 8 transpose turns eight pairs into rows. Gathers of ten particle fields per eight pairs were
// ~half the cost of the generic loop.
// (GCC 12's avx512fintrin.h trips -Wmaybe-uninitialized on its own _mm512_undefined_pd())
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace {
// 8 x 8 transpose of doubles, rows a[0..8) -> columns c[0..8) (unpack, then two 128-bit shuffles)
inline void transpose8(const __m512d* a, __m512d* c) {
  const __m512d t0 = _mm512_unpacklo_pd(a[0], a[1]), t1 = _mm512_unpackhi_pd(a[0], a[1]);
  const __m512d t2 = _mm512_unpacklo_pd(a[2], a[3]), t3 = _mm512_unpackhi_pd(a[2], a[3]);
  const __m512d t4 = _mm512_unpacklo_pd(a[4], a[5]), t5 = _mm512_unpackhi_pd(a[4], a[5]);
  const __m512d t6 = _mm512_unpacklo_pd(a[6], a[7]), t7 = _mm512_unpackhi_pd(a[6], a[7]);
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
  const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
  const __m512d u6 = _mm512_shuffle_f64x2(t5, t7, 0x88), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  c[0] = _mm512_shuffle_f64x2(u0, u4, 0x88); c[4] = _mm512_shuffle_f64x2(u0, u4, 0xDD);
  c[1] = _mm512_shuffle_f64x2(u2, u6, 0x88); c[5] = _mm512_shuffle_f64x2(u2, u6, 0xDD);
  c[2] = _mm512_shuffle_f64x2(u1, u5, 0x88); c[6] = _mm512_shuffle_f64x2(u1, u5, 0xDD);
  c[3] = _mm512_shuffle_f64x2(u3, u7, 0x88); c[7] = _mm512_shuffle_f64x2(u3, u7, 0xDD);
}
}  // namespace

double* DemSystem::records() {
  const std::size_t n = r_.size();
  if (rec_.size() < 8 * n + 8) rec_.assign(8 * n + 8, 0.0);
  double* R = rec_.data();
  return R + (64 - reinterpret_cast<std::uintptr_t>(R) % 64) % 64 / sizeof(double);  // 64-byte aligned
}

void DemSystem::pack_records() {
  const std::size_t n = r_.size();
  double* R = records();
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {  // eight particles' fields as rows, transposed into eight records
    const __m512d w = _mm512_loadu_pd(w_.data() + k), rad = _mm512_loadu_pd(r_.data() + k);
    const __m512d rows[8] = {_mm512_loadu_pd(sx_.data() + k), _mm512_loadu_pd(sy_.data() + k),
                             _mm512_loadu_pd(ux_.data() + k), _mm512_loadu_pd(uy_.data() + k),
                             w, w, rad, rad};
    __m512d recs[8];
    transpose8(rows, recs);
    for (int l = 0; l < 8; ++l) _mm512_store_pd(R + 8 * (k + l), recs[l]);
  }
  for (; k < n; ++k) {
    double* r = R + 8 * k;
    r[0] = sx_[k]; r[1] = sy_[k]; r[2] = ux_[k]; r[3] = uy_[k]; r[4] = w_[k]; r[5] = w_[k];
    r[6] = r_[k]; r[7] = r_[k];
  }
}

// every listed pair; the stress sums l (x) f are added to a11..a22
void DemSystem::pair_pass_avx512(double& a11, double& a12, double& a21, double& a22) {
  const std::size_t np = pi_.size();
  const double* R = records();
  const ContactLaw law = p_.law;
  const __m512d h00 = _mm512_set1_pd(H_(0, 0)), h01 = _mm512_set1_pd(H_(0, 1));
  const __m512d h10 = _mm512_set1_pd(H_(1, 0)), h11 = _mm512_set1_pd(H_(1, 1));
  const __m512d L00 = _mm512_set1_pd(L_(0, 0)), L01 = _mm512_set1_pd(L_(0, 1));
  const __m512d L10 = _mm512_set1_pd(L_(1, 0)), L11 = _mm512_set1_pd(L_(1, 1));
  const __m512d kn = _mm512_set1_pd(law.kn), cn = _mm512_set1_pd(law.cn), mu = _mm512_set1_pd(law.mu);
  const __m512d mkt = _mm512_set1_pd(-law.kt), dt = _mm512_set1_pd(p_.dt);
  const __m512d half = _mm512_set1_pd(0.5), one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  const __m512i sign = _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ull));
  const int* PI = pi_.data();
  const int* PJ = pj_.data();
  double* UT = put_.data();
  double* FN = pfn_.data();
  double* FT = pft_.data();
  double* PFXI = pfx_.data();
  double* PFXJ = pfx_.data() + np;
  double* PFYI = pfy_.data();
  double* PFYJ = pfy_.data() + np;
  double* PTI = pt_.data();
  double* PTJ = pt_.data() + np;
  __m512d A11 = zero, A12 = zero, A21 = zero, A22 = zero;
  for (std::size_t q = 0; q < np; q += 8) {
    const int m = static_cast<int>(std::min<std::size_t>(8, np - q));  // pairs in this group
    const __mmask8 valid = static_cast<__mmask8>((1u << m) - 1);
    __m512d v[8];
    for (int l = 0; l < 8; ++l) {  // lanes 0-3: rec_j - rec_i; 4: w_j; 5: w_i; 6: r_j; 7: r_i
      const int i = l < m ? PI[q + l] : 0, j = l < m ? PJ[q + l] : 0;  // past the end: 0 - 0
      const __m512d ri = _mm512_load_pd(R + 8 * i);
      const __m512d rj = _mm512_load_pd(R + 8 * j);
      v[l] = _mm512_mask_mov_pd(_mm512_mask_sub_pd(rj, 0x0F, rj, ri), 0xA0, ri);
    }
    __m512d row[8];
    transpose8(v, row);
    const __m512d dsx = row[0], dsy = row[1], dux = row[2], duy = row[3];
    const __m512d wj = row[4], wi = row[5], radj = row[6], radi = row[7];
    // branch vector, overlap, normal
    // (lanes past the end: d2 = 1 > rs^2 = 0, never touching, nothing stored)
    const __m512d dx = _mm512_add_pd(dsx, _mm512_maskz_loadu_pd(valid, pkxd_.data() + q));
    const __m512d dy = _mm512_add_pd(dsy, _mm512_maskz_loadu_pd(valid, pkyd_.data() + q));
    const __m512d lx = _mm512_fmadd_pd(h00, dx, _mm512_mul_pd(h01, dy));
    const __m512d ly = _mm512_fmadd_pd(h10, dx, _mm512_mul_pd(h11, dy));
    const __m512d rs = _mm512_maskz_add_pd(valid, radi, radj);
    const __m512d d2 = _mm512_mask_mov_pd(one, valid, _mm512_fmadd_pd(lx, lx, _mm512_mul_pd(ly, ly)));
    const __mmask8 touch = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
    const __m512d d = _mm512_sqrt_pd(d2);
    const __m512d inv = _mm512_div_pd(one, d);
    const __m512d nx = _mm512_mul_pd(lx, inv), ny = _mm512_mul_pd(ly, inv);
    const __m512d delta = _mm512_sub_pd(rs, d);
    // contact points at mid-overlap (a_i + a_j = |l|: vt objective)
    const __m512d ai = _mm512_fnmadd_pd(half, delta, radi);
    const __m512d aj = _mm512_fnmadd_pd(half, delta, radj);
    const __m512d dvx = _mm512_add_pd(dux, _mm512_fmadd_pd(L00, lx, _mm512_mul_pd(L01, ly)));
    const __m512d dvy = _mm512_add_pd(duy, _mm512_fmadd_pd(L10, lx, _mm512_mul_pd(L11, ly)));
    const __m512d vn = _mm512_fmadd_pd(dvx, nx, _mm512_mul_pd(dvy, ny));
    const __m512d vt = _mm512_sub_pd(_mm512_fmsub_pd(dvy, nx, _mm512_mul_pd(dvx, ny)),
                                     _mm512_fmadd_pd(ai, wi, _mm512_mul_pd(aj, wj)));
    // contact law (ContactLaw::update), history dropped out of contact
    const __m512d ut0 = _mm512_maskz_loadu_pd(touch, UT + q);
    const __m512d fn = _mm512_maskz_max_pd(touch, zero, _mm512_fmsub_pd(kn, delta, _mm512_mul_pd(cn, vn)));
    const __m512d u = _mm512_fmadd_pd(vt, dt, ut0);
    const __m512d trial = _mm512_mul_pd(mkt, u);
    const __m512d cap = _mm512_mul_pd(mu, fn);
    const __mmask8 slide = _mm512_mask_cmp_pd_mask(touch, _mm512_abs_pd(trial), cap, _CMP_GT_OQ);
    const __m512d capsigned = _mm512_castsi512_pd(
        _mm512_or_si512(_mm512_and_si512(_mm512_castpd_si512(trial), sign), _mm512_castpd_si512(cap)));
    const __m512d ft = _mm512_maskz_mov_pd(touch, _mm512_mask_mov_pd(trial, slide, capsigned));
    const __m512d ut = _mm512_maskz_mov_pd(touch, _mm512_mask_div_pd(u, slide, ft, mkt));
    _mm512_mask_storeu_pd(UT + q, valid, ut);
    _mm512_mask_storeu_pd(FN + q, valid, fn);
    _mm512_mask_storeu_pd(FT + q, valid, ft);
    if (m == 8) {
      std::memcpy(touch_.data() + q, &kSpread.v[touch], 8);
      std::memcpy(pslide_.data() + q, &kSpread.v[slide], 8);
    } else {
      for (int l = 0; l < m; ++l) {
        touch_[q + l] = (touch >> l) & 1;
        pslide_[q + l] = (slide >> l) & 1;
      }
    }
    const __m512d fx = _mm512_fmsub_pd(fn, nx, _mm512_mul_pd(ft, ny));
    const __m512d fy = _mm512_fmadd_pd(fn, ny, _mm512_mul_pd(ft, nx));
    const __m512d nfx = _mm512_sub_pd(zero, fx), nfy = _mm512_sub_pd(zero, fy);
    _mm512_mask_storeu_pd(PFXI + q, valid, nfx);
    _mm512_mask_storeu_pd(PFXJ + q, valid, fx);
    _mm512_mask_storeu_pd(PFYI + q, valid, nfy);
    _mm512_mask_storeu_pd(PFYJ + q, valid, fy);
    _mm512_mask_storeu_pd(PTI + q, valid, _mm512_fnmadd_pd(ai, ft, zero));  // (a_i n) x (-f) = -a_i ft
    _mm512_mask_storeu_pd(PTJ + q, valid, _mm512_fnmadd_pd(aj, ft, zero));  // (-a_j n) x f = -a_j ft
    A11 = _mm512_fmadd_pd(lx, fx, A11);
    A12 = _mm512_fmadd_pd(lx, fy, A12);
    A21 = _mm512_fmadd_pd(ly, fx, A21);
    A22 = _mm512_fmadd_pd(ly, fy, A22);
  }
  // lane sums in a fixed order (as the caller's loop did before)
  alignas(64) double acc[32];
  _mm512_store_pd(acc, A11);
  _mm512_store_pd(acc + 8, A12);
  _mm512_store_pd(acc + 16, A21);
  _mm512_store_pd(acc + 24, A22);
  for (int l = 0; l < 8; ++l) {
    a11 += acc[l]; a12 += acc[8 + l]; a21 += acc[16 + l]; a22 += acc[24 + l];
  }
}
#pragma GCC diagnostic pop
#endif

// ---------------------------------------------------------------- forces
void DemSystem::compute_forces(double h) {
  const std::size_t n = r_.size();
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  const double L00 = L_(0, 0), L01 = L_(0, 1), L10 = L_(1, 0), L11 = L_(1, 1);
  const ContactLaw law = p_.law;
  const double dt = p_.dt;
  const std::size_t np = pi_.size();
  if (touch_.size() < np) touch_.resize(np);
  if (pfx_.size() < 2 * np) { pfx_.resize(2 * np); pfy_.resize(2 * np); }
  if (pt_.size() < 2 * np) pt_.resize(2 * np);
  const int* __restrict PI = pi_.data();
  const int* __restrict PJ = pj_.data();
  const double* __restrict KX = pkxd_.data();
  const double* __restrict KY = pkyd_.data();
  const double* __restrict RS = prs_.data();
  const double* __restrict RI = pri_.data();  // radii of i and j per pair: loads, not gathers
  const double* __restrict RJ = prj_.data();
  const double* __restrict SX = sx_.data();
  const double* __restrict SY = sy_.data();
  const double* __restrict UX = ux_.data();
  const double* __restrict UY = uy_.data();
  const double* __restrict W = w_.data();
  double* __restrict FX = fx_.data();
  double* __restrict FY = fy_.data();
  double* __restrict TQ = tq_.data();
  double* __restrict UT = put_.data();
  double* __restrict FN = pfn_.data();
  double* __restrict FT = pft_.data();
  std::uint8_t* __restrict SL = pslide_.data();
  // per-pair outputs, side-major: on i at [q], on j at [np + q] (read back by the gather pass)
  double* __restrict PFXI = pfx_.data();
  double* __restrict PFXJ = pfx_.data() + np;
  double* __restrict PFYI = pfy_.data();
  double* __restrict PFYJ = pfy_.data() + np;
  double* __restrict PTI = pt_.data();
  double* __restrict PTJ = pt_.data() + np;
  std::uint8_t* __restrict TOUCH = touch_.data();
  // pass 1, SIMD over every listed pair (gathers only, no branches, no scatter): branch vector
  // and contact law, masked by the touching flag. Pairs of the list out of contact get zero force
  // and lose their history. Computing the ~15 % of listed pairs that do not touch costs less than
  // compacting them first, which would serialise the loop.
  double a11 = 0, a12 = 0, a21 = 0, a22 = 0;  // stress sum l (x) f
  // pass 2 (after pass 1): per particle, gather its pairs from the particle -> pair lists built at
  // rebuild (CSR of direct offsets into the side-major outputs, increasing q): no scattered
  // read-modify-write. Two running sums per component halve the add-latency chain.
  const int* __restrict PS = pstart_.data();
  const int* __restrict PE = ppair_.data();
  // (not __restrict: the same memory is written through PFXI.. and by the AVX-512 pass)
  const double* GX = pfx_.data();
  const double* GY = pfy_.data();
  const double* GT = pt_.data();
  auto gather = [&](std::size_t k) {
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
  };
#if GRAN_DEM_AVX512
  if (!g_generic_pair_pass) {
    // (interleaving passes 1 and 2 in chunks of pairs, to gather pair outputs while in L1, was
    // measured: no gain at 676 or 10,816 disks)
    pack_records();
    pair_pass_avx512(a11, a12, a21, a22);
  } else
#endif
  {
#pragma omp simd reduction(+ : a11, a12, a21, a22)
  for (std::size_t q = 0; q < np; ++q) {
    const int i = PI[q], j = PJ[q];
    const double dx = SX[j] + KX[q] - SX[i], dy = SY[j] + KY[q] - SY[i];
    const double lx = h00 * dx + h01 * dy, ly = h10 * dx + h11 * dy;
    const double rs = RS[q];
    const double d2 = lx * lx + ly * ly;
    const bool touch = d2 < rs * rs;
    const double d = std::sqrt(d2);
    const double inv = 1.0 / d;
    const double nx = lx * inv, ny = ly * inv;
    const double delta = rs - d;
    // contact points at mid-overlap: a_i + a_j = |l| makes vt objective
    const double ai = RI[q] - 0.5 * delta, aj = RJ[q] - 0.5 * delta;
    const double dvx = UX[j] - UX[i] + L00 * lx + L01 * ly;
    const double dvy = UY[j] - UY[i] + L10 * lx + L11 * ly;
    const double vn = dvx * nx + dvy * ny;
    const double vt = -dvx * ny + dvy * nx - (ai * W[i] + aj * W[j]);
    const double ut0 = UT[q];  // unconditional load: keeps the loop free of control flow
    double ut = touch ? ut0 : 0.0;
    const ContactLaw::Result f = law.update(delta, vn, vt, dt, ut);
    const double fn = touch ? f.fn : 0.0, ft = touch ? f.ft : 0.0;
    UT[q] = touch ? ut : 0.0;
    FN[q] = fn;
    FT[q] = ft;
    SL[q] = touch & f.sliding;
    TOUCH[q] = touch;
    const double fxq = fn * nx - ft * ny, fyq = fn * ny + ft * nx;
    PFXI[q] = -fxq;
    PFXJ[q] = fxq;
    PFYI[q] = -fyq;
    PFYJ[q] = fyq;
    PTI[q] = -ai * ft;  // (a_i n) x (-f) = -a_i ft
    PTJ[q] = -aj * ft;  // (-a_j n) x f = -a_j ft
    a11 += lx * fxq; a12 += lx * fyq; a21 += ly * fxq; a22 += ly * fyq;
  }
  }
  for (std::size_t k = 0; k < n; ++k) gather(k);  // pass 2
  s11_ = a11; s12_ = a12; s21_ = a21; s22_ = a22;
  act_fresh_ = false;  // the list of touching pairs is made from TOUCH when observed
  double* __restrict UXw = ux_.data();
  double* __restrict UYw = uy_.data();
  double* __restrict Ww = w_.data();
  const double* __restrict IM = inv_m_.data();
  const double* __restrict II = inv_I_.data();
  const double c = p_.damping;
  if (h > 0) {  // closing half kick of velocity Verlet: du = h (F/m - L u - c u), dw = h (T/I - c w)
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const double ux = UXw[k], uy = UYw[k];
      UXw[k] = ux + h * (FX[k] * IM[k] - L00 * ux - L01 * uy - c * ux);
      UYw[k] = uy + h * (FY[k] * IM[k] - L10 * ux - L11 * uy - c * uy);
      Ww[k] += h * (TQ[k] * II[k] - c * Ww[k]);
    }
  }
}

void DemSystem::step() {
  const double dt = p_.dt, h = 0.5 * dt;
  const double c = p_.damping;
  const double L00 = L_(0, 0), L01 = L_(0, 1), L10 = L_(1, 0), L11 = L_(1, 1);
  // cell update H(t+dt) = (I + L dt) H(t); drift of fluctuations in the new cell
  H_ = (Mat2::Identity() + dt * L_) * H_;
  const Mat2 Hi = H_.inverse();
  const double i00 = Hi(0, 0), i01 = Hi(0, 1), i10 = Hi(1, 0), i11 = Hi(1, 1);
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  // skin budget of the list (see need_rebuild)
  const Mat2 F = H_ * H0_.inverse();
  const Mat2 C = F.transpose() * F;
  const double tr = C.trace(), det = C.determinant();
  const double sigma = std::sqrt(std::max(0.0, 0.5 * (tr - std::sqrt(std::max(0.0, tr * tr - 4 * det)))));
  const double budget = sigma * p_.skin - std::max(0.0, 1.0 - sigma) * 2.0 * rmax_;
  const std::size_t n = r_.size();
  double* __restrict UX = ux_.data();
  double* __restrict UY = uy_.data();
  double* __restrict W = w_.data();
  double* __restrict SX = sx_.data();
  double* __restrict SY = sy_.data();
  double* __restrict TH = theta_.data();
  const double* __restrict FX = fx_.data();
  const double* __restrict FY = fy_.data();
  const double* __restrict TQ = tq_.data();
  const double* __restrict IM = inv_m_.data();
  const double* __restrict II = inv_I_.data();
  const double* __restrict SX0 = sx0_.data();
  const double* __restrict SY0 = sy0_.data();
  // one pass: half kick (as kick()), drift, largest displacement since the last rebuild
  double dmax2 = 0;
#pragma omp simd reduction(max : dmax2)
  for (std::size_t k = 0; k < n; ++k) {
    const double ux = UX[k], uy = UY[k];
    const double vx = ux + h * (FX[k] * IM[k] - L00 * ux - L01 * uy - c * ux);
    const double vy = uy + h * (FY[k] * IM[k] - L10 * ux - L11 * uy - c * uy);
    const double w = W[k] + h * (TQ[k] * II[k] - c * W[k]);
    UX[k] = vx;
    UY[k] = vy;
    W[k] = w;
    const double sx = SX[k] + dt * (i00 * vx + i01 * vy);
    const double sy = SY[k] + dt * (i10 * vx + i11 * vy);
    SX[k] = sx;
    SY[k] = sy;
    TH[k] += dt * w;
    const double dx = sx - SX0[k], dy = sy - SY0[k];
    const double ex = h00 * dx + h01 * dy, ey = h10 * dx + h11 * dy;
    dmax2 = std::max(dmax2, ex * ex + ey * ey);
  }
  ++step_;
  time_ += dt;
  if (budget <= 0 || dmax2 >= 0.25 * budget * budget) rebuild();
  compute_forces(h);  // forces at t + dt, then the closing half kick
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

// The neighbour list of DemSystem (HOOMD-blue's "neighbour list" piece): Verlet pair list from a
// cell list in reduced coordinates with a skin, rebuilt when the skin budget is spent (exact at
// any skin); the tangential-spring history carried over by (i, j, image shift); the hot-loop
// copies of the list and the particle -> pairs index of the gather pass.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dem/system.hpp"
#include "geometry/periodic.hpp"

namespace gran::dem {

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
    image_x_[k] += wx;
    image_y_[k] += wy;
  }
  // candidate pairs
  cand_i_.clear(); cand_j_.clear(); cand_kx_.clear(); cand_ky_.clear();
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  const double sk = p_.skin;
  auto consider = [&](int i, int j, int kx, int ky) {
    const double dx = sx_[j] + kx - sx_[i], dy = sy_[j] + ky - sy_[i];
    const double lx = h00 * dx + h01 * dy, ly = h10 * dx + h11 * dy;
    const double rc = r_[i] + r_[j] + sk;
    if (lx * lx + ly * ly < rc * rc) {
      if (i < j) { cand_i_.push_back(i); cand_j_.push_back(j); cand_kx_.push_back(kx); cand_ky_.push_back(ky); }
      else { cand_i_.push_back(j); cand_j_.push_back(i); cand_kx_.push_back(-kx); cand_ky_.push_back(-ky); }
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
  const std::size_t np = cand_i_.size();
  std::vector<int> cnt(n + 1, 0);
  for (std::size_t q = 0; q < np; ++q) ++cnt[cand_i_[q] + 1];
  for (std::size_t k = 0; k < n; ++k) cnt[k + 1] += cnt[k];
  std::vector<int> order(np);
  {
    std::vector<int> pos(cnt.begin(), cnt.end() - 1);
    for (std::size_t q = 0; q < np; ++q) order[pos[cand_i_[q]]++] = static_cast<int>(q);
  }
  auto less = [&](int a, int b) {
    if (cand_j_[a] != cand_j_[b]) return cand_j_[a] < cand_j_[b];
    if (cand_kx_[a] != cand_kx_[b]) return cand_kx_[a] < cand_kx_[b];
    return cand_ky_[a] < cand_ky_[b];
  };
  for (std::size_t k = 0; k < n; ++k)
    std::sort(order.begin() + cnt[k], order.begin() + cnt[k + 1], less);
  // new list with history carried over from the old one (old shifts re-keyed by the wraps)
  std::vector<int> ni(np), nj(np), nkx(np), nky(np);
  cand_spring_.assign(np, 0.0);
  for (std::size_t q = 0; q < np; ++q) {
    const int o = order[q];
    ni[q] = cand_i_[o]; nj[q] = cand_j_[o]; nkx[q] = cand_kx_[o]; nky[q] = cand_ky_[o];
  }
  if (!pair_i_.empty()) {
    for (std::size_t q = 0; q < np; ++q) {
      const int i = ni[q];
      for (int o = old_start_[i]; o < old_start_[i + 1]; ++o) {
        const int j = pair_j_[o];
        if (j != nj[q]) continue;
        if (pair_kx_[o] + wrapx_[j] - wrapx_[i] == nkx[q] && pair_ky_[o] + wrapy_[j] - wrapy_[i] == nky[q]) {
          cand_spring_[q] = spring_[o];
          break;
        }
      }
    }
  }
  pair_i_.swap(ni); pair_j_.swap(nj); pair_kx_.swap(nkx); pair_ky_.swap(nky);
  spring_.swap(cand_spring_);
  pair_fn_.assign(np, 0.0);
  pair_ft_.assign(np, 0.0);
  pair_sliding_.assign(np, 0);
  derive_pair_copies();
  n_touching_ = 0;  // no force pass on this list yet
  touching_fresh_ = true;
  old_start_.assign(cnt.begin(), cnt.end());
  sx0_ = sx_;
  sy0_ = sy_;
  H0_ = H_;
}

// hot-loop copies of the pair list (shift as doubles, radii per pair) and the particle -> pair
// lists: functions of pair_i_, pair_j_, pair_kx_, pair_ky_ and r_ only (rebuild, and again after a restart)
void DemSystem::derive_pair_copies() {
  const std::size_t np = pair_i_.size();
  shift_x_.resize(np); shift_y_.resize(np); radius_sum_.resize(np);
  for (std::size_t q = 0; q < np; ++q) {
    shift_x_[q] = pair_kx_[q];
    shift_y_[q] = pair_ky_[q];
    radius_sum_[q] = r_[pair_i_[q]] + r_[pair_j_[q]];
  }
  build_particle_pairs();
}

// particle -> pair lists (CSR) for the gather pass of compute_forces: particle k's entries
// particle_pairs_[particle_start_[k] .. particle_start_[k+1]) are q (k = i of pair q) or np + q (k = j), in increasing q:
// direct offsets into the side-major per-pair outputs (i side at q, j side at np + q).
// Derived from pair_i_/pair_j_ only.
void DemSystem::build_particle_pairs() {
  const std::size_t n = r_.size(), np = pair_i_.size();
  particle_start_.assign(n + 1, 0);
  for (std::size_t q = 0; q < np; ++q) { ++particle_start_[pair_i_[q] + 1]; ++particle_start_[pair_j_[q] + 1]; }
  for (std::size_t k = 0; k < n; ++k) particle_start_[k + 1] += particle_start_[k];
  particle_fill_.assign(particle_start_.begin(), particle_start_.end() - 1);
  particle_pairs_.resize(2 * np);
  for (std::size_t q = 0; q < np; ++q) {
    particle_pairs_[particle_fill_[pair_i_[q]]++] = static_cast<int>(q);
    particle_pairs_[particle_fill_[pair_j_[q]]++] = static_cast<int>(np + q);
  }
}

// touching pairs touching_[0..n_touching_) of the last force pass, from its flags (made only when observed:
// contacts, energies, guards and checkpoints are rare next to force passes)
void DemSystem::refresh_active() const {
  if (touching_fresh_) return;
  const std::size_t np = pair_i_.size();
  touching_.resize(np);
  std::size_t na = 0;
  for (std::size_t q = 0; q < np; ++q) {
    touching_[na] = static_cast<int>(q);
    na += pair_touch_[q];
  }
  n_touching_ = na;
  touching_fresh_ = true;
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

}  // namespace gran::dem

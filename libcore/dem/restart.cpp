// Exact restart of DemSystem: every number that influences the future, in native byte order
// (the checkpoint's DEM block), and the checks that refuse a corrupt block before a step reads it.
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "dem/bytes.hpp"
#include "dem/system.hpp"

namespace gran::dem {

// ---------------------------------------------------------------- exact restart
using namespace bytes;  // put, put_vec, get, get_vec

void DemSystem::serialize(std::vector<char>& o) const {
  put<std::uint32_t>(o, 0x44454d32u);  // "DEM2"
  put(o, p_);
  put(o, H_); put(o, L_); put(o, H0_);
  put(o, step_); put(o, time_); put(o, rebuilds_); put(o, rmax_);
  put(o, s11_); put(o, s12_); put(o, s21_); put(o, s22_);
  put_vec(o, external_);
  put_vec(o, r_); put_vec(o, m_); put_vec(o, inv_m_); put_vec(o, inv_I_);
  put_vec(o, sx_); put_vec(o, sy_); put_vec(o, ux_); put_vec(o, uy_); put_vec(o, w_); put_vec(o, theta_);
  put_vec(o, image_x_); put_vec(o, image_y_); put_vec(o, fx_); put_vec(o, fy_); put_vec(o, torque_);
  put_vec(o, pair_i_); put_vec(o, pair_j_); put_vec(o, pair_kx_); put_vec(o, pair_ky_);
  put_vec(o, spring_); put_vec(o, pair_fn_); put_vec(o, pair_ft_); put_vec(o, pair_sliding_);
  put_vec(o, sx0_); put_vec(o, sy0_); put_vec(o, old_start_);
  refresh_active();
  put_vec(o, shift_x_); put_vec(o, shift_y_); put_vec(o, radius_sum_); put_vec(o, touching_); put<std::uint64_t>(o, n_touching_);
}

void DemSystem::deserialize(const std::vector<char>& b, std::size_t& off) {
  std::uint32_t magic = 0;
  get(b, off, magic);
  if (magic != 0x44454d32u) throw std::runtime_error("not a DEM state block (or one of an older version)");
  get(b, off, p_);
  get(b, off, H_); get(b, off, L_); get(b, off, H0_);
  get(b, off, step_); get(b, off, time_); get(b, off, rebuilds_); get(b, off, rmax_);
  get(b, off, s11_); get(b, off, s12_); get(b, off, s21_); get(b, off, s22_);
  get_vec(b, off, external_);
  get_vec(b, off, r_); get_vec(b, off, m_); get_vec(b, off, inv_m_); get_vec(b, off, inv_I_);
  get_vec(b, off, sx_); get_vec(b, off, sy_); get_vec(b, off, ux_); get_vec(b, off, uy_);
  get_vec(b, off, w_); get_vec(b, off, theta_);
  get_vec(b, off, image_x_); get_vec(b, off, image_y_); get_vec(b, off, fx_); get_vec(b, off, fy_); get_vec(b, off, torque_);
  get_vec(b, off, pair_i_); get_vec(b, off, pair_j_); get_vec(b, off, pair_kx_); get_vec(b, off, pair_ky_);
  get_vec(b, off, spring_); get_vec(b, off, pair_fn_); get_vec(b, off, pair_ft_); get_vec(b, off, pair_sliding_);
  get_vec(b, off, sx0_); get_vec(b, off, sy0_); get_vec(b, off, old_start_);
  get_vec(b, off, shift_x_); get_vec(b, off, shift_y_); get_vec(b, off, radius_sum_); get_vec(b, off, touching_);
  std::uint64_t na = 0;
  get(b, off, na);
  n_touching_ = na;
  touching_fresh_ = true;
  // Every array the steps index must have its length (one entry per particle or per listed
  // pair), and every stored index must point inside them: a corrupt state is refused here, not
  // read out of bounds in the next step.
  const std::size_t n = r_.size(), np = pair_i_.size();
  auto sized = [](std::size_t want, auto&... v) { return ((v.size() == want) && ...); };
  if (!sized(n, m_, inv_m_, inv_I_, sx_, sy_, ux_, uy_, w_, theta_, image_x_, image_y_, fx_, fy_, torque_, sx0_, sy0_) ||
      !sized(np, pair_j_, pair_kx_, pair_ky_, spring_, pair_fn_, pair_ft_, pair_sliding_, shift_x_, shift_y_, radius_sum_) || old_start_.size() != n + 1 ||
      n_touching_ > touching_.size() || touching_.size() > np)
    throw std::runtime_error("checkpoint DEM state inconsistent");
  if (old_start_[0] != 0 || static_cast<std::size_t>(old_start_[n]) != np)
    throw std::runtime_error("checkpoint DEM state inconsistent (pair list rows)");
  for (std::size_t k = 0; k < n; ++k)
    if (old_start_[k + 1] < old_start_[k]) throw std::runtime_error("checkpoint DEM state inconsistent (pair list rows)");
  for (std::size_t k = 0; k < n_touching_; ++k)
    if (touching_[k] < 0 || static_cast<std::size_t>(touching_[k]) >= np)
      throw std::runtime_error("checkpoint DEM state inconsistent (touching pair out of range)");
  // reduced coordinates stay near [0, 1) (wrapped at every rebuild); a value of 1e23 is a corrupt
  // state whose next wrap casts it to int (found by fuzz_checkpoint)
  if (!H_.allFinite() || !(std::abs(H_.determinant()) > 0) || !L_.allFinite())
    throw std::runtime_error("checkpoint DEM state inconsistent (cell)");
  for (std::size_t k = 0; k < n; ++k)
    if (!(std::abs(sx_[k]) < 1e6) || !(std::abs(sy_[k]) < 1e6) || !std::isfinite(ux_[k]) || !std::isfinite(uy_[k]) ||
        !std::isfinite(w_[k]))
      throw std::runtime_error("checkpoint DEM state inconsistent (particle state)");
  if (external_.size() != n) throw std::runtime_error("checkpoint DEM state inconsistent (particle order)");
  internal_.assign(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    if (external_[k] < 0 || external_[k] >= static_cast<int>(n) || internal_[external_[k]] >= 0)
      throw std::runtime_error("checkpoint DEM state inconsistent (particle order)");
    internal_[external_[k]] = static_cast<int>(k);
  }
  for (std::size_t q = 0; q < pair_i_.size(); ++q)
    if (pair_i_[q] < 0 || pair_j_[q] < 0 || pair_i_[q] >= static_cast<int>(n) || pair_j_[q] >= static_cast<int>(n))
      throw std::runtime_error("checkpoint DEM state inconsistent (pair index out of range)");
  derive_pair_copies();  // the same values as written (pure functions of the list and radii)
}

}  // namespace gran::dem

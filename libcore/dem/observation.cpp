// Observation of DemSystem: stress, energies, contact census, the state as model types (cheap
// next to the steps: made only when asked for).
#include <algorithm>
#include <cmath>

#include "dem/system.hpp"
#include "geometry/periodic.hpp"

namespace gran::dem {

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
  for (std::size_t k = 0; k < n_touching_; ++k) {
    const int q = touching_[k];
    const double delta = pair_fn_[q] / p_.law.kn;  // exact without dashpot
    e += 0.5 * p_.law.kn * delta * delta + 0.5 * p_.law.kt * spring_[q] * spring_[q];
  }
  return e;
}

std::size_t DemSystem::contact_count() const {
  std::size_t m = 0;
  const double h00 = H_(0, 0), h01 = H_(0, 1), h10 = H_(1, 0), h11 = H_(1, 1);
  for (std::size_t q = 0; q < pair_i_.size(); ++q) {
    const int i = pair_i_[q], j = pair_j_[q];
    const double dx = sx_[j] + pair_kx_[q] - sx_[i], dy = sy_[j] + pair_ky_[q] - sy_[i];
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
  for (std::size_t k = 0; k < n_touching_; ++k) {
    const int q = touching_[k];
    if (pair_fn_[q] > 0) { fc += std::hypot(pair_fn_[q], pair_ft_[q]); ++m; }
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
  for (std::size_t k = 0; k < n_touching_; ++k) {
    const int q = touching_[k];
    const int i = pair_i_[q], j = pair_j_[q];
    const double dx = sx_[j] + pair_kx_[q] - sx_[i], dy = sy_[j] + pair_ky_[q] - sy_[i];
    const Vec2 l = H_ * Vec2(dx, dy);
    const double d = l.norm();
    const double x = (r_[i] + r_[j] - d) / std::min(r_[i], r_[j]);
    c.closest = std::min(c.closest, d);
    if (x > ratio) ++c.count;
    if (x > c.worst) { c.worst = x; c.i = external_[i]; c.j = external_[j]; }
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
  const int k = internal_[id];
  return H_ * Vec2(sx_[k] + image_x_[k], sy_[k] + image_y_[k]);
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
    const int e = external_[k];
    a.radius[e] = r_[k];
    a.mass[e] = m_[k];
    a.inertia[e] = 1.0 / inv_I_[k];
    a.species[e] = r_[k] > rmin * (1 + 1e-9) ? kLarge : kSmall;
    Vec2 s(sx_[k], sy_[k]);
    Image im{image_x_[k], image_y_[k]};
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
  for (std::size_t k = 0; k < n_touching_; ++k) {  // touching pairs of the last force pass
    const int q = touching_[k];
    const int i = pair_i_[q], j = pair_j_[q];
    const double dx = sx_[j] + pair_kx_[q] - sx_[i], dy = sy_[j] + pair_ky_[q] - sy_[i];
    const double lx = h00 * dx + h01 * dy, ly = h10 * dx + h11 * dy;
    const double rs = r_[i] + r_[j];
    Contact c;
    c.i = external_[i];
    c.j = external_[j];
    // shift relative to the wrapped positions written by assembly()
    c.shift = {pair_kx_[q] + static_cast<int>(std::floor(sx_[j])) - static_cast<int>(std::floor(sx_[i])),
               pair_ky_[q] + static_cast<int>(std::floor(sy_[j])) - static_cast<int>(std::floor(sy_[i]))};
    // key i < j in assembly ids: swapping the ends negates n, t and the shift; fn, ft, ut, overlap
    // (force on j = fn n + ft t) are unchanged
    if (c.i > c.j) { std::swap(c.i, c.j); c.shift = {-c.shift[0], -c.shift[1]}; }
    c.fn = pair_fn_[q];
    c.ft = pair_ft_[q];
    c.overlap = rs - std::sqrt(lx * lx + ly * ly);
    c.ut = spring_[q];
    c.sliding = pair_sliding_[q] != 0;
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

}  // namespace gran::dem

#include "dem/fire.hpp"

#include <algorithm>
#include <stdexcept>

namespace gran::dem {

FireMinimiser::FireMinimiser(DemSystem& s, const FireParams& p) : s_(s), p_(p), dt_(s.dt()), alpha_(p.alpha_start) {
  if (s.params().law.mu != 0 || s.params().law.cn != 0)
    throw std::invalid_argument("FIRE needs conservative contacts (mu = 0, no normal dashpot)");
  if (p_.dt_max <= 0) p_.dt_max = 10 * dt_;
  if (!(p_.dt_max >= dt_) || p_.n_min < 0 || !(p_.f_inc >= 1) || !(p_.f_dec > 0 && p_.f_dec < 1) ||
      !(p_.alpha_start > 0 && p_.alpha_start < 1) || !(p_.f_alpha > 0 && p_.f_alpha <= 1))
    throw std::invalid_argument("FIRE parameters out of range");
  s_.set_damping(0);
  s_.set_time_step(dt_);
}

void FireMinimiser::step() {
  s_.step();
  if (s_.power() > 0) {
    s_.mix_velocities(alpha_);
    if (++downhill_ > p_.n_min) {
      dt_ = std::min(dt_ * p_.f_inc, p_.dt_max);
      alpha_ *= p_.f_alpha;
    }
  } else {
    s_.stop_particles();
    dt_ *= p_.f_dec;
    alpha_ = p_.alpha_start;
    downhill_ = 0;
  }
  s_.set_time_step(dt_);
}

}  // namespace gran::dem

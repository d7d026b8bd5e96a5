// The stress controls and the stiffness scaling shared by the protocols (compaction.cpp,
// biaxial.cpp), on the MEAN CONTACT stress p = (s11 + s22) / 2 (no kinetic part).
#pragma once
#include <algorithm>

#include "dem/system.hpp"

namespace gran::dem {

// Contact law of a stiffness level kappa = kn / p0 (study.md section 2; 2D: kn [force/length /
// length] = kappa p0), kt = kt_ratio kn, friction mu.
inline ContactLaw stiffness_scaled_law(double kappa, double p0, double kt_ratio, double mu) {
  ContactLaw law;
  law.kn = kappa * p0;
  law.kt = kt_ratio * law.kn;
  law.mu = mu;
  return law;
}

// Proportional isotropic barostat: L = l I with l = clamp(rate (p/p0 - 1), -rate, +rate), i.e.
// constant-rate shrinking while p << p0 (a gas) that fades out as p -> p0. Used by the compaction
// of gen-assembly and by the pre-settling of biaxial loading.
struct IsotropicBarostat {
  double p0 = 1.0;
  double rate = 1e-3;  // max |l|, 1/time
  void apply(DemSystem& s) const {
    const double err = s.mean_stress() / p0 - 1.0;
    const double l = std::clamp(rate * err, -rate, rate);
    s.set_velocity_gradient(l * Mat2::Identity());
  }
};

}  // namespace gran::dem

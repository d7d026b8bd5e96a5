// Contact law for 2D disks (study.md section 2): linear normal spring, repulsion only, optional
// normal dashpot; incremental linear tangential spring with Coulomb cap (Cundall & Strack 1979).
//
// A tiny value type, evaluated per contact and tested on its own; the formulas are in
// contact_law-inl.h. Sign conventions (model.hpp):
// n from i to j, t = (-n2, n1); forces are those exerted BY i ON j: f = fn n + ft t, fn > 0
// repulsive. Inputs per update:
//   delta  overlap r_i + r_j - |l| (> 0 in contact), length
//   vn     normal relative velocity dv.n (> 0 separating), length/time
//   vt     tangential relative velocity of j's contact point w.r.t. i's, along t, length/time
//   dt     time step
// State per contact: ut, the tangential spring elongation along the CURRENT tangent t. In 2D the
// tangent plane is one-dimensional, so keeping ut as a scalar in the moving contact frame is the
// objective "rotate the spring with the contact" update (the old spring vector ut t_old is carried
// into ut t_new); vt itself must be objective (relative velocity minus the spin of the contact
// frame, see dem/system.cpp), which makes a superimposed rigid motion leave fn and ft unchanged.
#pragma once

namespace gran::dem {

struct ContactLaw {
  double kn = 1e4;   // normal stiffness, force/length per length (2D: force/length / length)
  double kt = 1e4;   // tangential stiffness
  double mu = 0.5;   // Coulomb friction coefficient
  double cn = 0.0;   // normal dashpot coefficient, force/length / velocity (0 = none)

  struct Result {
    double fn, ft;
    bool sliding;
  };

  // One incremental update; ut is updated in place. Out of contact (delta <= 0) the caller drops
  // the history (ut = 0) and no force acts. The law itself is written once, as a template over the
  // lane type (contact_law-inl.h); this is its double instance, the one the SIMD pass matches
  // bit for bit.
  Result update(double delta, double vn, double vt, double dt, double& ut) const;
};

}  // namespace gran::dem

// FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gaehler, Moseler & Gumbsch,
// PRL 97, 170201 (2006)): energy minimisation by molecular dynamics whose velocity is steered
// towards the force and stopped whenever it runs uphill.
//
// Each iteration is one velocity-Verlet step of the engine at the current time step, then, with
// P = F . u (translation and rotation):
//   P > 0:  u <- (1 - alpha) u + alpha |u| F / |F|; after more than n_min such steps in a row
//           dt <- min(f_inc dt, dt_max) and alpha <- f_alpha alpha;
//   P <= 0: u <- 0, w <- 0, dt <- f_dec dt, alpha <- alpha_start.
// The paper's constants (n_min 5, f_inc 1.1, f_dec 0.5, alpha_start 0.1, f_alpha 0.99) are the
// defaults. It minimises the elastic energy only when the contact forces derive from it: no
// friction (mu = 0) and no dashpot; the engine's viscous damping is switched off while it runs.
// The cell is not a degree of freedom here: the driver sets L before each step (a barostat).
#pragma once
#include "dem/system.hpp"

namespace gran::dem {

struct FireParams {
  int n_min = 5;
  double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
  double dt_max = 0;  // largest time step; 0 = 10 x the engine's step at the start (the paper's choice)
};

class FireMinimiser {
 public:
  // Takes the engine's current time step as the starting step; throws std::invalid_argument if
  // the contact law is not conservative (mu > 0 or a normal dashpot).
  FireMinimiser(DemSystem& s, const FireParams& p = {});
  void step();                     // one FIRE iteration (one engine step)
  double dt() const { return dt_; }
  double alpha() const { return alpha_; }

 private:
  DemSystem& s_;
  FireParams p_;
  double dt_, alpha_;
  int downhill_ = 0;  // consecutive steps with P > 0
};

}  // namespace gran::dem

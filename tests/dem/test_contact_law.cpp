#include <catch2/catch.hpp>

#include "dem/contact_law.hpp"

using gran::dem::ContactLaw;

TEST_CASE("normal spring: fn = kn delta, repulsion only, dashpot") {
  ContactLaw law{1e3, 1e3, 0.5, 0.0};
  double ut = 0;
  auto f = law.update(0.01, 0.0, 0.0, 1e-3, ut);
  CHECK(f.fn == Approx(10.0));
  CHECK(f.ft == 0.0);
  CHECK_FALSE(f.sliding);
  law.cn = 100;
  ut = 0;
  f = law.update(0.01, -0.05, 0.0, 1e-3, ut);  // approaching: dashpot adds 100 * 0.05
  CHECK(f.fn == Approx(15.0));
  f = law.update(0.01, +0.2, 0.0, 1e-3, ut);   // separating fast: 10 - 20 < 0 -> no tension
  CHECK(f.fn == 0.0);
}

TEST_CASE("tangential spring is incremental and capped by Coulomb") {
  ContactLaw law{1e3, 500, 0.5, 0.0};
  double ut = 0;
  const double delta = 0.02;  // fn = 20, cap = 10
  // vt = 1, dt = 1e-3: each step adds 1e-3 to ut -> ft = -0.5 per step
  for (int k = 1; k <= 10; ++k) {
    auto f = law.update(delta, 0, 1.0, 1e-3, ut);
    CHECK(ut == Approx(k * 1e-3));
    CHECK(f.ft == Approx(-500 * k * 1e-3));
    CHECK_FALSE(f.sliding);
  }
  // keep pushing: reaches the cap 10 after 20 steps, then slides at ft = -mu fn
  ContactLaw::Result f{};
  for (int k = 11; k <= 30; ++k) f = law.update(delta, 0, 1.0, 1e-3, ut);
  CHECK(f.sliding);
  CHECK(f.ft == Approx(-10.0));
  CHECK(ut == Approx(10.0 / 500));  // spring reset to the cap, not the accumulated 0.03
  // reverse: elastic unloading immediately (no hysteresis gap)
  f = law.update(delta, 0, -1.0, 1e-3, ut);
  CHECK_FALSE(f.sliding);
  CHECK(f.ft == Approx(-10.0 + 0.5));
  // cap follows the normal force: halve the overlap -> cap 5
  f = law.update(0.01, 0, 0.0, 1e-3, ut);
  CHECK(f.sliding);
  CHECK(f.ft == Approx(-5.0));
}

// 1-D m-spacing entropy (Vasicek 1976, J. R. Stat. Soc. B 38; Learned-Miller & Fisher 2003,
// RADICAL, JMLR 4, eq. 8) with the exact bias constant of every term.
//   h = 1/N sum_{i=1}^{N} [ ln(x_(u_i) - x_(l_i)) - psi(u_i - l_i) ] + psi(N+1),
//   l_i = max(i-m, 1), u_i = min(i+m, N)   (Vasicek's centred 2m-window, clamped at the ends).
// The constant: for U(0,1) a k-spacing x_(i+k) - x_(i) ~ Beta(k, N+1-k), so
// E ln = psi(k) - psi(N+1); subtracting it per term makes the estimate exactly unbiased for any
// uniform (also at the clamped ends), and to first order the spacing is Beta/f(x) elsewhere.
// (Vasicek's ln(N/(2m) spacing) and Learned-Miller's ln((N+1)/m spacing) leave O(1/m) and
// end-effect biases: scipy's 'vasicek' is -0.029 on U(0,1) at N = 1000.)
// Periodic axis (circle of length L): all windows have k = 2m, wrapped; on the circle a
// k-spacing ~ Beta(k, N-k):  h = 1/N sum_i ln((x_(i+m) - x_(i-m)) mod L) - psi(2m) + psi(N).
// Default m = max(2, round(N^{1/3}/2)).  Rate: with the exact constant the remaining error is
// (i) a bias from the density varying across a window, which is dominated by the tails (where a
// 2m-window spans a wide range) and grows like m/N (measured: sqrt(N) windows give bias
// ~ 1.0-1.3 m/N on normal/bimodal, ~8 m/N on Cauchy), and (ii) a variance excess over the
// efficient Var(ln f(X))/N that falls like 1/(mN) (measured on the uniform, where (i) is 0);
// MSE ~ b^2 (m/N)^2 + c/(mN) is smallest at m = (c N / 2b^2)^{1/3}, i.e. m ~ N^{1/3}
// (the consistency conditions m -> inf, m/N -> 0 of Vasicek 1976 hold).  Constant: c ~ 0.15,
// b ~ 1 gives ~0.4; a sweep of the constant (0.25 ... 1) with our own seeded samplers (normal,
// uniform, exponential, bimodal, Cauchy; N = 500 ... 50000, 100-400 replicates, ESTIMATORS.md
// "m-spacing window") is flat within 3 % on the light-tailed cases, favours larger m only on
// the uniform and smaller on Cauchy; 1/2 is kept.  m = sqrt(N) (Grzegorzewski & Wieczorkowski
// 1999, scipy's default; Learned-Miller & Fisher 2003) doubles the RMSE on normal/bimodal at
// N = 1e4 and is 4-5x worse on Cauchy.
// Refuses NaN, N < 4, ties (found on the sorted values, one sort), integer data.
#pragma once
#include "entropy/common.hpp"

namespace gran::entropy {

struct SpacingResult {
  double value = 0;
  std::size_t n = 0;
  int m = 0;
};

// x: N x 1.  axis: open/bounded (no effect: spacings need no boundary rule) or periodic.
SpacingResult m_spacing_entropy(const Samples& x, const Axis& axis = {}, int m = 0);

}  // namespace gran::entropy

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
// Default m = max(2, round(N^{1/3} / 2)): chosen by simulation (normal, exponential, uniform,
// Cauchy; N = 500..10000) for the lowest RMSE; sqrt(N) (scipy's default) is biased on Cauchy.
// Refuses NaN, N < 4, ties, integer data.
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

// One periodic axis (a circle of length L starting at lo): wrapping a coordinate and the minimum
// image of a separation. The 1-D operations of the phase-space boxes (entropy) and of grids;
// the 2-D minimum image of a deformed DEM cell, in reduced coordinates with image counts, is
// geometry/periodic.hpp's.
#pragma once
#include <cmath>

namespace gran::numeric {

// x - lo reduced into [0, L) (the inner fmod keeps large |x| exact, the outer folds the negative
// remainders; a remainder of -tiny gives exactly 0, never L)
inline double wrap_offset(double x, double lo, double L) { return std::fmod(std::fmod(x - lo, L) + L, L); }
// x wrapped into [lo, lo + L)
inline double wrap(double x, double lo, double L) { return lo + wrap_offset(x, lo, L); }
// separation d reduced to its nearest image, |result| <= L/2
inline double minimum_image(double d, double L) { return d - L * std::round(d / L); }

}  // namespace gran::numeric

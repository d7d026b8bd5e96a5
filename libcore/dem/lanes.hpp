// The scalar lane type of the DEM kernels: the few operations that the templated contact law and
// pair evaluation (contact_law-inl.h, pair_force-inl.h) call, for V = double and M = bool, with
// the names and the exact IEEE semantics of Highway's vector ops (IfThenElse, IfThenElseZero,
// Abs, CopySign, Sqrt, Neg, And). For a Highway vector type the same unqualified calls find
// Highway's ops by argument-dependent lookup, so one template body serves every lane type.
// Every op here is exact or correctly rounded (IEEE 754), as are Highway's on each x86 target:
// with FMA contraction off (-ffp-contract=off), the scalar pass and every SIMD target give the
// same bits.
#pragma once
#include <cmath>

namespace gran::dem {

inline double IfThenElse(bool m, double yes, double no) { return m ? yes : no; }
inline double IfThenElseZero(bool m, double yes) { return m ? yes : 0.0; }
inline double Abs(double x) { return std::fabs(x); }
inline double CopySign(double magnitude, double sign) { return std::copysign(magnitude, sign); }
inline double Sqrt(double x) { return std::sqrt(x); }
inline double Neg(double x) { return -x; }
inline bool And(bool a, bool b) { return a && b; }

}  // namespace gran::dem

// The entropy study's q^cs windows: which snapshots of each specimen form the critical-state
// reference q^cs (study.md section 5), matched by nominal strain.  Tested in
// tests/study/test_study_driver.cpp.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace gran::study {

// ------------------------------------------------------------------ q^cs windows
// An eps11 window LO:HI in percent, ends included (LO = HI selects one nominal strain).
struct StrainWindow { double lo, hi; };
// "25:30" or a comma list "22:22,25:30,30:30" (throws UsageError naming `what`).
std::vector<StrainWindow> parse_windows(const std::string& s, const std::string& what);

// biaxial-load takes a snapshot at the first step at or past each requested strain, so the
// recorded eps11 overshoots the nominal one by up to one step's strain increment (30 % is
// recorded as 30.00003 %, the final 1 % as 0.99994 %), and /frames stores only the recorded
// strain.  A frame therefore matches a window with a tolerance relative to the snapshot spacing:
// tol = a tenth of the smallest gap between two recorded strains of the phase (percent); the
// default lists (gaps >= 0.1 %) give 0.01 %, 300 x the overshoot at I = 1e-3 and kappa = 1e4.
// One snapshot in the phase: tol = 1e-3 %.
double window_tolerance(const std::vector<double>& eps11_pct);

struct WindowFrame {
  std::size_t frame;   // frame index in the file
  double recorded;     // eps11 % as recorded
  double nominal;      // eps11 % rounded to the matching resolution (see nominal_strain)
};
// The frames of phase `phase` whose recorded eps11 (fraction, as in the file) lies in one of the
// windows widened by the tolerance; *tol (if given) receives it.
std::vector<WindowFrame> select_window(const std::vector<double>& eps11, const std::vector<int>& phase, int ph,
                                       const std::vector<StrainWindow>& windows, double* tol = nullptr);
// Nominal strain of a recorded one: rounded to g = 10^floor(log10 tol) percent (30.00003 ->
// 30.00, 0.99994 -> 1.00 at tol = 0.01 %): the requested strains are not stored, and every
// requested strain that is a multiple of g is recovered exactly.
double nominal_strain(double recorded_pct, double tol_pct);

}  // namespace gran::study

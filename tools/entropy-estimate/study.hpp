// entropy-estimate's study driver, the parts that are pure functions: which snapshots form q^cs
// (strain windows), and each quantity's phase-space box Omega (stated defaults, or chosen once
// from the study's own data by --boxes-from).  Tested in tests/entropy/test_study_driver.cpp.
#pragma once
#include "entropy/common.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace gran::entropy_tool {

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

// ------------------------------------------------------------------ phase-space boxes
// The stated default Omega and axis kind of each micro quantity (one axis; the journal has two
// alike), documented in --help: coordination 2:12, valence 3:40, journal 0:40 (discrete);
// orientation 0:pi periodic; void_ratio, stress_pressure, normal_force 0:20 bounded; deviator,
// shear, tangential force -20:20 and movements -100:100 open.
struct StatedOmega { entropy::Axis axis; bool discrete; };
StatedOmega stated_omega(const std::string& quantity);

// Pooled range of a quantity's values (NaN skipped: movement rows of frames without movements).
struct DataRange {
  double min = std::numeric_limits<double>::infinity(), max = -std::numeric_limits<double>::infinity();
  std::size_t n = 0;
  void add(double v) { if (v == v) { min = v < min ? v : min; max = v > max ? v : max; ++n; } }
};

// Omega of one axis chosen from the study's data (the same box for every snapshot and both
// densities, so H^u is defined and comparable along the path):
//   open axes (movements, deviator/shear stress, tangential force): the pooled range padded by
//     pad x its width each side (the stated +-100 / +-20 were placeholders; spin reaches beyond);
//   bounded axes (support [0, inf): void ratio, pressure, normal force): the physical lower end
//     kept, the upper end max(stated, padded data max) (the box enters their estimators: KDE
//     reflection, Voronoi clipping, so it only widens when data reach beyond it);
//   discrete axes: the stated integer box widened to the observed states;
//   periodic axes: the period, unchanged.
// A constant open axis (width 0) gets width 1 around the value.  No data: the stated axis.
entropy::Axis choose_axis(const StatedOmega& stated, const DataRange& r, double pad);
inline constexpr double kBoxPad = 0.05;

// boxes.json: {"schema": "entropy-boxes/1", ..., "results": {"pad": p, "boxes": {quantity:
// [{"lo", "hi", "kind", "data_min", "data_max", "n"}, ...]}}} (one entry per column).
nlohmann::json axis_json(const entropy::Axis& a);
entropy::Axis axis_from_json(const nlohmann::json& j, const std::string& where);  // throws DataError
std::map<std::string, std::vector<entropy::Axis>> read_boxes(const std::string& path);

}  // namespace gran::entropy_tool

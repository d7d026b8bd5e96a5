// Each micro quantity's phase-space box Omega (study.md section 5): the stated defaults, or chosen
// once from the study's own data (entropy-estimate --boxes-from).  The defaults live here, with
// the study driver that uses them, and not beside the quantity definitions (micro/quantities.hpp):
// a box is an entropy::Axis, a notion of the entropy room that the micro room does not stand on,
// and it is a choice of the study (the measure H^u is taken against), not a property of the
// quantity.  Tested in tests/study/test_study_driver.cpp.
#pragma once
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "entropy/common.hpp"
#include "formats/micro_file.hpp"

namespace gran::study {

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

// --boxes-from: each non-auxiliary quantity's pooled data range over all frames of all files
// (movement rows only of frames with movements), one range per column; quantities in none of the
// files are left out.
struct DataBoxes {
  std::string quantity;
  StatedOmega stated;
  std::vector<DataRange> range;  // per column
};
std::vector<DataBoxes> data_ranges(const std::vector<micro_file::MicroFile>& files);

}  // namespace gran::study

// The strain at which each micro quantity's H^cs reaches zero (study.md section 6), from
// entropy-estimate outputs: per curve (density label, quantity, phase, estimator) the first
// snapshot from which every later 95 % CI of H^cs covers 0 (stats::reach_zero), on the whole path
// and on the snapshots before the q^cs window only, and the agreement of the families.
#pragma once
#include <string>
#include <vector>

#include "formats/entropy_file.hpp"
#include "formats/stationarity_file.hpp"

namespace gran::study {

struct EntropyInput {
  std::string label;  // density (several files may share one, a family only once per label)
  std::string file;
  entropy_file::Document doc;
};

struct HcsZero {
  std::vector<stationarity_file::ZeroRow> rows;
  std::vector<stationarity_file::AgreementRow> agreement;
};

// Records without an integer phase 1 or 2 or a finite strain are not on the loading path and are
// left out; a snapshot without H^cs or a finite CI is counted in snapshots_without_ci. Throws
// DataError(file, ...) when a family of a quantity comes twice under one label.
HcsZero hcs_reaches_zero(const std::vector<EntropyInput>& inputs);

}  // namespace gran::study

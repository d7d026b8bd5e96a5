// stationarity-test/2, the JSON of stationarity-test: one writer and one typed reader.
// Document: {"schema": "stationarity-test/2", "provenance", "parameters", "units", "results":
// {"dense", "loose": {"stationarity", "ergodicity"}, "convergence": {"forward", "reverse"},
// "convergence_snapshots": {"forward", "reverse"} (with micro files: the same at the snapshots),
// "entropy_zero": [rows], "entropy_zero_agreement": [rows], "rejected": [paths]}}.
// The statistics blocks (dense, loose, convergence, and each agreement's families) are the JSON
// of libcore/stats (stationarity.hpp), which owns their shape; this file types the envelope, the
// H^cs reaches-zero rows (stats::ZeroReach) and the agreement rows' keys.
#pragma once
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "stats/stationarity.hpp"

namespace gran::stationarity_file {

inline constexpr const char* kSchema = "stationarity-test/2";

// Where one curve H^cs(strain) of one density, quantity, phase and estimator reaches 0.
struct ZeroRow {
  std::string file, density, quantity, estimator;
  int phase = 1;
  stats::ZeroReach reach;                   // the whole path
  bool in_reference_window = false;         // reached only inside the q^cs window
  std::optional<stats::ZeroReach> before;   // the snapshots before the q^cs window (null: no window known)
};

// The agreement of the families of one density, quantity and phase (stats::family_agreement).
struct AgreementRow {
  std::string density, quantity;
  int phase = 1;
  nlohmann::json whole;             // family_agreement over the whole path
  nlohmann::json before_reference;  // the same before the q^cs window; null when none is known
};

struct Results {
  std::optional<nlohmann::json> dense, loose;  // stats::stationarity_and_ergodicity
  std::optional<nlohmann::json> convergence;   // stats::convergence of the bulk series
  std::optional<nlohmann::json> convergence_snapshots;  // stats::convergence(..., snapshots = true)
  std::optional<std::vector<ZeroRow>> entropy_zero;        // with --entropy
  std::optional<std::vector<AgreementRow>> agreement;
  std::vector<std::string> rejected;           // JSON paths of the equality tests that rejected
};

struct Document {
  nlohmann::json provenance = nlohmann::json::array();
  nlohmann::json parameters = nlohmann::json::object();
  std::string units;
  Results results;
};

// results without "rejected" (the paths are collected from it)
nlohmann::json results_json(const Results& r);
nlohmann::json to_json(const Document& d);
void write(const std::string& path, const Document& d);  // atomic; "-" = stdout

// Throws gran::DataError(path, ...): not a JSON object, schema not stationarity-test/, or
// "unexpected structure (...)" naming the first key of the wrong shape.
Document read(const std::string& path);

// The JSON paths ("/dense/stationarity/tests/0/mean") of every {"equal": false} below j.
void collect_rejections(const nlohmann::json& j, std::vector<std::string>& out, const std::string& where = "");

}  // namespace gran::stationarity_file

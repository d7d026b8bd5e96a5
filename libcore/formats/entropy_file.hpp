// entropy-estimate/1, the JSON of entropy-estimate (and its tidy CSV): one writer and one typed
// reader. Document: {"schema": "entropy-estimate/1", "provenance": [...], "parameters": {the
// tool's options, "resolved": {"q_cs_frames", "ci_resampling", "boxes"} in study mode},
// "results": [one record per quantity, snapshot and estimator]}. Entropies in nats; a value that
// is not defined is null with its reason in "flags" (ESTIMATORS.md).
#pragma once
#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gran::entropy_file {

inline constexpr const char* kSchema = "entropy-estimate/1";

// One results record. optional = null in the file (or absent: the reader takes hand-made files
// that carry only some keys; each consumer states what it needs). A CI bound that is not finite
// is null in JSON and NaN here.
struct Record {
  std::optional<std::string> quantity;                  // "group/name" or a joint's name; plain mode: the sample spec
  std::optional<std::vector<std::string>> joint;        // members of a joint quantity
  std::optional<long> snapshot;                         // frame index (study mode)
  std::optional<int> phase;                             // 0 preparation, 1 forward, 2 reverse
  std::optional<double> strain;                         // eps11 (fraction)
  std::size_t N = 0, M_cs = 0, dim = 0;
  std::optional<std::string> estimator;
  std::string variant;
  std::optional<double> H, H_u, H_cs;
  std::optional<std::array<double, 2>> H_ci, H_cs_ci;
  std::optional<std::string> ci_method;
  std::size_t outside_omega = 0;
  std::optional<double> H_cs_unsupported_mass;
  std::optional<std::string> reference;
  std::map<std::string, std::string> flags;             // keys H, H_u, H_cs, ci
  std::string note;
  std::optional<std::string> error;                     // the estimator refused: why
  std::optional<double> time_s;                         // only with --timings
};

// One snapshot pooled into q^cs (parameters.resolved.q_cs_frames.{forward,reverse}.frames).
struct QcsFrame {
  long specimen = -1, frame = -1;
  std::string file;
  double nominal_strain_pct = 0, recorded_strain_pct = 0;
};

struct Document {
  nlohmann::json provenance = nlohmann::json::array();
  nlohmann::json parameters = nlohmann::json::object();  // options, and "resolved" (what the run chose)
  std::vector<Record> results;
  // a piece of a fanned-out study (entropy-estimate --piece; study/entropy_pieces.hpp): which
  // piece and the whole selection; null = a complete output (no "piece" key in the file)
  nlohmann::json piece = nullptr;
};

nlohmann::json to_json(const Record& r);
nlohmann::json to_json(const Document& d);
void write(const std::string& path, const Document& d);  // atomic; "-" = stdout

// Throws gran::DataError(path, what is wrong): not a JSON object, schema not entropy-estimate/,
// no results array, a key of the wrong type (named with its record). Non-object records are
// skipped.
Document read(const std::string& path);
Record record_from_json(const nlohmann::json& j, const std::string& where);

// The q^cs snapshots of phase 1 (forward) or 2 (reverse), from parameters[.resolved].q_cs_frames
// (empty when the file has none: plain mode).
std::vector<QcsFrame> qcs_frames(const Document& d, int phase);

// The tidy CSV beside the JSON: quantity,snapshot,phase,strain,N,estimator,H,H_u,H_cs,H_ci_lo,
// H_ci_hi,H_cs_ci_lo,H_cs_ci_hi,outside_omega,[time_s,]flag (flag: the error, else the flags of
// H, H_u and H_cs joined by "; ").
std::string csv(const std::vector<Record>& rows, bool timings);

}  // namespace gran::entropy_file

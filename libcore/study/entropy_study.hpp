// The entropy study driver (study.md section 5): the micro files of all specimens of one density
// in, one estimate per quantity, snapshot and estimator family out. Selection (the twenty
// quantities and the joints, or a list), frames, q^cs pooled over the critical-state windows of
// each specimen (qcs_windows.hpp), each quantity's box Omega (boxes.hpp, a boxes file, --box),
// rows pooled over specimens per snapshot with their specimen labels (the CI resampling unit).
// entropy-estimate --study is parse -> micro_file::open -> run_study -> entropy_file::write.
#pragma once
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "entropy/estimate.hpp"
#include "formats/entropy_file.hpp"
#include "formats/micro_file.hpp"

namespace gran::study {

// One estimate with what it was made of (plain mode: no snapshot, phase, strain).
struct EstimateRow {
  std::string quantity;
  std::vector<std::string> joint;  // members of a joint quantity; empty = a single quantity
  long snapshot = -1;
  int phase = -1;
  double strain = NAN;
  std::string reference;           // plain mode: the q^cs sample
  entropy::EstimateRecord r;
};

// The record the file holds (wall time only with `timings`: the default output is a pure
// function of inputs, options and seed).
entropy_file::Record record_of(const EstimateRow& w, bool timings);

// Throws DataError(file, "no estimator produced a value (why)") when no record has a value: the
// first refusal about the data (ties, collinear...), else the first family/data-type mismatch.
void require_a_value(const std::vector<entropy_file::Record>& records, const std::string& file);

struct Selected {
  std::string name;                  // "group/name" or a joint's name
  std::vector<std::string> members;  // joint members (datasets of the same group); empty = single
};
// The twenty non-auxiliary quantities and the file's joints (unless no_joints), or `quantities`
// (a name the file lists as a joint is that joint).
std::vector<Selected> selection(const micro_file::MicroFile& f, const std::vector<std::string>& quantities, bool no_joints);

// Piece `index` of `count` (1-based) of a fanned-out run: the quantities of the selection at
// positions i with i mod count = index - 1 (entropy_pieces.hpp).
struct Piece {
  std::size_t index = 1, count = 1;
};

struct StudyOptions {
  std::vector<std::string> quantities;  // empty: selection()'s default
  bool no_joints = false;
  std::vector<std::size_t> frames;      // empty: every frame
  std::string cs_forward = "25:30", cs_reverse = "1:5";  // q^cs windows, eps11 % (parse_windows)
  bool resample_specimens = true;       // CI unit: whole specimens (rows below kMinClusters)
  std::string boxes_file;               // the source of `boxes`; empty: the stated defaults
  std::map<std::string, std::vector<entropy::Axis>> boxes;                    // per dataset
  std::map<std::string, std::vector<std::pair<double, double>>> box_override;  // --box NAME=LO:HI
  entropy::EstimateSpec spec;           // estimators, bootstrap, seed ... (plugin runs on discrete quantities only)
  std::optional<Piece> piece;           // only this piece of the selection (entropy_pieces.hpp)
  std::optional<Piece> snapshot_piece;  // with piece: only this contiguous block of the frames
};

struct Reporter {  // the tool's channels; any may be empty
  std::function<void(const std::string&)> progress, warning, debug;
  // after each (quantity, snapshot): `done` of `total` (quantity, snapshot, family) tasks, `where`
  // names the quantity and snapshot just done
  std::function<void(std::size_t done, std::size_t total, const std::string& where)> tasks;
};

struct StudyRun {
  std::vector<EstimateRow> rows;
  nlohmann::json resolved = nlohmann::json::object();  // q_cs_frames, ci_resampling, boxes: what the run chose
  nlohmann::json piece = nullptr;  // with StudyOptions::piece: the file's "piece" key (piece_record)
};

// Files: every specimen of one density, the same frame clock (a differing strain or phase is
// reported, frames are pooled by index). Throws DataError / UsageError naming what is wrong.
StudyRun run_study(const std::vector<micro_file::MicroFile>& files, const StudyOptions& o, const Reporter& rep = {});

}  // namespace gran::study

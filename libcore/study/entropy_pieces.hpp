// The entropy study fanned out over processes (README "Running on a cluster"): piece K of N
// estimates some quantities of the selection (entropy_study.hpp) and writes a partial
// entropy-estimate/1 file with a "piece" key; merge_pieces checks that the pieces are of one run
// and puts them back together into the document one process writes, byte for byte outside
// provenance. That holds because a quantity's records never depend on the other quantities: the
// CI seed of a record is the seed and its family's name (entropy/estimate.cpp), the q^cs cache
// is keyed by the exact sample (entropy/reference_cache.hpp), and the records of one run are in
// selection order, so each piece holds a contiguous run of whole quantities' records.
#pragma once
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "formats/entropy_file.hpp"
#include "study/entropy_study.hpp"

namespace gran::study {

// Piece (entropy_study.hpp: StudyOptions::piece) from "K/N" with 1 <= K <= N; UsageError naming `option` otherwise.
Piece parse_piece(const std::string& text, const std::string& option);

// The piece's quantities: the selection's entries i with i mod N = K - 1. Round robin, so the
// costly joints (the last five entries of the default selection) land in different pieces once
// N >= 5; with N = the selection's size every piece is one quantity. Empty when K exceeds the
// selection (such a piece writes no records; the merge accepts it).
std::vector<std::string> piece_quantities(const std::vector<std::string>& selection, const Piece& p);

// Block J of M of the run's snapshots: the contiguous frames [(J-1) T / M, J T / M) of the T
// in `frames` (a snapshot's records never depend on the other snapshots': the q^cs structures
// they share are cached, and a cache hit is the value a fresh computation gives).
std::vector<std::size_t> snapshot_block(const std::vector<std::size_t>& frames, const Piece& p);

// The document's "piece" key: {"index", "count", "quantities": this piece's, "selection": all
// names of the run, in order}; run_study adds "snapshots": {"index", "count", "frames": this
// piece's, "all": the run's}.
nlohmann::json piece_record(const std::vector<Selected>& selection, const Piece& p);

struct PieceFile {
  std::string path;
  entropy_file::Document doc;
};

// The whole run's document (provenance left empty: the merging tool writes its own, with the
// pieces as inputs). Throws DataError(a part's path, what is wrong) when a part is not a piece
// or the parts do not fit together: made by another toolkit version (than the first part, or
// than `version`, the merging binary's), from other inputs (path, size, SHA-256), with other
// parameters, another piece count or selection; a piece given twice or missing; a record of a
// quantity or snapshot that is not its piece's.
entropy_file::Document merge_pieces(const std::vector<PieceFile>& parts, const std::string& version);

}  // namespace gran::study

// micro/1, the micro file of extract-micro: its one writer and one typed reader (layout
// documented in libcore/micro/QUANTITIES.md):
//   /h5md ...                                   header, module granular
//   /micro  @schema "micro/1", @joints (JSON), @description
//   /micro/{step, time, phase, strain [T][2], has_movements} [T]
//   /micro/particles/{offset [T+1], <quantity> [rows]}   non-rattlers
//   /micro/voids/{offset [T+1], <quantity> [rows]}       faces with flag 0
//   /micro/contacts/{offset [T+1], <quantity> [rows]}    links (contacts between non-rattlers)
//   /micro/bulk/<measure> [T] (tensors [T][2][2])
//   /micro/identities/<residual> [T]
//   /parameters/extract-micro, /provenance
// Every quantity dataset has unit, normalisation and description attributes (quantities.hpp).
#pragma once
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "micro/micro.hpp"

namespace gran::micro_file {

inline constexpr const char* kSchema = "micro/1";

struct Frames {
  std::vector<long> step;
  std::vector<double> time;
  std::vector<int> phase;
  std::vector<Vec2> strain;
  std::vector<micro::Micro> micro;
  nlohmann::json parameters = nlohmann::json::object();
  nlohmann::json provenance = nlohmann::json::array();
};

void write(const std::string& path, const Frames& f, const std::string& creator);

// ---- reader. Every refusal is a gran::DataError naming the file and what is wrong; a /micro
// whose @schema is not micro/1 is refused (a file without @schema is read as micro/1).
// The frame clock and the CSR offsets of one file, read at open; quantity datasets are read on
// first use and kept in `cache` (the caller owns the MicroFile, hence the cache).
struct MicroFile {
  std::string path;
  std::vector<int> phase;                                  // [T]
  std::vector<double> eps11, eps22;                        // [T], fractions
  std::vector<int> has_movements;                          // [T]; all 1 when the dataset is absent
  std::map<std::string, std::vector<long long>> offsets;   // group -> [T+1]
  std::map<std::string, std::vector<std::string>> joints;  // from /micro@joints
  mutable std::map<std::string, std::pair<std::vector<double>, long>> cache;  // dataset, columns
  std::size_t frames() const { return phase.size(); }
};
MicroFile open(const std::string& path);
// Whether the file holds the dataset of "group/name".
bool has_quantity(const MicroFile& f, const std::string& quantity);
// Rows of frame k of "group/name" (a [rows][c] dataset gives c columns).
Eigen::MatrixXd frame(const MicroFile& f, const std::string& quantity, std::size_t k);

// All frames of one quantity (first column), with each frame's eps11 and phase.
struct QuantityFrames {
  std::vector<double> strain;               // eps11 per frame
  std::vector<int> phase;
  std::vector<std::vector<double>> values;  // per frame
};
QuantityFrames read_quantity(const std::string& path, const std::string& quantity);
// One bulk measure per frame, /micro/bulk/<name> (e.g. "coordination_rattler_free"), with each
// frame's eps11 and phase: values[k] holds the one value of frame k. The file is opened once by
// the caller, for all the measures it reads.
QuantityFrames read_bulk_measure(const MicroFile& f, const std::string& name);

}  // namespace gran::micro_file

// entropy-estimate's readers: plain samples (text / HDF5 dataset) and micro files (extract-micro).
#pragma once
#include "entropy/common.hpp"

#include <map>
#include <utility>
#include <string>
#include <vector>

namespace gran::entropy_tool {

// Whitespace- or comma-separated text, one row per observation ('#' comments, an optional
// non-numeric header line), "-" for stdin; or "FILE.h5:/path/to/dataset" ([N] or [N][d]).
entropy::Samples read_samples(const std::string& spec, std::vector<std::string>* columns = nullptr);

// One micro file: frame clock and every per-object dataset by "group/name".
struct MicroFile {
  std::string path;
  std::vector<int> phase;
  std::vector<double> eps11, eps22;
  std::vector<int> has_movements;
  std::map<std::string, std::vector<long long>> offsets;  // group -> [T+1]
  std::map<std::string, std::vector<std::string>> joints;  // from /micro@joints
  mutable std::map<std::string, std::pair<std::vector<double>, long>> cache;  // dataset, columns
};
MicroFile open_micro(const std::string& path);
// Rows of frame k of "group/name" (a [rows][c] dataset gives c columns).
entropy::Samples micro_frame(const MicroFile& f, const std::string& quantity, std::size_t k);

}  // namespace gran::entropy_tool

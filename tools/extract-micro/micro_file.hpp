// The micro file written by extract-micro (layout documented in libcore/micro/QUANTITIES.md):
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
#include <nlohmann/json.hpp>

#include <string>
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

}  // namespace gran::micro_file

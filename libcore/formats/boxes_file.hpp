// entropy-boxes/1, the boxes file of entropy-estimate --boxes-from (read back by --boxes): one
// writer and one typed reader.  {"schema": "entropy-boxes/1", "provenance", "parameters",
// "results": {"pad": p, "rule", "files", "boxes": {quantity: [{"lo", "hi", "kind", "data_min",
// "data_max", "n", "stated"}, ...]}}} (one entry per column).
#pragma once
#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "entropy/common.hpp"

namespace gran::boxes_file {

inline constexpr const char* kSchema = "entropy-boxes/1";

struct Entry {  // one column of a quantity
  entropy::Axis axis;
  std::optional<double> data_min, data_max;  // null without data
  std::size_t n = 0;
  entropy::Axis stated;
};

struct Document {
  nlohmann::json provenance = nlohmann::json::array();
  nlohmann::json parameters = nlohmann::json::object();
  double pad = 0;
  std::string rule;
  std::size_t files = 0;
  std::map<std::string, std::vector<Entry>> boxes;
};

nlohmann::json axis_json(const entropy::Axis& a);                                  // {"lo", "hi", "kind"}
entropy::Axis axis_from_json(const nlohmann::json& j, const std::string& where);  // throws DataError
nlohmann::json to_json(const Document& d);
void write(const std::string& path, const Document& d);  // atomic
// The axes of every quantity; throws DataError(path, ...) for another schema or a bad axis.
std::map<std::string, std::vector<entropy::Axis>> read(const std::string& path);

}  // namespace gran::boxes_file

// entropy-boxes/1 writer and reader (boxes_file.hpp).
#include "formats/boxes_file.hpp"

#include <cmath>

#include "base/errors.hpp"
#include "formats/tool_json.hpp"
#include "io/atomic_file.hpp"

namespace gran::boxes_file {

using entropy::Axis;

namespace {

const char* kind_name(Axis::Kind k) {
  return k == Axis::Kind::open ? "open" : k == Axis::Kind::bounded ? "bounded" : "periodic";
}

}  // namespace

nlohmann::json axis_json(const Axis& a) {
  return {{"lo", a.lo}, {"hi", a.hi}, {"kind", kind_name(a.kind)}};
}

Axis axis_from_json(const nlohmann::json& j, const std::string& where) {
  Axis a;
  if (!j.is_object() || !j.contains("lo") || !j.contains("hi") || !j["lo"].is_number() || !j["hi"].is_number() ||
      !j.contains("kind") || !j["kind"].is_string())
    throw DataError(where, "an axis needs numbers lo, hi and a kind");
  a.lo = j["lo"].get<double>();
  a.hi = j["hi"].get<double>();
  const std::string k = j["kind"].get<std::string>();
  if (k == "open") a.kind = Axis::Kind::open;
  else if (k == "bounded") a.kind = Axis::Kind::bounded;
  else if (k == "periodic") a.kind = Axis::Kind::periodic;
  else throw DataError(where, "axis kind '" + k + "' is not open, bounded or periodic");
  if (!(std::isfinite(a.lo) && std::isfinite(a.hi) && a.hi > a.lo)) throw DataError(where, "axis needs finite lo < hi");
  return a;
}

std::map<std::string, std::vector<Axis>> read(const std::string& path) {
  const auto doc = nlohmann::json::parse(io::read_text(path), nullptr, false);
  if (doc.is_discarded()) throw DataError(path, "not JSON");
  if (!doc.is_object() || doc.value("schema", "") != "entropy-boxes/1" || !doc.contains("results") ||
      !doc["results"].is_object() || !doc["results"].contains("boxes") || !doc["results"]["boxes"].is_object())
    throw DataError(path, "not a boxes file (schema entropy-boxes/1 with results.boxes; made by entropy-estimate --boxes-from)");
  std::map<std::string, std::vector<Axis>> out;
  for (auto it = doc["results"]["boxes"].begin(); it != doc["results"]["boxes"].end(); ++it) {
    if (!it.value().is_array() || it.value().empty()) throw DataError(path, it.key() + ": expected a list of axes");
    for (const auto& a : it.value()) out[it.key()].push_back(axis_from_json(a, path + ": " + it.key()));
  }
  return out;
}


nlohmann::json to_json(const Document& d) {
  nlohmann::json boxes = nlohmann::json::object();
  for (const auto& [q, entries] : d.boxes) {
    nlohmann::json axes = nlohmann::json::array();
    for (const auto& e : entries) {
      nlohmann::json a = axis_json(e.axis);
      a["data_min"] = e.data_min ? nlohmann::json(*e.data_min) : nlohmann::json(nullptr);
      a["data_max"] = e.data_max ? nlohmann::json(*e.data_max) : nlohmann::json(nullptr);
      a["n"] = e.n;
      a["stated"] = axis_json(e.stated);
      axes.push_back(a);
    }
    boxes[q] = axes;
  }
  return {{"schema", kSchema}, {"provenance", d.provenance}, {"parameters", d.parameters},
          {"results", {{"pad", d.pad}, {"rule", d.rule}, {"files", d.files}, {"boxes", boxes}}}};
}

void write(const std::string& path, const Document& d) { tool_json::write(path, to_json(d)); }

}  // namespace gran::boxes_file

// stationarity-test/2 writer and reader (stationarity_file.hpp).
#include "formats/stationarity_file.hpp"

#include <cmath>

#include "base/errors.hpp"
#include "formats/tool_json.hpp"

namespace gran::stationarity_file {

using json = nlohmann::json;

namespace {

json reach_json(const stats::ZeroReach& z) { return stats::zero_reach_json(z); }

struct Bad {
  std::string path;
  [[noreturn]] void operator()(const std::string& what) const {
    throw DataError(path, "unexpected structure (" + what + ")");
  }
};

double num_or_nan(const json& v) { return v.is_number() ? v.get<double>() : NAN; }

// the inverse of stats::zero_reach_json
stats::ZeroReach reach_from_json(const json& j, const std::string& where, const Bad& bad) {
  if (!j.is_object()) bad(where + ": expected an object");
  for (const char* k : {"strain", "bracket", "first_touch", "covering_snapshots", "snapshots", "snapshots_without_ci"})
    if (!j.contains(k)) bad(where + "." + k + ": missing");
  stats::ZeroReach z;
  z.reached = j["strain"].is_number();
  z.strain = num_or_nan(j["strain"]);
  if (z.reached) {
    if (!j["bracket"].is_array() || j["bracket"].size() != 2) bad(where + ".bracket: expected [low, high]");
    z.last_excluding = num_or_nan(j["bracket"][0]);
  }
  z.first_touch = num_or_nan(j["first_touch"]);
  for (const char* k : {"covering_snapshots", "snapshots", "snapshots_without_ci"})
    if (!j[k].is_number_unsigned()) bad(where + "." + k + ": expected a count");
  z.covering_run = j["covering_snapshots"].get<std::size_t>();
  z.snapshots = j["snapshots"].get<std::size_t>();
  z.skipped = j["snapshots_without_ci"].get<std::size_t>();
  for (auto [k, v] : {std::pair{"reference_snapshots", &z.reference_snapshots}, {"reference_covered", &z.reference_covered}})
    if (j.contains(k)) {  // optional: files written before the reference check have none (0, 0: no check)
      if (!j[k].is_number_unsigned()) bad(where + "." + k + ": expected a count");
      *v = j[k].get<std::size_t>();
    }
  return z;
}

std::string str(const json& j, const char* k, const std::string& where, const Bad& bad) {
  if (!j.contains(k) || !j[k].is_string()) bad(where + "." + k + ": expected a string");
  return j[k].get<std::string>();
}
int phase_of(const json& j, const std::string& where, const Bad& bad) {
  if (!j.contains("phase") || !j["phase"].is_number_integer()) bad(where + ".phase: expected an integer");
  return j["phase"].get<int>();
}

}  // namespace

json results_json(const Results& r) {
  json out = json::object();
  if (r.dense) out["dense"] = *r.dense;
  if (r.loose) out["loose"] = *r.loose;
  if (r.convergence) out["convergence"] = *r.convergence;
  if (r.convergence_snapshots) out["convergence_snapshots"] = *r.convergence_snapshots;
  if (r.entropy_zero) {
    json rows = json::array();
    for (const auto& z : *r.entropy_zero) {
      json row = {{"file", z.file}, {"density", z.density}, {"quantity", z.quantity}, {"estimator", z.estimator},
                  {"phase", z.phase}};
      row["strain_H_cs_zero"] = z.reach.reached ? json(z.reach.strain) : json(nullptr);
      row["reach"] = reach_json(z.reach);
      row["reach"]["in_reference_window"] = z.in_reference_window;
      row["reach_before_reference"] = z.before ? reach_json(*z.before) : json(nullptr);
      rows.push_back(row);
    }
    out["entropy_zero"] = rows;
    json ag = json::array();
    if (r.agreement)
      for (const auto& a : *r.agreement) {
        json row = a.whole;
        row["before_reference"] = a.before_reference;
        row["density"] = a.density;
        row["quantity"] = a.quantity;
        row["phase"] = a.phase;
        ag.push_back(row);
      }
    out["entropy_zero_agreement"] = ag;
  }
  return out;
}

json to_json(const Document& d) {
  json res = results_json(d.results);
  res["rejected"] = d.results.rejected;
  return {{"schema", kSchema}, {"provenance", d.provenance}, {"parameters", d.parameters}, {"units", d.units},
          {"results", res}};
}

void write(const std::string& path, const Document& d) { tool_json::write(path, to_json(d)); }

Document read(const std::string& path) {
  const json j = tool_json::read(path, "stationarity-test");
  const Bad bad{path};
  if (!j.contains("results") || !j["results"].is_object()) bad("results: expected an object");
  Document d;
  if (j.contains("provenance")) d.provenance = j["provenance"];
  if (j.contains("parameters")) d.parameters = j["parameters"];
  if (j.contains("units") && j["units"].is_string()) d.units = j["units"].get<std::string>();
  const json& r = j["results"];
  for (const char* k : {"dense", "loose", "convergence", "convergence_snapshots"})
    if (r.contains(k) && !r[k].is_object()) bad(std::string("results.") + k + ": expected an object");
  if (r.contains("dense")) d.results.dense = r["dense"];
  if (r.contains("loose")) d.results.loose = r["loose"];
  if (r.contains("convergence")) d.results.convergence = r["convergence"];
  if (r.contains("convergence_snapshots")) d.results.convergence_snapshots = r["convergence_snapshots"];
  if (r.contains("entropy_zero")) {
    if (!r["entropy_zero"].is_array()) bad("results.entropy_zero: expected an array");
    std::vector<ZeroRow> rows;
    std::size_t i = 0;
    for (const auto& z : r["entropy_zero"]) {
      const std::string w = "results.entropy_zero[" + std::to_string(i++) + "]";
      if (!z.is_object()) bad(w + ": expected an object");
      ZeroRow row;
      row.file = z.contains("file") && z["file"].is_string() ? z["file"].get<std::string>() : "";
      row.density = str(z, "density", w, bad);
      row.quantity = str(z, "quantity", w, bad);
      row.estimator = str(z, "estimator", w, bad);
      row.phase = phase_of(z, w, bad);
      if (!z.contains("reach")) bad(w + ".reach: missing");
      row.reach = reach_from_json(z["reach"], w + ".reach", bad);
      row.in_reference_window = z["reach"].value("in_reference_window", false);
      if (z.contains("reach_before_reference") && !z["reach_before_reference"].is_null())
        row.before = reach_from_json(z["reach_before_reference"], w + ".reach_before_reference", bad);
      rows.push_back(row);
    }
    d.results.entropy_zero = rows;
  }
  if (r.contains("entropy_zero_agreement")) {
    if (!r["entropy_zero_agreement"].is_array()) bad("results.entropy_zero_agreement: expected an array");
    std::vector<AgreementRow> rows;
    std::size_t i = 0;
    for (const auto& a : r["entropy_zero_agreement"]) {
      const std::string w = "results.entropy_zero_agreement[" + std::to_string(i++) + "]";
      if (!a.is_object()) bad(w + ": expected an object");
      AgreementRow row;
      row.density = str(a, "density", w, bad);
      row.quantity = str(a, "quantity", w, bad);
      row.phase = phase_of(a, w, bad);
      row.whole = a;
      for (const char* k : {"density", "quantity", "phase", "before_reference"}) row.whole.erase(k);
      row.before_reference = a.value("before_reference", json());
      if (!row.before_reference.is_null() && !row.before_reference.is_object()) bad(w + ".before_reference: expected an object");
      rows.push_back(row);
    }
    d.results.agreement = rows;
  }
  if (r.contains("rejected")) {
    if (!r["rejected"].is_array()) bad("results.rejected: expected an array");
    for (const auto& x : r["rejected"]) {
      if (!x.is_string()) bad("results.rejected: expected strings");
      d.results.rejected.push_back(x.get<std::string>());
    }
  }
  return d;
}

void collect_rejections(const json& j, std::vector<std::string>& out, const std::string& where) {
  if (j.is_object()) {
    if (j.contains("equal") && j["equal"].is_boolean() && !j["equal"].get<bool>()) out.push_back(where);
    for (auto& [k, v] : j.items()) collect_rejections(v, out, where + "/" + k);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) collect_rejections(j[i], out, where + "/" + std::to_string(i));
  }
}

}  // namespace gran::stationarity_file

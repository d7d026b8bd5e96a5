// entropy-estimate/1 writer, reader and CSV (entropy_file.hpp).
#include "formats/entropy_file.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "base/errors.hpp"
#include "formats/tool_json.hpp"

namespace gran::entropy_file {

using json = nlohmann::json;

namespace {

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}
json interval(const std::optional<std::array<double, 2>>& v) { return v ? json::array({(*v)[0], (*v)[1]}) : json(nullptr); }

// ---- typed reading of one key: absent or null -> nullopt; a wrong type is an error
struct Keys {
  const json& j;
  const std::string& where;
  [[noreturn]] void bad(const char* key, const char* what) const {
    throw DataError(where + "." + key + ": expected " + what);
  }
  const json* get(const char* key) const {
    auto it = j.find(key);
    return it == j.end() || it->is_null() ? nullptr : &*it;
  }
  std::optional<std::string> str(const char* key) const {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_string()) bad(key, "a string");
    return v->get<std::string>();
  }
  std::optional<double> num(const char* key) const {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_number()) bad(key, "a number");
    return v->get<double>();
  }
  template <class Int>
  std::optional<Int> integer(const char* key) const {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_number_integer()) bad(key, "an integer");
    return v->get<Int>();
  }
  std::size_t count(const char* key) const {
    const json* v = get(key);
    if (!v) return 0;
    if (!v->is_number_unsigned()) bad(key, "a count (integer >= 0)");
    return v->get<std::size_t>();
  }
  std::optional<std::array<double, 2>> ci(const char* key) const {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_array() || v->size() != 2) bad(key, "[low, high]");
    std::array<double, 2> out{NAN, NAN};
    for (std::size_t i = 0; i < 2; ++i) {
      if ((*v)[i].is_number()) out[i] = (*v)[i].get<double>();
      else if (!(*v)[i].is_null()) bad(key, "[low, high] of numbers");
    }
    return out;
  }
};

std::string csv_d(const std::optional<double>& x) {
  if (!x || !std::isfinite(*x)) return "";
  std::ostringstream o;
  o << std::setprecision(10) << *x;
  return o.str();
}
std::string csv_value(const std::optional<double>& v) {  // an entropy: printed as it is (inf stays inf)
  if (!v) return "";
  std::ostringstream o;
  o << std::setprecision(10) << *v;
  return o.str();
}
std::string csv_text(std::string s) {
  for (char& c : s) if (c == '"') c = '\'';
  return "\"" + s + "\"";
}

}  // namespace

json to_json(const Record& r) {
  json flags = json::object();
  for (const auto& [k, v] : r.flags) flags[k] = v;
  json j = {{"quantity", opt(r.quantity)}, {"joint", opt(r.joint)}, {"snapshot", opt(r.snapshot)},
            {"phase", opt(r.phase)}, {"strain", opt(r.strain)}, {"N", r.N}, {"M_cs", r.M_cs}, {"dim", r.dim},
            {"estimator", opt(r.estimator)}, {"variant", r.variant}, {"H", opt(r.H)}, {"H_u", opt(r.H_u)},
            {"H_cs", opt(r.H_cs)}, {"H_ci", interval(r.H_ci)}, {"H_cs_ci", interval(r.H_cs_ci)},
            {"ci_method", opt(r.ci_method)}, {"outside_omega", r.outside_omega},
            {"H_cs_unsupported_mass", opt(r.H_cs_unsupported_mass)}, {"reference", opt(r.reference)},
            {"flags", flags}, {"note", r.note}, {"error", opt(r.error)}};
  if (r.time_s) j["time_s"] = *r.time_s;
  return j;
}

json to_json(const Document& d) {
  json res = json::array();
  for (const auto& r : d.results) res.push_back(to_json(r));
  json j = {{"schema", kSchema}, {"provenance", d.provenance}, {"parameters", d.parameters}, {"results", res}};
  if (!d.piece.is_null()) j["piece"] = d.piece;
  return j;
}

void write(const std::string& path, const Document& d) { tool_json::write(path, to_json(d)); }

Record record_from_json(const json& j, const std::string& where) {
  const Keys k{j, where};
  Record r;
  r.quantity = k.str("quantity");
  if (const json* m = k.get("joint")) {
    if (!m->is_array()) k.bad("joint", "a list of member names");
    std::vector<std::string> v;
    for (const auto& x : *m) {
      if (!x.is_string()) k.bad("joint", "a list of member names");
      v.push_back(x.get<std::string>());
    }
    r.joint = v;
  }
  r.snapshot = k.integer<long>("snapshot");
  r.phase = k.integer<int>("phase");
  r.strain = k.num("strain");
  r.N = k.count("N");
  r.M_cs = k.count("M_cs");
  r.dim = k.count("dim");
  r.estimator = k.str("estimator");
  r.variant = k.str("variant").value_or("");
  r.H = k.num("H");
  r.H_u = k.num("H_u");
  r.H_cs = k.num("H_cs");
  r.H_ci = k.ci("H_ci");
  r.H_cs_ci = k.ci("H_cs_ci");
  r.ci_method = k.str("ci_method");
  r.outside_omega = k.count("outside_omega");
  r.H_cs_unsupported_mass = k.num("H_cs_unsupported_mass");
  r.reference = k.str("reference");
  if (const json* f = k.get("flags")) {
    if (!f->is_object()) k.bad("flags", "an object of strings");
    for (auto it = f->begin(); it != f->end(); ++it) {
      if (!it->is_string()) k.bad("flags", "an object of strings");
      r.flags[it.key()] = it->get<std::string>();
    }
  }
  r.note = k.str("note").value_or("");
  r.error = k.str("error");
  r.time_s = k.num("time_s");
  return r;
}

Document read(const std::string& path) {
  const json j = tool_json::read(path, "entropy-estimate");
  if (!j.contains("results") || !j["results"].is_array())
    throw DataError(path, "not an entropy-estimate output (no results array)");
  Document d;
  if (j.contains("provenance")) d.provenance = j["provenance"];
  if (j.contains("parameters")) {
    if (!j["parameters"].is_object()) throw DataError(path, "parameters: expected an object");
    d.parameters = j["parameters"];
  }
  if (j.contains("piece")) d.piece = j["piece"];
  std::size_t i = 0;
  for (const auto& r : j["results"]) {
    if (r.is_object()) d.results.push_back(record_from_json(r, path + ": results[" + std::to_string(i) + "]"));
    ++i;
  }
  return d;
}

std::vector<QcsFrame> qcs_frames(const Document& d, int phase) {
  std::vector<QcsFrame> out;
  const json& p = d.parameters;
  const json* qcs = nullptr;
  if (p.contains("q_cs_frames")) qcs = &p["q_cs_frames"];
  else if (p.contains("resolved") && p["resolved"].is_object() && p["resolved"].contains("q_cs_frames"))
    qcs = &p["resolved"]["q_cs_frames"];
  const char* key = phase == 1 ? "forward" : "reverse";
  if (!qcs || !qcs->is_object() || !qcs->contains(key) || !(*qcs)[key].is_object() || !(*qcs)[key].contains("frames"))
    return out;
  for (const auto& fr : (*qcs)[key]["frames"]) {
    if (!fr.is_object() || !fr.contains("recorded_strain_pct") || !fr["recorded_strain_pct"].is_number()) continue;
    QcsFrame f;
    f.recorded_strain_pct = fr["recorded_strain_pct"].get<double>();
    if (fr.contains("nominal_strain_pct") && fr["nominal_strain_pct"].is_number()) f.nominal_strain_pct = fr["nominal_strain_pct"].get<double>();
    if (fr.contains("specimen") && fr["specimen"].is_number_integer()) f.specimen = fr["specimen"].get<long>();
    if (fr.contains("frame") && fr["frame"].is_number_integer()) f.frame = fr["frame"].get<long>();
    if (fr.contains("file") && fr["file"].is_string()) f.file = fr["file"].get<std::string>();
    out.push_back(f);
  }
  return out;
}

std::string csv(const std::vector<Record>& rows, bool timings) {
  std::ostringstream c;
  c << "quantity,snapshot,phase,strain,N,estimator,H,H_u,H_cs,H_ci_lo,H_ci_hi,H_cs_ci_lo,H_cs_ci_hi,outside_omega,"
    << (timings ? "time_s," : "") << "flag\n";
  auto flag_of = [](const Record& r) {
    if (r.error && !r.error->empty()) return *r.error;
    std::string f;
    for (const char* k : {"H", "H_u", "H_cs"}) {
      auto it = r.flags.find(k);
      if (it != r.flags.end() && !it->second.empty()) f += (f.empty() ? "" : "; ") + it->second;
    }
    return f;
  };
  auto lo = [](const std::optional<std::array<double, 2>>& v) { return v ? csv_d((*v)[0]) : std::string(); };
  auto hi = [](const std::optional<std::array<double, 2>>& v) { return v ? csv_d((*v)[1]) : std::string(); };
  for (const auto& r : rows) {
    c << csv_text(r.quantity.value_or("")) << "," << (r.snapshot ? std::to_string(*r.snapshot) : "") << ","
      << (r.phase ? std::to_string(*r.phase) : "") << "," << csv_d(r.strain) << "," << r.N << ","
      << r.estimator.value_or("") << "," << csv_value(r.H) << "," << csv_value(r.H_u) << "," << csv_value(r.H_cs) << ","
      << lo(r.H_ci) << "," << hi(r.H_ci) << "," << lo(r.H_cs_ci) << "," << hi(r.H_cs_ci) << "," << r.outside_omega << ","
      << (timings ? csv_d(r.time_s ? r.time_s : std::optional<double>(NAN)) + "," : std::string()) << csv_text(flag_of(r))
      << "\n";
  }
  return c.str();
}

}  // namespace gran::entropy_file

#include "samples_io.hpp"

#include <cmath>
#include <sstream>

#include "base/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/csr.hpp"
#include "io/h5.hpp"

#include <nlohmann/json.hpp>

namespace gran::entropy_tool {

using gran::DataError;

namespace {

bool parse_row(const std::string& line, std::vector<double>& v, bool& numeric) {
  v.clear();
  std::string s = line;
  for (char& c : s) if (c == ',' || c == ';' || c == '\t') c = ' ';
  std::istringstream in(s);
  std::string tok;
  numeric = true;
  while (in >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') {
      // NaN spelled as text is still numeric (refused later with a clear message)
      if (tok == "nan" || tok == "NaN" || tok == "NA") { v.push_back(NAN); continue; }
      numeric = false;
      return true;
    }
    v.push_back(x);
  }
  return !v.empty();
}

}  // namespace

entropy::Samples read_samples(const std::string& spec, std::vector<std::string>* columns) {
  const auto colon = spec.rfind(':');
  if (colon != std::string::npos && colon > 0 && spec != "-" && io::is_hdf5(spec.substr(0, colon))) {
    const std::string file = spec.substr(0, colon), ds = spec.substr(colon + 1);
    io::H5Reader r(file);
    io::Shape shape;
    const std::vector<double> v = r.read_double(ds, &shape);
    if (shape.empty() || shape.size() > 2) throw DataError(file, ds + ": need a [N] or [N][d] dataset");
    const Eigen::Index n = Eigen::Index(shape[0]), d = shape.size() == 2 ? Eigen::Index(shape[1]) : 1;
    entropy::Samples X(n, d);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < d; ++j) X(i, j) = v[std::size_t(i * d + j)];
    return X;
  }
  if (io::is_hdf5(spec)) throw DataError(spec, "HDF5 file: give the dataset as FILE:/path");
  const std::string text = io::read_text(spec);
  std::istringstream in(text);
  std::string line;
  std::vector<std::vector<double>> rows;
  std::size_t lineno = 0, width = 0;
  std::vector<double> v;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    bool numeric;
    if (!parse_row(line, v, numeric)) continue;
    if (!numeric) {
      if (rows.empty() && columns && columns->empty()) {
        std::string s = line;
        for (char& c : s) if (c == ',' || c == ';' || c == '\t') c = ' ';
        std::istringstream h(s);
        std::string t;
        while (h >> t) columns->push_back(t);
        continue;
      }
      if (rows.empty()) continue;  // header
      throw DataError(spec, "line " + std::to_string(lineno) + ": not a number");
    }
    if (width == 0) width = v.size();
    if (v.size() != width)
      throw DataError(spec, "line " + std::to_string(lineno) + ": " + std::to_string(v.size()) + " columns, expected " + std::to_string(width));
    rows.push_back(v);
  }
  if (rows.empty()) throw DataError(spec, "no samples");
  entropy::Samples X(Eigen::Index(rows.size()), Eigen::Index(width));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < width; ++j) X(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return X;
}

MicroFile open_micro(const std::string& path) {
  io::H5Reader r(path);
  if (!r.exists("/micro")) throw DataError(path, "no /micro group: not an extract-micro file");
  MicroFile f;
  f.path = path;
  // phase and has_movements are small integers; a NaN or 1e300 cast to int is undefined
  auto small_int = [&](double x, const char* what) {
    if (!(std::abs(x) <= 1e6) || x != std::floor(x)) throw DataError(path, std::string(what) + " holds a non-integer value");
    return static_cast<int>(x);
  };
  for (double p : r.read_double("/micro/phase")) f.phase.push_back(small_int(p, "/micro/phase"));
  io::Shape sh;
  const std::vector<double> e = r.read_double("/micro/strain", &sh);
  for (std::size_t k = 0; k + 1 < e.size() + 1 && 2 * k + 1 < e.size(); ++k) { f.eps11.push_back(e[2 * k]); f.eps22.push_back(e[2 * k + 1]); }
  if (r.exists("/micro/has_movements"))
    for (double h : r.read_double("/micro/has_movements")) f.has_movements.push_back(small_int(h, "/micro/has_movements"));
  else f.has_movements.assign(f.phase.size(), 1);
  for (const char* g : {"particles", "voids", "contacts"}) {
    const std::string p = std::string("/micro/") + g + "/offset";
    if (!r.exists(p)) continue;
    auto& o = f.offsets[g];
    for (auto x : r.read_int64(p)) o.push_back(x);
    if (o.size() != f.phase.size() + 1) throw DataError(path, p + ": expected T+1 offsets");
  }
  if (r.has_attr("/micro", "joints")) {
    const auto j = nlohmann::json::parse(r.attr_string("/micro", "joints"), nullptr, false);
    if (j.is_object())
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.value().is_array())
          for (auto& m : it.value()) {
            if (!m.is_string()) throw DataError(path, "/micro@joints: members must be dataset names");
            f.joints[it.key()].push_back(m.get<std::string>());
          }
  }
  return f;
}

entropy::Samples micro_frame(const MicroFile& f, const std::string& quantity, std::size_t k) {
  const auto slash = quantity.find('/');
  if (slash == std::string::npos) throw DataError(f.path, "quantity '" + quantity + "' is not group/name");
  const std::string group = quantity.substr(0, slash);
  auto it = f.offsets.find(group);
  if (it == f.offsets.end()) throw DataError(f.path, "no /micro/" + group + "/offset");
  if (k + 1 >= it->second.size()) throw DataError(f.path, "frame " + std::to_string(k) + " out of range");
  auto c = f.cache.find(quantity);
  if (c == f.cache.end()) {
    io::H5Reader r(f.path);
    io::Shape sh;
    std::vector<double> data = r.read_double("/micro/" + quantity, &sh);
    c = f.cache.emplace(quantity, std::make_pair(std::move(data), sh.size() == 2 ? long(sh[1]) : 1L)).first;
  }
  const std::vector<double>& v = c->second.first;
  const Eigen::Index d = c->second.second;
  if (d <= 0 || v.size() % std::size_t(d) != 0) throw DataError(f.path, quantity + ": rows do not match the offsets");
  io::check_offsets(f.path, "/micro/" + group + "/offset", it->second, it->second.size() - 1, v.size() / std::size_t(d));
  const long long a = it->second[k], b = it->second[k + 1];
  entropy::Samples X(Eigen::Index(b - a), d);
  for (long long i = a; i < b; ++i)
    for (Eigen::Index j = 0; j < d; ++j) X(Eigen::Index(i - a), j) = v[std::size_t(i * d + j)];
  return X;
}

}  // namespace gran::entropy_tool

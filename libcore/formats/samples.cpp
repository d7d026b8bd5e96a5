// Plain sample reader (samples.hpp).
#include "formats/samples.hpp"

#include <cmath>
#include <sstream>

#include "base/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace gran::samples {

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

std::string file_of(const std::string& spec) {
  const auto c = spec.rfind(':');
  if (c != std::string::npos && c > 0 && io::is_hdf5(spec.substr(0, c))) return spec.substr(0, c);
  return spec;
}

Eigen::MatrixXd read(const std::string& spec, std::vector<std::string>* columns) {
  const auto colon = spec.rfind(':');
  if (colon != std::string::npos && colon > 0 && spec != "-" && io::is_hdf5(spec.substr(0, colon))) {
    const std::string file = spec.substr(0, colon), ds = spec.substr(colon + 1);
    io::H5Reader r(file);
    io::Shape shape;
    const std::vector<double> v = r.read_double(ds, &shape);
    if (shape.empty() || shape.size() > 2) throw DataError(file, ds + ": need a [N] or [N][d] dataset");
    const Eigen::Index n = Eigen::Index(shape[0]), d = shape.size() == 2 ? Eigen::Index(shape[1]) : 1;
    Eigen::MatrixXd X(n, d);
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
  Eigen::MatrixXd X(Eigen::Index(rows.size()), Eigen::Index(width));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < width; ++j) X(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return X;
}

}  // namespace gran::samples

#include "io/h5.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <fstream>

#include "base/errors.hpp"

namespace gran::io {
namespace {

struct Silence {  // HDF5 prints its error stack to stderr by default: we report our own errors.
  Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence g_silence;

// Closes an hid_t of any kind at scope exit.
struct Hid {
  hid_t id;
  herr_t (*close)(hid_t);
  Hid(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~Hid() { if (id >= 0) close(id); }
  operator hid_t() const { return id; }
};

std::string parent_of(const std::string& p) {
  auto k = p.rfind('/');
  return (k == std::string::npos || k == 0) ? "/" : p.substr(0, k);
}

Shape default_shape(const Shape& s, std::size_t n) { return s.empty() ? Shape{static_cast<hsize_t>(n)} : s; }

hid_t fixed_string_type(std::size_t len) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, std::max<std::size_t>(len, 1));
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  return t;
}

}  // namespace

bool is_hdf5(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) return false;
  return H5Fis_hdf5(path.c_str()) > 0;
}

std::string hdf5_version() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
}

// ---------------------------------------------------------------- writer
// The file is built in memory (HDF5 core driver, no backing store) and its image written by
// AtomicFile: HDF5 itself never touches the disk, so a full disk or a failed flush is one clean
// error from our own write (HDF5 crashed at exit after a failed flush on a full disk), and FIFOs
// or devices can be written through.
H5Writer::H5Writer(const std::string& path) : file_(path) {
  Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fapl_core(fapl, 1 << 20, 0);
  fid_ = H5Fcreate(file_.tmp_path().c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  if (fid_ < 0) throw DataError(path, "cannot create HDF5 file");
  lcpl_ = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl_, 1);
  gcpl_ = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl_, 0);
}

H5Writer::~H5Writer() {
  if (lcpl_ >= 0) H5Pclose(lcpl_);
  if (gcpl_ >= 0) H5Pclose(gcpl_);
  if (fid_ >= 0) H5Fclose(fid_);
  // file_ (AtomicFile) removes the temporary unless commit() ran
}

void H5Writer::create_group(const std::string& path) {
  if (H5Lexists(fid_, path.c_str(), H5P_DEFAULT) > 0) return;
  std::string par = parent_of(path);
  if (par != "/") create_group(par);
  hid_t g = H5Gcreate2(fid_, path.c_str(), H5P_DEFAULT, gcpl_, H5P_DEFAULT);
  if (g < 0) throw DataError(file_.path(), "cannot create group " + path);
  H5Gclose(g);
}

void H5Writer::write_raw(const std::string& path, hid_t mem_type, hid_t file_type, const void* data,
                         std::size_t n, const Shape& shape_in, const Attrs& a, hsize_t rows_per_chunk) {
  Shape shape = default_shape(shape_in, n);
  hsize_t total = 1;
  for (auto d : shape) total *= d;
  if (total != n)
    throw DataError(file_.path(), "internal: dataset " + path + " has " + std::to_string(n) +
                                           " values for its shape");
  std::string par = parent_of(path);
  if (par != "/") create_group(par);
  Shape maxdims = shape;
  if (rows_per_chunk > 0) maxdims[0] = H5S_UNLIMITED;
  Hid space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), maxdims.data()), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl, 0);
  if (rows_per_chunk > 0 || (n > 4096 && shape[0] > 0)) {
    Shape chunk = shape;
    hsize_t row = 1;
    for (std::size_t k = 1; k < shape.size(); ++k) row *= shape[k];
    chunk[0] = rows_per_chunk > 0
                   ? rows_per_chunk
                   : std::max<hsize_t>(1, std::min<hsize_t>(shape[0], (1u << 16) / std::max<hsize_t>(row, 1)));
    for (std::size_t k = 1; k < chunk.size(); ++k) chunk[k] = std::max<hsize_t>(chunk[k], 1);
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 4);
  }
  Hid ds(H5Dcreate2(fid_, path.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw DataError(file_.path(), "cannot create dataset " + path);
  if (n > 0 && H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw DataError(file_.path(), "cannot write dataset " + path);
  put_attrs(ds, a);
}

void H5Writer::put_attrs(hid_t obj, const Attrs& a) {
  auto put = [&](const char* name, const std::string& v) {
    if (v.empty()) return;
    Hid t(fixed_string_type(v.size()), H5Tclose);
    Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
    Hid at(H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (at < 0 || H5Awrite(at, t, v.data()) < 0) throw DataError(file_.path(), std::string("cannot write attribute ") + name);
  };
  if (!a.unit.empty()) {  // H5MD units module: scalar variable-length ASCII string
    Hid t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, H5T_VARIABLE);
    Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
    Hid at(H5Acreate2(obj, "unit", t, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const char* c = a.unit.c_str();
    if (at < 0 || H5Awrite(at, t, &c) < 0) throw DataError(file_.path(), "cannot write attribute unit");
  }
  put("normalisation", a.normalisation);
  put("description", a.description);
}

void H5Writer::write(const std::string& p, const std::vector<double>& v, const Shape& s, const Attrs& a) {
  write_raw(p, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), v.size(), s, a);
}
void H5Writer::write(const std::string& p, const std::vector<std::int64_t>& v, const Shape& s, const Attrs& a) {
  write_raw(p, H5T_NATIVE_INT64, H5T_STD_I64LE, v.data(), v.size(), s, a);
}
void H5Writer::write(const std::string& p, const std::vector<std::int32_t>& v, const Shape& s, const Attrs& a) {
  write_raw(p, H5T_NATIVE_INT32, H5T_STD_I32LE, v.data(), v.size(), s, a);
}
void H5Writer::write_rows(const std::string& p, const std::vector<double>& v, const Shape& s, hsize_t r, const Attrs& a) {
  write_raw(p, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), v.size(), s, a, std::max<hsize_t>(r, 1));
}
void H5Writer::write_rows(const std::string& p, const std::vector<std::int64_t>& v, const Shape& s, hsize_t r, const Attrs& a) {
  write_raw(p, H5T_NATIVE_INT64, H5T_STD_I64LE, v.data(), v.size(), s, a, std::max<hsize_t>(r, 1));
}
void H5Writer::write_rows(const std::string& p, const std::vector<std::int32_t>& v, const Shape& s, hsize_t r, const Attrs& a) {
  write_raw(p, H5T_NATIVE_INT32, H5T_STD_I32LE, v.data(), v.size(), s, a, std::max<hsize_t>(r, 1));
}

void H5Writer::write_row_view(const std::string& source, hsize_t k, const std::string& view) {
  Hid src(H5Dopen2(fid_, source.c_str(), H5P_DEFAULT), H5Dclose);
  if (src < 0) throw DataError(file_.path(), "internal: no dataset " + source + " to view");
  Hid ssp(H5Dget_space(src), H5Sclose);
  Hid type(H5Dget_type(src), H5Tclose);
  const int nd = H5Sget_simple_extent_ndims(ssp);
  Shape sdims(static_cast<std::size_t>(std::max(nd, 1)));
  H5Sget_simple_extent_dims(ssp, sdims.data(), nullptr);
  if (nd < 2 || k >= sdims[0]) throw DataError(file_.path(), "internal: row view out of range of " + source);
  Shape vdims(sdims.begin() + 1, sdims.end());
  Hid vsp(H5Screate_simple(static_cast<int>(vdims.size()), vdims.data(), nullptr), H5Sclose);
  Shape start(sdims.size(), 0), count = sdims;
  start[0] = k;
  count[0] = 1;
  if (H5Sselect_hyperslab(ssp, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0)
    throw DataError(file_.path(), "internal: cannot select row of " + source);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl, 0);
  if (H5Pset_virtual(dcpl, vsp, ".", source.c_str(), ssp) < 0)  // "." = this very file
    throw DataError(file_.path(), "internal: cannot map view " + view);
  std::string par = parent_of(view);
  if (par != "/") create_group(par);
  Hid ds(H5Dcreate2(fid_, view.c_str(), type, vsp, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw DataError(file_.path(), "cannot create view " + view);
}

void H5Writer::write_scalar(const std::string& p, double v, const Attrs& a) {
  std::string par = parent_of(p);
  if (par != "/") create_group(par);
  Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl, 0);
  Hid ds(H5Dcreate2(fid_, p.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (ds < 0 || H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
    throw DataError(file_.path(), "cannot write dataset " + p);
  put_attrs(ds, a);
}
void H5Writer::write_string(const std::string& p, const std::string& s, const Attrs& a) {
  std::string par = parent_of(p);
  if (par != "/") create_group(par);
  Hid t(fixed_string_type(s.size()), H5Tclose);
  Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(dcpl, 0);
  Hid ds(H5Dcreate2(fid_, p.c_str(), t, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (ds < 0 || H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.empty() ? "" : s.data()) < 0)
    throw DataError(file_.path(), "cannot write dataset " + p);
  put_attrs(ds, a);
}

void H5Writer::link(const std::string& target, const std::string& l) {
  std::string par = parent_of(l);
  if (par != "/") create_group(par);
  if (H5Lcreate_hard(fid_, target.c_str(), fid_, l.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw DataError(file_.path(), "cannot link " + l + " -> " + target);
}

hid_t H5Writer::open_obj(const std::string& obj) {
  if (H5Lexists(fid_, obj.c_str(), H5P_DEFAULT) <= 0 && obj != "/") create_group(obj);
  hid_t o = H5Oopen(fid_, obj.c_str(), H5P_DEFAULT);
  if (o < 0) throw DataError(file_.path(), "cannot open " + obj);
  return o;
}

void H5Writer::attr(const std::string& obj, const std::string& name, const std::string& value) {
  Hid o(open_obj(obj), H5Oclose);
  Hid t(fixed_string_type(value.size()), H5Tclose);
  Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
  Hid at(H5Acreate2(o, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (at < 0 || H5Awrite(at, t, value.data()) < 0) throw DataError(file_.path(), "cannot write attribute " + obj + "@" + name);
}
void H5Writer::attr(const std::string& obj, const std::string& name, const std::vector<std::string>& value) {
  std::size_t len = 1;
  for (auto& s : value) len = std::max(len, s.size());
  std::vector<char> buf(len * value.size(), '\0');
  for (std::size_t i = 0; i < value.size(); ++i) std::memcpy(&buf[i * len], value[i].data(), value[i].size());
  Hid o(open_obj(obj), H5Oclose);
  Hid t(fixed_string_type(len), H5Tclose);
  hsize_t n = value.size();
  Hid sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Hid at(H5Acreate2(o, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (at < 0 || H5Awrite(at, t, buf.data()) < 0) throw DataError(file_.path(), "cannot write attribute " + obj + "@" + name);
}
void H5Writer::attr(const std::string& obj, const std::string& name, const std::vector<std::int32_t>& value) {
  Hid o(open_obj(obj), H5Oclose);
  hsize_t n = value.size();
  Hid sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Hid at(H5Acreate2(o, name.c_str(), H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (at < 0 || H5Awrite(at, H5T_NATIVE_INT32, value.data()) < 0) throw DataError(file_.path(), "cannot write attribute " + obj + "@" + name);
}
void H5Writer::attr(const std::string& obj, const std::string& name, double value) {
  Hid o(open_obj(obj), H5Oclose);
  Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
  Hid at(H5Acreate2(o, name.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (at < 0 || H5Awrite(at, H5T_NATIVE_DOUBLE, &value) < 0) throw DataError(file_.path(), "cannot write attribute " + obj + "@" + name);
}

void H5Writer::attr(const std::string& obj, const std::string& name, std::int32_t value) {
  Hid o(open_obj(obj), H5Oclose);
  Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
  Hid at(H5Acreate2(o, name.c_str(), H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (at < 0 || H5Awrite(at, H5T_NATIVE_INT32, &value) < 0) throw DataError(file_.path(), "cannot write attribute " + obj + "@" + name);
}
void H5Writer::attr_vlen(const std::string& obj, const std::string& name, const std::string& value) {
  Hid o(open_obj(obj), H5Oclose);
  Hid t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  Hid sp(H5Screate(H5S_SCALAR), H5Sclose);
  Hid at(H5Acreate2(o, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* c = value.c_str();
  if (at < 0 || H5Awrite(at, t, &c) < 0) throw DataError(file_.path(), "cannot write attribute " + obj + "@" + name);
}

void H5Writer::commit() {
  if (fid_ >= 0) {
    if (H5Fflush(fid_, H5F_SCOPE_GLOBAL) < 0) throw DataError(file_.path(), "internal: HDF5 flush failed");
    const ssize_t n = H5Fget_file_image(fid_, nullptr, 0);
    std::vector<char> image(n > 0 ? static_cast<std::size_t>(n) : 0);
    if (n <= 0 || H5Fget_file_image(fid_, image.data(), image.size()) != n)
      throw DataError(file_.path(), "internal: cannot get the HDF5 file image");
    H5Pclose(lcpl_); lcpl_ = -1;
    H5Pclose(gcpl_); gcpl_ = -1;
    const herr_t closed = H5Fclose(fid_);
    fid_ = -1;
    if (closed < 0) throw DataError(file_.path(), "internal: HDF5 close failed");
    file_.write(image.data(), image.size());
  }
  file_.commit();
}

// ---------------------------------------------------------------- reader
H5Reader::H5Reader(const std::string& path) : path_(path) {
  {
    std::ifstream is(path, std::ios::binary);
    if (!is) throw DataError(path, std::strerror(errno));
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) throw DataError(path, "not an HDF5 file");
  fid_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fid_ < 0) throw DataError(path, "cannot open HDF5 file (truncated or corrupt?)");
}
H5Reader::~H5Reader() { if (fid_ >= 0) H5Fclose(fid_); }

bool H5Reader::exists(const std::string& p) const {
  if (p == "/") return true;
  // check each component so a missing intermediate group is not an HDF5 error
  std::size_t pos = 1;
  while (true) {
    auto k = p.find('/', pos);
    std::string part = p.substr(0, k);
    if (H5Lexists(fid_, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (k == std::string::npos) return true;
    pos = k + 1;
  }
}

void H5Reader::require(const std::string& p) const {
  if (!exists(p)) throw DataError(path_, "missing " + p);
}

Shape H5Reader::shape(const std::string& p) const {
  require(p);
  Hid ds(H5Dopen2(fid_, p.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw DataError(path_, p + " is not a dataset");
  Hid sp(H5Dget_space(ds), H5Sclose);
  int nd = H5Sget_simple_extent_ndims(sp);
  if (nd < 0) throw DataError(path_, "cannot read shape of " + p);
  Shape s(static_cast<std::size_t>(nd));
  H5Sget_simple_extent_dims(sp, s.data(), nullptr);
  return s;
}

namespace {
// Reads the whole dataset, or rows [first, first + count) of its first axis when count >= 0.
template <class T>
std::vector<T> read_any(hid_t fid, const std::string& file, const std::string& p, hid_t mem, Shape* shape_out,
                        hsize_t first = 0, long long count = -1) {
  Hid ds(H5Dopen2(fid, p.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw DataError(file, p + " is not a dataset");
  Hid sp(H5Dget_space(ds), H5Sclose);
  int nd = H5Sget_simple_extent_ndims(sp);
  Shape s(static_cast<std::size_t>(std::max(nd, 0)));
  if (nd > 0) H5Sget_simple_extent_dims(sp, s.data(), nullptr);
  Hid ft(H5Dget_type(ds), H5Tclose);
  H5T_class_t cls = H5Tget_class(ft);
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw DataError(file, p + " is not numeric");
  // A corrupt (or hostile) header can declare any shape: the element count must not overflow,
  // and no dataset decodes to more than deflate's maximum ratio (1032:1) of the bytes it stores,
  // so a larger claim is refused before anything is allocated. The bound is on the FILE type's
  // bytes (what deflate restores), not the memory type's: a 4-byte integer field read as 8-byte
  // values (the winding numbers of 10,816-disk voids, nearly all 0) compresses ~800:1, which is
  // legitimate, but counts ~1,600:1 in 8-byte values.
  hsize_t n = 1;
  for (auto d : s) {
    if (d != 0 && n > std::numeric_limits<hsize_t>::max() / sizeof(T) / d)
      throw DataError(file, p + " declares an impossible shape (corrupt?)");
    n *= d;
  }
  const hsize_t stored = H5Dget_storage_size(ds);
  const hsize_t file_bytes = std::max<hsize_t>(H5Tget_size(ft), 1);
  if (n > std::numeric_limits<hsize_t>::max() / file_bytes || n * file_bytes > 1032 * stored + (hsize_t(1) << 20))
    throw DataError(file, p + " declares " + std::to_string(n) + " values but stores " + std::to_string(stored) +
                                   " bytes (truncated or corrupt?)");
  Shape sel = s;
  if (count >= 0) {
    if (s.empty() || first + static_cast<hsize_t>(count) > s[0])
      throw DataError(file, p + ": rows " + std::to_string(first) + ".." + std::to_string(first + count) + " out of range");
    sel[0] = static_cast<hsize_t>(count);
    n = 1;
    for (auto d : sel) n *= d;
  }
  std::vector<T> v(n);
  if (n > 0) {
    herr_t rc;
    if (count >= 0) {
      Shape start(s.size(), 0);
      start[0] = first;
      Hid fsp(H5Dget_space(ds), H5Sclose);
      H5Sselect_hyperslab(fsp, H5S_SELECT_SET, start.data(), nullptr, sel.data(), nullptr);
      Hid msp(H5Screate_simple(static_cast<int>(sel.size()), sel.data(), nullptr), H5Sclose);
      rc = H5Dread(ds, mem, msp, fsp, H5P_DEFAULT, v.data());
    } else {
      rc = H5Dread(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    }
    if (rc < 0) throw DataError(file, "cannot read " + p + " (truncated or corrupt?)");
  }
  if (shape_out) *shape_out = s;
  return v;
}
}  // namespace

std::vector<double> H5Reader::read_double(const std::string& p, Shape* s) const {
  require(p);
  return read_any<double>(fid_, path_, p, H5T_NATIVE_DOUBLE, s);
}
std::vector<std::int64_t> H5Reader::read_int64(const std::string& p, Shape* s) const {
  require(p);
  return read_any<std::int64_t>(fid_, path_, p, H5T_NATIVE_INT64, s);
}

std::vector<double> H5Reader::read_double_rows(const std::string& p, hsize_t first, hsize_t count, Shape* s) const {
  require(p);
  return read_any<double>(fid_, path_, p, H5T_NATIVE_DOUBLE, s, first, static_cast<long long>(count));
}
std::vector<std::int64_t> H5Reader::read_int64_rows(const std::string& p, hsize_t first, hsize_t count, Shape* s) const {
  require(p);
  return read_any<std::int64_t>(fid_, path_, p, H5T_NATIVE_INT64, s, first, static_cast<long long>(count));
}

std::string H5Reader::read_string(const std::string& p) const {
  require(p);
  Hid ds(H5Dopen2(fid_, p.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw DataError(path_, p + " is not a dataset");
  Hid ft(H5Dget_type(ds), H5Tclose);
  if (H5Tget_class(ft) != H5T_STRING) throw DataError(path_, p + " is not a string");
  {  // the reads below fill ONE string: an array of strings would overrun the buffer
    Hid sp(H5Dget_space(ds), H5Sclose);
    if (H5Sget_simple_extent_npoints(sp) != 1) throw DataError(path_, p + " is not a single string");
  }
  if (H5Tis_variable_str(ft) > 0) {
    char* s = nullptr;
    Hid mt(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mt, H5T_VARIABLE);
    if (H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &s) < 0) throw DataError(path_, "cannot read " + p);
    std::string out = s ? s : "";
    free(s);
    return out;
  }
  std::size_t n = H5Tget_size(ft);
  std::string buf(n, '\0');
  if (H5Dread(ds, ft, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) throw DataError(path_, "cannot read " + p);
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

bool H5Reader::has_attr(const std::string& obj, const std::string& name) const {
  if (!exists(obj)) return false;
  return H5Aexists_by_name(fid_, obj.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::string H5Reader::attr_string(const std::string& obj, const std::string& name) const {
  if (!has_attr(obj, name)) throw DataError(path_, "missing attribute " + obj + "@" + name);
  Hid at(H5Aopen_by_name(fid_, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Hid ft(H5Aget_type(at), H5Tclose);
  if (H5Tget_class(ft) != H5T_STRING) throw DataError(path_, obj + "@" + name + " is not a string");
  {  // one string only (see read_string)
    Hid sp(H5Aget_space(at), H5Sclose);
    if (H5Sget_simple_extent_npoints(sp) != 1) throw DataError(path_, obj + "@" + name + " is not a single string");
  }
  if (H5Tis_variable_str(ft) > 0) {
    char* s = nullptr;
    if (H5Aread(at, ft, &s) < 0) throw DataError(path_, "cannot read " + obj + "@" + name);
    std::string out = s ? s : "";
    free(s);
    return out;
  }
  std::size_t n = H5Tget_size(ft);
  std::string buf(n, '\0');
  if (H5Aread(at, ft, buf.data()) < 0) throw DataError(path_, "cannot read " + obj + "@" + name);
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

std::vector<std::int64_t> H5Reader::attr_ints(const std::string& obj, const std::string& name) const {
  if (!has_attr(obj, name)) throw DataError(path_, "missing attribute " + obj + "@" + name);
  Hid at(H5Aopen_by_name(fid_, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Hid ft(H5Aget_type(at), H5Tclose);
  if (H5Tget_class(ft) != H5T_INTEGER) throw DataError(path_, obj + "@" + name + " is not integer");
  Hid sp(H5Aget_space(at), H5Sclose);
  hssize_t n = H5Sget_simple_extent_npoints(sp);
  std::vector<std::int64_t> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (n > 0 && H5Aread(at, H5T_NATIVE_INT64, v.data()) < 0) throw DataError(path_, "cannot read " + obj + "@" + name);
  return v;
}

std::vector<std::string> H5Reader::list(const std::string& group) const {
  require(group);
  Hid g(H5Gopen2(fid_, group.c_str(), H5P_DEFAULT), H5Gclose);
  if (g < 0) throw DataError(path_, group + " is not a group");
  std::vector<std::string> names;
  H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr,
             [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
               static_cast<std::vector<std::string>*>(op)->push_back(name);
               return 0;
             },
             &names);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace gran::io

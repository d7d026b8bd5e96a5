// Small RAII layer over the HDF5 C API (the C++ API throws non-std exceptions; style.md).
// Every failure becomes gran::DataError("file: what"), HDF5's own error stack is silenced.
//
// H5Writer writes a NEW file atomically (tmp + rename on commit()), with object timestamps off so
// identical runs give identical bytes; groups along a dataset path are created on demand; arrays
// of more than 4096 elements are chunked along the first axis with shuffle + deflate. Time series
// (write_rows) have an unlimited first axis and a chunk of a given number of rows.
// H5Reader opens an existing file read-only and checks every path it is asked for.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"

namespace gran::io {

using Shape = std::vector<hsize_t>;

// Attributes that every quantity dataset carries (data-model.md).
struct Attrs {
  std::string unit;           // H5MD unit string (units module), e.g. "p0 d_s", "1" dimensionless
  std::string normalisation;  // e.g. "f_n / (p d_mean)"; empty = none
  std::string description;
};

class H5Writer {
 public:
  explicit H5Writer(const std::string& path);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  const std::string& path() const { return file_.path(); }

  void create_group(const std::string& path);
  void write(const std::string& path, const std::vector<double>& v, const Shape& shape = {}, const Attrs& a = {});
  void write(const std::string& path, const std::vector<std::int64_t>& v, const Shape& shape = {}, const Attrs& a = {});
  void write(const std::string& path, const std::vector<std::int32_t>& v, const Shape& shape = {}, const Attrs& a = {});
  void write_string(const std::string& path, const std::string& s, const Attrs& a = {});
  void write_scalar(const std::string& path, double v, const Attrs& a = {});
  // Appendable time series (H5MD time-dependent `value`, CSR rows): first axis unlimited, chunks of
  // `rows_per_chunk` rows (one frame per chunk: reading a frame decompresses that frame only).
  void write_rows(const std::string& path, const std::vector<double>& v, const Shape& shape, hsize_t rows_per_chunk, const Attrs& a = {});
  void write_rows(const std::string& path, const std::vector<std::int64_t>& v, const Shape& shape, hsize_t rows_per_chunk, const Attrs& a = {});
  void write_rows(const std::string& path, const std::vector<std::int32_t>& v, const Shape& shape, hsize_t rows_per_chunk, const Attrs& a = {});
  // Virtual dataset `view` = row `k` (first axis) of the dataset `source` of this file, for readers
  // that take whole datasets only (XDMF 3): no data is copied.
  void write_row_view(const std::string& source, hsize_t k, const std::string& view);
  // Hard link `link` -> existing object `target` (H5MD: step/time shared by a frame's elements).
  void link(const std::string& target, const std::string& link);

  void attr(const std::string& obj, const std::string& name, const std::string& value);
  void attr(const std::string& obj, const std::string& name, const std::vector<std::string>& value);
  void attr(const std::string& obj, const std::string& name, const std::vector<std::int32_t>& value);
  void attr(const std::string& obj, const std::string& name, double value);
  void attr(const std::string& obj, const std::string& name, std::int32_t value);  // scalar integer
  // variable-length string (H5MD units module: `system`, `unit`)
  void attr_vlen(const std::string& obj, const std::string& name, const std::string& value);

  void commit();  // flush, close and rename into place

 private:
  void write_raw(const std::string& path, hid_t mem_type, hid_t file_type, const void* data,
                 std::size_t n, const Shape& shape, const Attrs& a, hsize_t rows_per_chunk = 0);
  void put_attrs(hid_t obj, const Attrs& a);
  hid_t open_obj(const std::string& obj);
  AtomicFile file_;
  hid_t fid_ = -1;
  hid_t lcpl_ = -1, gcpl_ = -1;
};

class H5Reader {
 public:
  explicit H5Reader(const std::string& path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  const std::string& path() const { return path_; }
  bool exists(const std::string& path) const;  // group or dataset
  Shape shape(const std::string& path) const;
  std::vector<double> read_double(const std::string& path, Shape* shape = nullptr) const;
  std::vector<std::int64_t> read_int64(const std::string& path, Shape* shape = nullptr) const;
  // Rows [first, first + count) of the first axis only (a hyperslab: only their chunks are read);
  // `shape` receives the whole dataset's shape.
  std::vector<double> read_double_rows(const std::string& path, hsize_t first, hsize_t count, Shape* shape = nullptr) const;
  std::vector<std::int64_t> read_int64_rows(const std::string& path, hsize_t first, hsize_t count, Shape* shape = nullptr) const;
  std::string read_string(const std::string& path) const;
  bool has_attr(const std::string& obj, const std::string& name) const;
  std::string attr_string(const std::string& obj, const std::string& name) const;
  std::vector<std::int64_t> attr_ints(const std::string& obj, const std::string& name) const;
  std::vector<std::string> list(const std::string& group) const;  // member names, sorted

  // Throws DataError naming the file and path when `path` is missing.
  void require(const std::string& path) const;

 private:
  std::string path_;
  hid_t fid_ = -1;
};

// True if the file starts with the HDF5 signature (false for missing/unreadable files).
bool is_hdf5(const std::string& path);
// HDF5 library version "1.10.8".
std::string hdf5_version();

}  // namespace gran::io

// Shared pieces of the fuzz targets (tests/fuzz/README.md): a scratch folder per process, and
// a structure-aware mutator of HDF5 files.
//
// The HDF5 targets do not hand raw bytes to libhdf5 (its own decoder is not what we test, and
// a random byte string is never an HDF5 file). The fuzz input is an edit script applied to a
// valid seed file written by our own writers: each 12-byte record picks an object of the file
// (every link, in the order of H5Lvisit, plus the root group) and does one of: set one element
// (raw 8 bytes or a value from a table of hard cases: 0, -1, NaN, inf, 2^31, 2^63...), resize
// the first dimension, delete the object, change the rank, change the type (int <-> float <->
// string), edit an attribute, replace a string (dataset or attribute) by the rest of the input,
// or flip a byte of the file itself. The reader under test then opens the result.
#pragma once
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace fuzz {

inline const std::string& scratch() {
  static const std::string dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string t = std::string(base && *base ? base : "/tmp") + "/gran-fuzz-XXXXXX";
    std::vector<char> b(t.begin(), t.end());
    b.push_back('\0');
    if (!mkdtemp(b.data())) std::abort();
    static std::string keep(b.data());
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return keep;
  }();
  return dir;
}

inline std::string scratch_path(const std::string& name) { return scratch() + "/" + name; }

inline void write_bytes(const std::string& path, const void* data, std::size_t n) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}

inline std::vector<char> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

namespace detail {

inline herr_t collect_link(hid_t, const char* name, const H5L_info_t* info, void* op) {
  if (info->type == H5L_TYPE_HARD) static_cast<std::vector<std::string>*>(op)->push_back(std::string("/") + name);
  return 0;
}

inline herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* op) {
  static_cast<std::vector<std::string>*>(op)->push_back(name);
  return 0;
}

// Hard cases for numbers read as counts, offsets, indices, flags or physical values.
inline double special(unsigned k) {
  const double inf = std::numeric_limits<double>::infinity();
  const double table[] = {0,     -1,    1,      2,     NAN,    inf,    -inf,  1e308, -1e308, 4294967296.0,
                          2147483647.0, 2147483648.0, -2147483649.0, 9.3e18, -9.3e18, 1e-320, 0.5, 3, 1e6, 65536};
  return table[k % (sizeof table / sizeof table[0])];
}

inline std::int64_t special_int(unsigned k) {
  const std::int64_t table[] = {0, -1, 1, 2, 3, 7, 1000, 65536, 2147483647, -2147483648LL, 4294967296LL,
                                std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min(),
                                1LL << 40, -2};
  return table[k % (sizeof table / sizeof table[0])];
}

// Replace dataset `p` by one of file type `ft`, dimensions `dims` (rank 0 = scalar), data `buf`
// of memory type `mt` (attributes and hard links to the old object are not carried over).
inline void recreate(hid_t fid, const std::string& p, hid_t ft, const std::vector<hsize_t>& dims, hid_t mt,
                     const void* buf) {
  H5Ldelete(fid, p.c_str(), H5P_DEFAULT);
  hid_t sp = dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t d = H5Dcreate2(fid, p.c_str(), ft, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (d >= 0) {
    H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    H5Dclose(d);
  }
  H5Sclose(sp);
}

inline hid_t fixed_string(std::size_t n) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, n > 0 ? n : 1);
  return t;
}

inline void set_string_attr(hid_t obj, const char* name, const std::string& s, bool array) {
  H5Adelete(obj, name);
  hid_t t = fixed_string(s.size());
  const hsize_t two = 2;
  hid_t sp = array ? H5Screate_simple(1, &two, nullptr) : H5Screate(H5S_SCALAR);
  std::string buf = array ? s + s : s;  // an array attribute of two strings (a reader expecting one)
  if (buf.empty()) buf.push_back('\0');
  hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  if (a >= 0) {
    H5Awrite(a, t, buf.data());
    H5Aclose(a);
  }
  H5Sclose(sp);
  H5Tclose(t);
}

inline void edit_attribute(hid_t obj, unsigned pick, unsigned op, const std::uint8_t* v) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &names);
  if (names.empty()) return;
  const std::string name = names[pick % names.size()];
  hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  if (a < 0) return;
  hid_t ft = H5Aget_type(a);
  const H5T_class_t cls = H5Tget_class(ft);
  hid_t sp = H5Aget_space(a);
  const hssize_t n = H5Sget_simple_extent_npoints(sp);
  H5Sclose(sp);
  if (cls == H5T_INTEGER && n > 0 && op % 3 != 2) {
    std::vector<std::int64_t> x(static_cast<std::size_t>(n));
    H5Aread(a, H5T_NATIVE_INT64, x.data());
    std::int64_t val;
    std::memcpy(&val, v, 8);
    x[static_cast<std::size_t>(val & 0xff) % x.size()] = (op % 3 == 0) ? special_int(v[1]) : val;
    H5Awrite(a, H5T_NATIVE_INT64, x.data());
    H5Tclose(ft);
    H5Aclose(a);
    return;
  }
  H5Tclose(ft);
  H5Aclose(a);
  // strings (and the third integer case): a short replacement, or the same text as an array
  const char* words[] = {"", "voids/1", "micro/1", "granular", "{}", "[]", "null", "{\"a\":", "[[\"x\"]]",
                         "{\"particles/stress\": 1}", "{\"x\": [\"particles/nothing\"]}"};
  set_string_attr(obj, name.c_str(), words[v[0] % (sizeof words / sizeof words[0])], op % 2 == 1);
}

}  // namespace detail

// Applies the edit script `data` to the HDF5 file at `path` (see the header comment).
inline void mutate_h5(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::size_t at = 0;
  for (int edit = 0; edit < 8 && at + 12 <= size; ++edit, at += 12) {
    const std::uint8_t* r = data + at;
    const unsigned op = r[0] % 9;
    if (op == 8) {  // flip a byte of the file itself (libhdf5's metadata checksums catch most)
      std::vector<char> b = read_bytes(path);
      if (b.empty()) return;
      std::uint32_t pos;
      std::memcpy(&pos, r + 4, 4);
      b[pos % b.size()] ^= static_cast<char>(r[3] ? r[3] : 1);
      write_bytes(path, b.data(), b.size());
      continue;
    }
    hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (fid < 0) return;
    std::vector<std::string> objs{"/"};
    H5Lvisit(fid, H5_INDEX_NAME, H5_ITER_INC, detail::collect_link, &objs);
    const std::string p = objs[(r[1] | (r[2] << 8)) % objs.size()];
    const std::uint8_t* v = r + 4;
    hid_t o = H5Oopen(fid, p.c_str(), H5P_DEFAULT);
    const bool is_dataset = o >= 0 && H5Iget_type(o) == H5I_DATASET;
    if (o >= 0 && (!is_dataset || op == 6)) {
      detail::edit_attribute(o, r[3], op, v);
      H5Oclose(o);
      H5Fclose(fid);
      continue;
    }
    if (!is_dataset) {
      if (o >= 0) H5Oclose(o);
      H5Fclose(fid);
      continue;
    }
    hid_t ft = H5Dget_type(o);
    const H5T_class_t cls = H5Tget_class(ft);
    hid_t sp = H5Dget_space(o);
    const int rank = std::max(0, H5Sget_simple_extent_ndims(sp));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
    H5Sclose(sp);
    hsize_t n = 1;
    for (hsize_t d : dims) n *= d;
    H5Oclose(o);
    if (op == 3) {
      H5Ldelete(fid, p.c_str(), H5P_DEFAULT);
    } else if (cls == H5T_STRING || op == 7) {
      // replace the text by the rest of the input, as a fixed-length scalar (or, for r[3] odd,
      // a [2] array of it: readers expect one string)
      const std::string s(reinterpret_cast<const char*>(r + 4), size - at - 4);
      const std::size_t count = (r[3] & 1) ? 2 : 1;
      std::string buf;
      for (std::size_t k = 0; k < count; ++k) buf += s.empty() ? std::string(1, '\0') : s;
      hid_t t = detail::fixed_string(s.size());
      detail::recreate(fid, p, t, count == 2 ? std::vector<hsize_t>{2} : std::vector<hsize_t>{}, t, buf.data());
      H5Tclose(t);
      H5Tclose(ft);
      H5Fclose(fid);
      return;  // the payload used up the input
    } else if (n <= (1u << 22)) {
      std::vector<double> x(n);
      if (n > 0) {
        hid_t d = H5Dopen2(fid, p.c_str(), H5P_DEFAULT);
        H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
        H5Dclose(d);
      }
      std::vector<hsize_t> nd = dims;
      hid_t nft = H5Tcopy(ft);
      if (op <= 1 && n > 0) {
        std::uint32_t k;
        std::memcpy(&k, v, 4);
        double val;
        if (op == 0) {
          val = cls == H5T_INTEGER ? static_cast<double>(detail::special_int(r[3])) : detail::special(r[3]);
        } else {
          std::int64_t iv;
          std::memcpy(&iv, v, 8);
          std::memcpy(&val, v, 8);
          if (cls == H5T_INTEGER) val = static_cast<double>(iv >> (r[3] % 48));
        }
        x[k % n] = val;
      } else if (op == 2 && rank > 0) {
        const hsize_t d0 = dims[0];
        const hsize_t choices[] = {0, d0 ? d0 - 1 : 0, d0 + 1, 2 * d0, 1, d0 > 2 ? d0 - 2 : 0, d0 + 7, d0 / 2};
        nd[0] = choices[r[3] % 8];
        const hsize_t row = d0 ? n / d0 : 1;
        std::vector<double> y(nd[0] * row, x.empty() ? 0.0 : x.back());
        for (std::size_t k = 0; k < std::min<std::size_t>(y.size(), x.size()); ++k) y[k] = x[k];
        x.swap(y);
      } else if (op == 4) {
        if (r[3] % 3 == 0) nd = {n};
        else if (r[3] % 3 == 1) nd.push_back(1);
        else nd = {};  // scalar: keep one element
        if (nd.empty()) x.resize(1, 0.0);
      } else if (op == 5) {
        H5Tclose(nft);
        nft = H5Tcopy(cls == H5T_INTEGER ? H5T_IEEE_F64LE : H5T_STD_I32LE);
      }
      if (x.empty()) x.push_back(0);  // a valid buffer for empty writes
      detail::recreate(fid, p, nft, nd, H5T_NATIVE_DOUBLE, x.data());
      H5Tclose(nft);
    }
    H5Tclose(ft);
    H5Fclose(fid);
  }
}

}  // namespace fuzz

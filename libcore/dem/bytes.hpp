// Byte buffers for exact restart (DemSystem::serialize, BiaxialRun checkpoints): trivially
// copyable values and vectors in native byte order, length-prefixed vectors, and reads that
// throw std::runtime_error("checkpoint truncated") instead of running past the buffer.
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace gran::dem::bytes {

template <class T>
void put(std::vector<char>& o, const T& v) {
  const char* p = reinterpret_cast<const char*>(&v);
  o.insert(o.end(), p, p + sizeof(T));
}
template <class T>
void put_vec(std::vector<char>& o, const std::vector<T>& v) {
  put<std::uint64_t>(o, v.size());
  const char* p = reinterpret_cast<const char*>(v.data());
  o.insert(o.end(), p, p + sizeof(T) * v.size());
}
template <class T>
void get(const std::vector<char>& b, std::size_t& off, T& v) {
  if (off + sizeof(T) > b.size()) throw std::runtime_error("checkpoint truncated");
  std::memcpy(static_cast<void*>(&v), b.data() + off, sizeof(T));
  off += sizeof(T);
}
template <class T>
void get_vec(const std::vector<char>& b, std::size_t& off, std::vector<T>& v) {
  std::uint64_t n = 0;
  get(b, off, n);
  if (n > (b.size() - off) / std::max<std::size_t>(1, sizeof(T))) throw std::runtime_error("checkpoint truncated");
  v.resize(n);
  if (n > 0)  // an empty vector's data() may be null, and memcpy from/to null is undefined
    std::memcpy(static_cast<void*>(v.data()), b.data() + off, sizeof(T) * n);
  off += sizeof(T) * n;
}

}  // namespace gran::dem::bytes

// Checks of what a file reader takes from the file before it uses it as an index: CSR offsets
// (frame k owns rows offset[k] .. offset[k+1]) and integer fields that must fit an int. A reader
// that trusts a corrupt offset reads outside its arrays; these turn that into a DataError.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "base/errors.hpp"

namespace gran::io {

// offsets: T+1 entries, offsets[0] = 0, non-decreasing, offsets[T] = rows (the length of every
// array the offsets index, in rows). `what` names the dataset in the message.
template <class Int>
void check_offsets(const std::string& file, const std::string& what, const std::vector<Int>& offsets,
                   std::size_t frames, std::size_t rows) {
  if (offsets.size() != frames + 1 || offsets.empty())
    throw DataError(file, what + ": " + std::to_string(offsets.size()) + " offsets for " + std::to_string(frames) +
                                   " frames (expected frames + 1)");
  if (offsets[0] != 0) throw DataError(file, what + " does not start at 0");
  for (std::size_t k = 0; k < frames; ++k)
    if (offsets[k + 1] < offsets[k]) throw DataError(file, what + " decreases at frame " + std::to_string(k));
  if (static_cast<std::uint64_t>(offsets[frames]) != rows)  // (offsets[frames] >= offsets[0] = 0 here)
    throw DataError(file, what + " ends at " + std::to_string(offsets[frames]) + ", the data have " +
                                   std::to_string(rows) + " rows");
}

// An integer read as int64 that the reader stores as an int (indices, counts, flags).
inline int to_int(const std::string& file, const std::string& what, std::int64_t v) {
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw DataError(file, what + " = " + std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

}  // namespace gran::io

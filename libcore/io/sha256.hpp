// SHA-256 (FIPS 180-4) of a file or a byte string, as lowercase hex. Used for input checksums in
// provenance; tested against the FIPS example vectors.
#pragma once
#include <cstdint>
#include <string>

namespace gran::io {
std::string sha256_hex(const std::string& bytes);
// Streams the file; throws DataError if unreadable. Also returns its size in *size.
std::string sha256_file(const std::string& path, std::uint64_t* size = nullptr);
}  // namespace gran::io

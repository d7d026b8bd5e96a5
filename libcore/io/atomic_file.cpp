#include "io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "cli/errors.hpp"

namespace gran::io {
namespace {
// Fixed table so the signal handler can walk it without allocating or locking.
constexpr int kSlots = 64;
constexpr int kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<bool> g_used[kSlots];

int register_tmp(const std::string& p) {
  if (p.size() + 1 > static_cast<std::size_t>(kPathMax)) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_paths[i], p.c_str(), p.size() + 1);
      return i;
    }
  }
  return -1;
}
void unregister_tmp(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}
}  // namespace

void remove_registered_temporaries() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_paths[i]);
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw cli::DataError("output path is empty");
  tmp_ = path_ + ".tmp." + std::to_string(::getpid());
  slot_ = register_tmp(tmp_);
}

AtomicFile::~AtomicFile() {
  if (!done_) abandon();
}

void AtomicFile::commit() {
  if (done_) return;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::string why = std::strerror(errno);
    abandon();
    throw cli::DataError(path_, "cannot write: " + why);
  }
  unregister_tmp(slot_);
  done_ = true;
}

void AtomicFile::abandon() {
  ::unlink(tmp_.c_str());
  unregister_tmp(slot_);
  done_ = true;
}

void write_text_atomic(const std::string& path, const std::string& content) {
  if (path == "-") {
    std::cout << content;
    std::cout.flush();
    if (!std::cout) throw cli::DataError("stdout", "write failed");
    return;
  }
  AtomicFile f(path);
  {
    std::ofstream os(f.tmp_path(), std::ios::binary | std::ios::trunc);
    if (!os) throw cli::DataError(path, std::string("cannot open for writing: ") + std::strerror(errno));
    os << content;
    os.flush();
    if (!os) throw cli::DataError(path, "write failed (disk full?)");
  }
  f.commit();
}

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  std::ifstream is(path, std::ios::binary);
  if (!is) throw cli::DataError(path, std::strerror(errno));
  std::string s((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  if (is.bad()) throw cli::DataError(path, "read error");
  return s;
}

}  // namespace gran::io

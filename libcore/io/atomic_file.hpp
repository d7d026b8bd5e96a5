// Atomic outputs (style.md "Writes are atomic"): a file is written under `<path>.tmp.<pid>` and
// renamed onto `path` only on commit(); destruction without commit removes the temporary, and a
// SIGINT/SIGTERM/SIGHUP arriving meanwhile removes it too (signal-safe registry), so no half
// file is ever left under the final name and an existing file is never lost.
#pragma once
#include <string>

namespace gran::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& tmp_path() const { return tmp_; }
  void commit();  // rename tmp -> path (throws DataError on failure)
  void abandon(); // remove tmp now

 private:
  std::string path_, tmp_;
  int slot_ = -1;
  bool done_ = false;
};

// Write a whole text file atomically ("-" writes to stdout).
void write_text_atomic(const std::string& path, const std::string& content);

// Remove every registered temporary (async-signal-safe; called by the runner's signal handler).
void remove_registered_temporaries() noexcept;

// Read a whole file; throws DataError(path, reason) if it cannot be read ("-" reads stdin).
std::string read_text(const std::string& path);

}  // namespace gran::io

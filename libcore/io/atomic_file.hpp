// Outputs that never destroy anything (style.md "Writes are atomic").
//
// Where a path goes (resolve_output):
//   - a regular file, or a name that does not exist yet: written under `<file>.tmp.<pid>` in the
//     same directory and renamed onto it on commit (no half file, an old file kept on failure);
//   - a symlink: its final target is written that way, in the target's directory (the link stays);
//   - a FIFO, character device or socket, also behind links (/dev/stdout -> /proc/self/fd/1 ->
//     pipe): written through directly on commit (never renamed onto: as root a rename would
//     replace the device), from a temporary in $TMPDIR;
//   - "-": standard output, on commit.
// Contents always go to a temporary regular file first; write errors are reported as
// DataError("file: disk full") / ("file: cannot write: <reason>"); commit() fsyncs before renaming.
//
// Several outputs of one run commit all or none: paths passed to defer_commit() are only put in
// place by commit_deferred(), which runs when every output is prepared (the runner calls it once
// the tool succeeded; a failure abandons them all). Signals are blocked while they are renamed.
// A SIGINT/SIGTERM/SIGHUP removes every temporary and lock (signal-safe registry).
//
// Leftover `<file>.tmp.<pid>` of killed runs are removed when that file is next written, when the
// pid is no longer alive. OutputLock holds `<file>.lock` (flock: released by the kernel when a
// process dies, so a stale lock never blocks) for the run, so a second writer of the same output
// is refused.
#pragma once
#include <sys/types.h>

#include <string>

namespace gran::io {

struct OutputTarget {
  enum Kind { kFile, kDirect, kStream };
  Kind kind = kFile;
  std::string given;   // the path as given
  std::string target;  // kFile: the regular file really written (symlinks resolved); kDirect: the
                       // special file; kStream: "-"
};
// Throws DataError for a directory or a symlink loop.
OutputTarget resolve_output(const std::string& path);

// Identity of a file for "same file" checks: device + inode when it exists, else its absolute
// normalised path (a file not yet created). Follows symlinks.
struct FileId {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string path;  // absolute, for files that do not exist
  bool operator==(const FileId& o) const;
};
FileId file_id(const std::string& path);

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& tmp_path() const { return tmp_; }
  OutputTarget::Kind kind() const { return target_.kind; }
  // Append bytes to the temporary (errors -> DataError naming path(); ENOSPC -> "disk full").
  void write(const char* data, std::size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  void commit();   // put in place now, or at commit_deferred() if the path is deferred
  void abandon();  // remove the temporary now

 private:
  void close_fd();
  std::string path_, tmp_;
  OutputTarget target_;
  int fd_ = -1;
  int slot_ = -1;
  bool done_ = false;
};

// Write a whole file through an AtomicFile ("-" = standard output).
void write_text_atomic(const std::string& path, const std::string& content);

// Commit of `path` waits for commit_deferred() (one run's outputs, all or none).
void defer_commit(const std::string& path);
// Put every prepared deferred output in place (signals blocked meanwhile); throws DataError on the
// first failure, removing the temporaries not yet in place.
void commit_deferred();
// Remove the temporaries of every deferred output and forget them.
void abandon_deferred();

// `<file>.lock` of a regular-file output held for the lifetime of this object. Throws DataError
// if another live process holds it, or if the lock cannot be created (e.g. missing directory).
class OutputLock {
 public:
  explicit OutputLock(const std::string& output);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::string lock_;
  int fd_ = -1;
  int slot_ = -1;
};

// Remove leftover `<target>.tmp.<pid>` files whose pid is not alive (returns how many).
int remove_stale_temporaries(const std::string& target);

// Remove every registered temporary and lock (async-signal-safe; the runner's signal handler).
void remove_registered_temporaries() noexcept;

// Read a whole file; throws DataError(path, reason) if it cannot be read ("-" reads stdin).
std::string read_text(const std::string& path);

// "disk full" for ENOSPC/EDQUOT, strerror otherwise.
std::string write_error_text(int err);

}  // namespace gran::io

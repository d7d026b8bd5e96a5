#include "io/atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>
#include <sstream>
#include <vector>

#include "base/errors.hpp"

namespace gran::io {
namespace {

// Fixed table of temporaries and locks so the signal handler can walk it without allocating.
constexpr int kSlots = 256;
constexpr int kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<bool> g_used[kSlots];

int register_path(const std::string& p) {
  if (p.size() + 1 > static_cast<std::size_t>(kPathMax)) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_paths[i], p.c_str(), p.size() + 1);
      return i;
    }
  }
  return -1;  // table full: still written correctly, only not removed by a signal
}
void unregister_path(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

std::string dir_of(const std::string& p) {
  auto k = p.rfind('/');
  if (k == std::string::npos) return ".";
  return k == 0 ? "/" : p.substr(0, k);
}
std::string base_of(const std::string& p) {
  auto k = p.rfind('/');
  return k == std::string::npos ? p : p.substr(k + 1);
}

// Write all of [data, data+n) to fd; false with errno set on failure.
bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// Copy file `from` into the open descriptor `to` (direct and stream outputs).
void copy_into(const std::string& from, int to, const std::string& name) {
  int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) throw DataError(name, std::string("cannot write: ") + std::strerror(errno));
  std::vector<char> buf(1 << 16);
  while (true) {
    ssize_t r = ::read(in, buf.data(), buf.size());
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      int e = errno;
      ::close(in);
      throw DataError(name, std::string("cannot write: ") + std::strerror(e));
    }
    if (r == 0) break;
    if (!write_all(to, buf.data(), static_cast<std::size_t>(r))) {
      int e = errno;
      ::close(in);
      throw DataError(name, write_error_text(e));
    }
  }
  ::close(in);
}

// An output whose temporary is complete and waits for commit_deferred().
struct Pending {
  std::string given, tmp;
  OutputTarget target;
  int slot;
};
std::set<std::string> g_deferred;
std::vector<Pending> g_pending;

// Put one complete temporary in place (rename, or copy through for special files and stdout).
void finalize(const std::string& given, const std::string& tmp, const OutputTarget& t, int slot) {
  auto fail = [&](const std::string& why) {
    ::unlink(tmp.c_str());
    unregister_path(slot);
    throw DataError(given, why);
  };
  if (t.kind == OutputTarget::kFile) {
    if (std::rename(tmp.c_str(), t.target.c_str()) != 0) fail(std::string("cannot write: ") + std::strerror(errno));
  } else if (t.kind == OutputTarget::kDirect) {
    int fd = ::open(t.target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);  // never O_CREAT: it exists
    if (fd < 0) fail(std::string("cannot write: ") + std::strerror(errno));
    try {
      copy_into(tmp, fd, given);
    } catch (...) {
      ::close(fd);
      ::unlink(tmp.c_str());
      unregister_path(slot);
      throw;
    }
    if (::close(fd) != 0 && errno != EINTR) fail(write_error_text(errno));
    ::unlink(tmp.c_str());
  } else {
    std::cout.flush();
    if (!std::cout) fail("stdout: write error");
    try {
      copy_into(tmp, 1, "stdout");
    } catch (...) {
      ::unlink(tmp.c_str());
      unregister_path(slot);
      throw;
    }
    ::unlink(tmp.c_str());
  }
  unregister_path(slot);
}

}  // namespace

std::string write_error_text(int err) {
  if (err == ENOSPC
#ifdef EDQUOT
      || err == EDQUOT
#endif
  )
    return "disk full";
  return std::string("cannot write: ") + std::strerror(err);
}

OutputTarget resolve_output(const std::string& path) {
  if (path.empty()) throw DataError("output path is empty");
  OutputTarget t;
  t.given = path;
  if (path == "-") {
    t.kind = OutputTarget::kStream;
    t.target = "-";
    return t;
  }
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {  // what the path finally names (the kernel follows links,
                                         // also /proc/self/fd/N of a pipe, e.g. /dev/stdout)
    if (S_ISDIR(st.st_mode)) throw DataError(path, "is a directory");
    if (!S_ISREG(st.st_mode)) {
      t.kind = OutputTarget::kDirect;
      t.target = path;
      return t;
    }
  }
  // a regular file or a name to create: walk the symlinks to the file itself (renamed onto there)
  std::string p = path;
  for (int hop = 0; hop < 40; ++hop) {
    if (::lstat(p.c_str(), &st) != 0) {  // not there (yet): the file to create
      t.kind = OutputTarget::kFile;
      t.target = p;
      return t;
    }
    if (S_ISLNK(st.st_mode)) {
      std::vector<char> buf(PATH_MAX + 1);
      ssize_t n = ::readlink(p.c_str(), buf.data(), buf.size() - 1);
      if (n < 0) throw DataError(path, std::string("cannot resolve symlink: ") + std::strerror(errno));
      std::string to(buf.data(), static_cast<std::size_t>(n));
      p = (to.empty() || to[0] == '/') ? to : dir_of(p) + "/" + to;
      continue;
    }
    if (S_ISDIR(st.st_mode)) throw DataError(path, "is a directory");
    t.kind = S_ISREG(st.st_mode) ? OutputTarget::kFile : OutputTarget::kDirect;
    t.target = p;
    return t;
  }
  throw DataError(path, "too many levels of symbolic links");
}

bool FileId::operator==(const FileId& o) const {
  if (exists != o.exists) return false;
  return exists ? (dev == o.dev && ino == o.ino) : path == o.path;
}

FileId file_id(const std::string& path) {
  FileId id;
  struct stat st;
  if (path != "-" && ::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    return id;
  }
  // not there yet: where it would be created, made absolute through its (existing) directory
  std::string p = path == "-" ? path : resolve_output(path).target;
  char* dir = ::realpath(dir_of(p).c_str(), nullptr);
  id.path = dir ? std::string(dir) + "/" + base_of(p) : p;
  std::free(dir);
  return id;
}

int remove_stale_temporaries(const std::string& target) {
  const std::string dir = dir_of(target), prefix = base_of(target) + ".tmp.";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  int removed = 0;
  while (struct dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge): keep
    if (::unlink((dir + "/" + name).c_str()) == 0) ++removed;
  }
  ::closedir(d);
  return removed;
}

void remove_registered_temporaries() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_paths[i]);
}

// ---------------------------------------------------------------- AtomicFile
AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), target_(resolve_output(path_)) {
  if (target_.kind == OutputTarget::kFile) {
    remove_stale_temporaries(target_.target);
    tmp_ = target_.target + ".tmp." + std::to_string(::getpid());
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) throw DataError(path_, std::string("cannot write: ") + std::strerror(errno));
    struct stat st;  // a replaced file keeps its permissions
    if (::stat(target_.target.c_str(), &st) == 0) ::fchmod(fd_, st.st_mode & 07777);
  } else {  // special file or stdout: the content waits in $TMPDIR, then is written through
    const char* td = std::getenv("TMPDIR");
    std::string tmpl = std::string(td && *td ? td : "/tmp") + "/gran-output.XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    fd_ = ::mkstemp(buf.data());
    if (fd_ < 0) throw DataError(path_, std::string("cannot create a temporary: ") + std::strerror(errno));
    tmp_ = buf.data();
  }
  slot_ = register_path(tmp_);
}

AtomicFile::~AtomicFile() {
  if (!done_) abandon();
}

void AtomicFile::write(const char* data, std::size_t n) {
  if (fd_ < 0) throw DataError(path_, "internal: write after commit");
  if (!write_all(fd_, data, n)) {
    const int e = errno;
    abandon();
    throw DataError(path_, write_error_text(e));
  }
}

void AtomicFile::close_fd() {
  if (fd_ < 0) return;
  int e = 0;
  if (target_.kind == OutputTarget::kFile && ::fsync(fd_) != 0 && errno != EINVAL) e = errno;
  if (::close(fd_) != 0 && errno != EINTR && e == 0) e = errno;
  fd_ = -1;
  if (e != 0) {
    abandon();
    throw DataError(path_, write_error_text(e));
  }
}

void AtomicFile::commit() {
  if (done_) return;
  close_fd();
  done_ = true;
  if (g_deferred.count(path_)) {  // one of this run's outputs: put in place with the others
    g_pending.push_back({path_, tmp_, target_, slot_});
    return;
  }
  finalize(path_, tmp_, target_, slot_);
}

void AtomicFile::abandon() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  unregister_path(slot_);
  done_ = true;
}

void write_text_atomic(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.write(content);
  f.commit();
}

void defer_commit(const std::string& path) { g_deferred.insert(path); }

void commit_deferred() {
  sigset_t block, old;
  sigemptyset(&block);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, s);
  sigprocmask(SIG_BLOCK, &block, &old);
  std::vector<Pending> todo;
  todo.swap(g_pending);
  g_deferred.clear();
  for (std::size_t k = 0; k < todo.size(); ++k) {
    try {
      finalize(todo[k].given, todo[k].tmp, todo[k].target, todo[k].slot);
    } catch (...) {
      for (std::size_t j = k + 1; j < todo.size(); ++j) {
        ::unlink(todo[j].tmp.c_str());
        unregister_path(todo[j].slot);
      }
      sigprocmask(SIG_SETMASK, &old, nullptr);
      throw;
    }
  }
  sigprocmask(SIG_SETMASK, &old, nullptr);
}

void abandon_deferred() {
  for (auto& p : g_pending) {
    ::unlink(p.tmp.c_str());
    unregister_path(p.slot);
  }
  g_pending.clear();
  g_deferred.clear();
}

// ---------------------------------------------------------------- OutputLock
OutputLock::OutputLock(const std::string& output) {
  const OutputTarget t = resolve_output(output);
  if (t.kind != OutputTarget::kFile) return;  // special files and stdout: nothing to guard
  lock_ = t.target + ".lock";
  for (int attempt = 0; attempt < 10; ++attempt) {
    fd_ = ::open(lock_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw DataError(output, std::string("cannot write: ") + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {0};
      ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      ::close(fd_);
      fd_ = -1;
      std::string who = n > 0 ? "pid " + std::string(buf, static_cast<std::size_t>(n)) : "another process";
      while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
      throw DataError(output, "is being written by another process (" + who + " holds " + lock_ + ")");
    }
    // the holder we waited for may have removed the file: lock the one on disk
    struct stat a, b;
    if (::fstat(fd_, &a) == 0 && ::stat(lock_.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
      slot_ = register_path(lock_);
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  throw DataError(output, "cannot take the lock " + lock_);
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(lock_.c_str());  // while still holding it: a waiting process then retries on a new file
  unregister_path(slot_);
  ::close(fd_);
}

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  std::ifstream is(path, std::ios::binary);
  if (!is) throw DataError(path, std::strerror(errno));
  std::string s((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  if (is.bad()) throw DataError(path, "read error");
  return s;
}

}  // namespace gran::io

// io room: where outputs go (regular file, symlink target, FIFO, stdout), all-or-none commit of
// several outputs, leftover temporaries, output locks, same-file identity. Everything happens in
// a fresh mktemp folder; special files are FIFOs made there (never a real device).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <thread>

#include "base/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"

using namespace gran;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}
void put(const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
bool exists(const std::string& p) {
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0;
}
bool is_symlink(const std::string& p) {
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}
// Files in a folder, sorted.
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> v;
  std::string cmd = "ls -A '" + dir + "'";
  FILE* f = ::popen(cmd.c_str(), "r");
  char buf[4096];
  while (f && std::fgets(buf, sizeof buf, f)) {
    std::string s(buf);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    v.push_back(s);
  }
  if (f) ::pclose(f);
  return v;
}
struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/io-outputs.XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
  std::string operator/(const std::string& name) const { return path + "/" + name; }
};
}  // namespace

TEST_CASE("outputs resolve: regular, missing, symlink chain, FIFO, stdout, directory") {
  TempDir d;
  put(d / "f", "x");
  REQUIRE(::symlink("f", (d / "l1").c_str()) == 0);
  REQUIRE(::symlink(d.path.c_str(), (d / "dirlink").c_str()) == 0);
  REQUIRE(::symlink("dirlink/l1", (d / "l2").c_str()) == 0);  // relative, through a folder link
  REQUIRE(::mkfifo((d / "p").c_str(), 0600) == 0);
  CHECK(io::resolve_output(d / "f").kind == io::OutputTarget::kFile);
  CHECK(io::resolve_output(d / "new").target == d / "new");
  CHECK(io::resolve_output(d / "l1").target == d / "f");
  auto t = io::resolve_output(d / "l2");
  CHECK(t.kind == io::OutputTarget::kFile);
  CHECK(t.target == d / "dirlink/f");
  CHECK(io::resolve_output(d / "p").kind == io::OutputTarget::kDirect);
  CHECK(io::resolve_output("-").kind == io::OutputTarget::kStream);
  int fds[2];  // /proc/self/fd/N of a pipe (what /dev/stdout names in a pipeline): written through
  REQUIRE(::pipe(fds) == 0);
  const std::string procfd = "/proc/self/fd/" + std::to_string(fds[1]);
  CHECK(io::resolve_output(procfd).kind == io::OutputTarget::kDirect);
  CHECK(io::resolve_output(procfd).target == procfd);
  ::close(fds[0]);
  ::close(fds[1]);
  REQUIRE(::symlink("p", (d / "to-fifo").c_str()) == 0);
  CHECK(io::resolve_output(d / "to-fifo").kind == io::OutputTarget::kDirect);
  CHECK_THROWS_WITH(io::resolve_output(d.path), Catch::Contains("is a directory"));
  REQUIRE(::symlink("loop", (d / "loop").c_str()) == 0);
  CHECK_THROWS_WITH(io::resolve_output(d / "loop"), Catch::Contains("too many levels"));
}

TEST_CASE("same-file identity: inode for files, resolved path for names not yet created") {
  TempDir d;
  put(d / "a", "1");
  REQUIRE(::link((d / "a").c_str(), (d / "hard").c_str()) == 0);
  REQUIRE(::symlink("a", (d / "soft").c_str()) == 0);
  CHECK(io::file_id(d / "a") == io::file_id(d / "hard"));
  CHECK(io::file_id(d / "a") == io::file_id(d / "soft"));
  CHECK(io::file_id(d / "a") == io::file_id(d.path + "/./a"));
  CHECK_FALSE(io::file_id(d / "a") == io::file_id(d / "b"));
  CHECK(io::file_id(d / "new") == io::file_id(d.path + "/../" + d.path.substr(d.path.rfind('/') + 1) + "/new"));
  REQUIRE(::symlink("later", (d / "dangling").c_str()) == 0);
  CHECK(io::file_id(d / "dangling") == io::file_id(d / "later"));
}

TEST_CASE("a symlink output writes its target in the target's folder and the link stays") {
  TempDir d;
  REQUIRE(::mkdir((d / "real").c_str(), 0700) == 0);
  put(d / "real/out.txt", "old");
  REQUIRE(::symlink("real/out.txt", (d / "link.txt").c_str()) == 0);
  io::write_text_atomic(d / "link.txt", "new");
  CHECK(is_symlink(d / "link.txt"));
  CHECK(slurp(d / "real/out.txt") == "new");
  CHECK(listing(d.path) == std::vector<std::string>{"link.txt", "real"});
  CHECK(listing(d / "real") == std::vector<std::string>{"out.txt"});
}

TEST_CASE("a replaced file keeps its permissions") {
  TempDir d;
  put(d / "p.txt", "old");
  ::chmod((d / "p.txt").c_str(), 0600);
  io::write_text_atomic(d / "p.txt", "new");
  struct stat st;
  REQUIRE(::stat((d / "p.txt").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
}

TEST_CASE("a FIFO output is written through, never replaced (text and HDF5)") {
  TempDir d;
  const std::string fifo = d / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  io::write_text_atomic(fifo, "through the pipe\n");
  reader.join();
  CHECK(got == "through the pipe\n");
  struct stat st;
  REQUIRE(::lstat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  // HDF5 too: the in-memory image is streamed; what arrives is a valid file
  std::thread reader2([&] { got = slurp(fifo); });
  {
    io::H5Writer w(fifo);
    w.write("/x", std::vector<double>{1, 2, 3});
    w.commit();
  }
  reader2.join();
  REQUIRE(::lstat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  put(d / "copy.h5", got);
  io::H5Reader r(d / "copy.h5");
  CHECK(r.read_double("/x") == std::vector<double>{1, 2, 3});
  CHECK(listing(d.path) == std::vector<std::string>{"copy.h5", "pipe"});
}

TEST_CASE("deferred outputs commit all or none") {
  TempDir d;
  put(d / "b.txt", "old b");
  io::defer_commit(d / "a.txt");
  io::defer_commit(d / "b.txt");
  io::write_text_atomic(d / "a.txt", "new a");
  CHECK_FALSE(exists(d / "a.txt"));  // prepared, not in place
  {
    io::AtomicFile b(d / "b.txt");
    b.write("half of b");
    // the run fails before b is complete: b's temporary goes with the AtomicFile
  }
  io::abandon_deferred();
  CHECK_FALSE(exists(d / "a.txt"));
  CHECK(slurp(d / "b.txt") == "old b");
  CHECK(listing(d.path) == std::vector<std::string>{"b.txt"});

  io::defer_commit(d / "a.txt");
  io::defer_commit(d / "b.txt");
  io::write_text_atomic(d / "a.txt", "new a");
  io::write_text_atomic(d / "b.txt", "new b");
  CHECK(slurp(d / "b.txt") == "old b");
  io::commit_deferred();
  CHECK(slurp(d / "a.txt") == "new a");
  CHECK(slurp(d / "b.txt") == "new b");
  CHECK(listing(d.path) == std::vector<std::string>{"a.txt", "b.txt"});
  // after the commit, paths are no longer deferred
  io::write_text_atomic(d / "a.txt", "again");
  CHECK(slurp(d / "a.txt") == "again");
}

TEST_CASE("a write error names the file and an uncommitted HDF5 writer leaves nothing") {
  TempDir d;
  CHECK_THROWS_WITH(io::write_text_atomic(d / "no/such/dir.txt", "x"),
                    Catch::Contains("no/such/dir.txt: cannot write: No such file or directory"));
  CHECK(io::write_error_text(ENOSPC) == "disk full");
  put(d / "keep.h5", "old");
  {
    io::H5Writer w(d / "keep.h5");
    w.write("/x", std::vector<double>{1});
  }
  CHECK(slurp(d / "keep.h5") == "old");
  CHECK(listing(d.path) == std::vector<std::string>{"keep.h5"});
}

TEST_CASE("leftover temporaries of dead runs are removed, those of live ones kept") {
  TempDir d;
  pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);  // a pid that is certainly not alive now
  put(d / ("o.h5.tmp." + std::to_string(dead)), "half");
  put(d / ("o.h5.tmp." + std::to_string(::getppid())), "a live writer's");
  put(d / "o.h5.tmp.notapid", "someone's file");
  put(d / "other.h5.tmp.1", "another output's");
  CHECK(io::remove_stale_temporaries(d / "o.h5") == 1);
  CHECK_FALSE(exists(d / ("o.h5.tmp." + std::to_string(dead))));
  CHECK(exists(d / ("o.h5.tmp." + std::to_string(::getppid()))));
  CHECK(exists(d / "o.h5.tmp.notapid"));
  CHECK(exists(d / "other.h5.tmp.1"));
  // the next write of that output does it too
  put(d / ("o.h5.tmp." + std::to_string(dead)), "half");
  io::write_text_atomic(d / "o.h5", "x");
  CHECK_FALSE(exists(d / ("o.h5.tmp." + std::to_string(dead))));
}

TEST_CASE("an output lock refuses a second writer, is released on exit and survives a stale file") {
  TempDir d;
  const std::string out = d / "t.h5";
  {
    io::OutputLock mine(out);
    CHECK(exists(out + ".lock"));
    // another process trying the same output is refused, naming the holder
    pid_t c = ::fork();
    if (c == 0) {
      try {
        io::OutputLock theirs(out);
        ::_exit(0);
      } catch (const DataError& e) {
        ::_exit(std::string(e.what()).find("is being written by another process (pid " + std::to_string(::getppid())) !=
                        std::string::npos
                    ? 3
                    : 4);
      }
    }
    int st = 0;
    ::waitpid(c, &st, 0);
    CHECK(WEXITSTATUS(st) == 3);
  }
  CHECK_FALSE(exists(out + ".lock"));  // released and removed
  // a killed holder leaves the lock file but not the lock
  pid_t c = ::fork();
  if (c == 0) {
    io::OutputLock held(out);
    ::_exit(0);  // no destructor: as if killed
  }
  ::waitpid(c, nullptr, 0);
  CHECK(exists(out + ".lock"));
  { io::OutputLock again(out); }
  CHECK_FALSE(exists(out + ".lock"));
  CHECK_THROWS_WITH(io::OutputLock(d / "missing/t.h5"), Catch::Contains("cannot write: No such file"));
  // special files and stdout take no lock
  REQUIRE(::mkfifo((d / "p").c_str(), 0600) == 0);
  { io::OutputLock none(d / "p"); CHECK_FALSE(exists(d / "p.lock")); }
}

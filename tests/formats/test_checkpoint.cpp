// biaxial-load checkpoint format (libcore/formats/checkpoint.hpp): round trip, every single-bit
// flip and every truncation refused, binding differences named; the typed write/read of a real
// run: the state comes back byte for byte, the binding is checked before the state is decoded.
#include <catch2/catch.hpp>

#include <stdlib.h>

#include <fstream>
#include <iterator>

#include "base/errors.hpp"
#include "formats/checkpoint.hpp"
#include "fuzz/seed_run.hpp"

using namespace gran::biaxial_checkpoint;
using gran::DataError;

namespace {
Binding sample_binding() {
  Binding b;
  b.version = "v1.2-3-gabc";
  b.input_sha256 = std::string(64, 'a');
  b.options = {{"eps-max", 3}, {"inertial-number", 2e-4}, {"snapshots-forward", {0, 1, 2}}};
  return b;
}
}  // namespace

TEST_CASE("checkpoint round trip keeps binding, provenance and state") {
  const std::vector<char> state{'x', '\0', 'y', '\x7f', 'z'};
  const nlohmann::json prov = nlohmann::json::array({{{"tool", "biaxial-load"}}});
  const std::string bytes = encode(sample_binding(), prov, state);
  const std::string bind = nlohmann::json({{"version", "v1.2-3-gabc"}, {"input_sha256", std::string(64, 'a')},
                                           {"options", sample_binding().options}}).dump();
  CHECK(bytes.size() == 16 + (8 + bind.size()) + (8 + prov.dump().size()) + state.size() + 32);
  const Contents c = decode(bytes, "t.ckpt");
  CHECK(c.binding.version == "v1.2-3-gabc");
  CHECK(c.binding.input_sha256 == std::string(64, 'a'));
  CHECK(c.binding.options == sample_binding().options);
  CHECK(c.provenance == prov);
  CHECK(c.state == state);
}

TEST_CASE("every single-bit flip of a checkpoint is refused") {
  const std::string good = encode(sample_binding(), nlohmann::json::array(), std::vector<char>(100, '\x55'));
  std::size_t refused = 0, total = 0;
  for (std::size_t k = 0; k < good.size(); ++k)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[k] = static_cast<char>(bad[k] ^ (1 << bit));
      ++total;
      try {
        decode(bad, "t.ckpt");
      } catch (const DataError& e) {
        ++refused;
        const std::string m = e.what();
        if (k >= 16) CHECK((m.find("corrupt") != std::string::npos || m.find("truncated") != std::string::npos));
      }
    }
  CHECK(total == 8 * good.size());
  CHECK(refused == total);
}

TEST_CASE("truncated, extended and foreign checkpoints are refused") {
  const std::string good = encode(sample_binding(), nlohmann::json::array(), std::vector<char>(40, 'q'));
  for (std::size_t n = 0; n < good.size(); ++n) CHECK_THROWS_AS(decode(good.substr(0, n), "t.ckpt"), DataError);
  CHECK_THROWS_AS(decode(good + "x", "t.ckpt"), DataError);
  CHECK_THROWS_WITH(decode("\x89HDF\r\n\x1a\n and more bytes of an HDF5 file ....", "t.ckpt"),
                    "t.ckpt: not a biaxial-load checkpoint");
  std::string v1 = good;
  v1[7] = '1';  // the format before the binding and checksum
  CHECK_THROWS_WITH(decode(v1, "t.ckpt"), Catch::Contains("another format version"));
}

TEST_CASE("binding differences name the version, the input and each option") {
  const Binding a = sample_binding();
  CHECK(differences(a, a, "a.h5").empty());
  Binding b = a;
  b.options["eps-max"] = 3.0;  // the same number
  CHECK(differences(a, b, "a.h5").empty());
  b.version = "v2";
  b.input_sha256 = std::string(64, 'b');
  b.options["eps-max"] = 4;
  b.options.erase("inertial-number");
  b.options["mu"] = 0.3;
  const auto d = differences(a, b, "a.h5");
  REQUIRE(d.size() == 5);
  CHECK(d[0] == "it was written by biaxial-load v1.2-3-gabc, this is v2");
  CHECK(d[1] == "the input a.h5 is not the one it was started from (SHA-256 aaaaaaaaaaaa... then, bbbbbbbbbbbb... now)");
  CHECK(d[2] == "--eps-max is 4, the checkpoint's 3");
  CHECK(d[3] == "--inertial-number is (none), the checkpoint's 0.0002");
  CHECK(d[4] == "--mu is 0.3, the checkpoint's (none)");
}

namespace {
std::vector<char> state_of(const gran::dem::BiaxialRun& run) {
  std::vector<char> b;
  run.serialize(b);
  return b;
}
std::string temp_dir() {
  char tmpl[] = "/tmp/test_checkpoint_XXXXXX";
  REQUIRE(mkdtemp(tmpl) != nullptr);
  return tmpl;
}
}  // namespace

TEST_CASE("write then read of a run's checkpoint gives the same state and provenance") {
  const gran::dem::BiaxialRun run = fuzz::seed_biaxial_run();
  const std::string dir = temp_dir(), path = dir + "/out.h5.ckpt";
  const nlohmann::json prov = nlohmann::json::array({{{"tool", "biaxial-load"}, {"start", "t0"}}});
  write(path, sample_binding(), prov, run);
  const Resumed r = read(path, sample_binding(), "a.h5");
  CHECK(r.run.step() == 200);
  CHECK(r.run.step() == run.step());
  CHECK(state_of(r.run) == state_of(run));
  CHECK(r.provenance == prov);
  std::remove(path.c_str());
  std::remove(dir.c_str());
}

TEST_CASE("read refuses another run before decoding its state, and a state with trailing bytes") {
  const std::string dir = temp_dir(), path = dir + "/out.h5.ckpt";
  Binding other = sample_binding();
  other.options["mu"] = 0.3;
  // the state is garbage: the binding difference must be what is reported (a usage error)
  { std::ofstream(path, std::ios::binary) << encode(sample_binding(), nlohmann::json::array(), std::vector<char>(40, 'q')); }
  CHECK_THROWS_AS(read(path, other, "a.h5"), gran::UsageError);
  CHECK_THROWS_WITH(read(path, other, "a.h5"),
                    path + ": checkpoint belongs to another run, not resumed: --mu is 0.3, the checkpoint's (none)"
                           " (--restart discards it and starts afresh)");
  // same binding: the garbage state is a corrupt checkpoint (a data error)
  CHECK_THROWS_AS(read(path, sample_binding(), "a.h5"), DataError);
  std::vector<char> state = state_of(fuzz::seed_biaxial_run());
  state.push_back('x');
  { std::ofstream(path, std::ios::binary | std::ios::trunc) << encode(sample_binding(), nlohmann::json::array(), state); }
  CHECK_THROWS_WITH(read(path, sample_binding(), "a.h5"), path + ": corrupt checkpoint: trailing bytes after the state");
  std::remove(path.c_str());
  std::remove(dir.c_str());
}

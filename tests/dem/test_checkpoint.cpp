// biaxial-load checkpoint format (tools/biaxial-load/checkpoint.hpp): round trip, every single-bit
// flip and every truncation refused, binding differences named.
#include <catch2/catch.hpp>

#include "checkpoint.hpp"
#include "base/errors.hpp"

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

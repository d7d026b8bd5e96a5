// io room: checksums, provenance time, the HDF5 writer's atomic commit.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "io/h5.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"

using namespace gran;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("SHA-256 matches the FIPS 180-4 example vectors") {
  CHECK(io::sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(io::sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(io::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(io::sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("a writer that is not committed leaves no file and keeps the old one") {
  { std::ofstream("keep.h5") << "old"; }
  {
    io::H5Writer w("keep.h5");
    w.write("/x", std::vector<double>{1});
  }  // destroyed without commit
  CHECK(slurp("keep.h5") == "old");
}

TEST_CASE("provenance time honours SOURCE_DATE_EPOCH") {
  setenv("SOURCE_DATE_EPOCH", "0", 1);
  CHECK(io::utc_now() == "1970-01-01T00:00:00Z");
  unsetenv("SOURCE_DATE_EPOCH");
  nlohmann::json chain = nlohmann::json::array({{{"tool", "a"}}});
  io::merge_chain(chain, nlohmann::json::array({{{"tool", "a"}}, {{"tool", "b"}}}));
  CHECK(chain.size() == 2);
}

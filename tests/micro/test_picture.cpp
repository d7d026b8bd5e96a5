// SVG picture of an assembly (libcore/picture).
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "../topology/fixtures.hpp"
#include "picture/picture.hpp"
#include "topology/topology.hpp"

using namespace gran;

namespace {
int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("assembly SVG: disks with periodic images, voids, force chains", "[picture]") {
  // Square lattice 4 x 4 at integer positions: every disk at x = 0 or y = 0 sticks out of the
  // cell and gets images: 16 + 4 + 4 + 1 + 3 + 3 (row/column at 0 reappear at 4; corner thrice).
  const Assembly a = fixtures::square(4, 4);
  auto cs = fixtures::find_contacts(a);
  for (auto& c : cs) c.fn = 1.0;
  cs[0].fn = 3.0;  // one strong contact
  const auto t = topology::build_topology(a, cs, "sq");
  picture::Style st;
  st.title = "a <b> & c";
  st.chain_threshold = 2.0;
  const std::string svg = picture::assembly_svg(a, cs, &t, st);
  CHECK(svg.rfind("<?xml", 0) == 0);
  CHECK(svg.find("</svg>") != std::string::npos);
  const auto disks = svg.substr(svg.find("id=\"disks\""));
  CHECK(count(disks.substr(0, disks.find("</g>")), "<circle") == 16 + 4 + 4 + 1);  // 9 inner, 3+3 edge pairs, corner x4
  CHECK(count(svg, "<polygon fill=\"" + picture::valence_colour(4) + "\"") >= 16);
  CHECK(svg.find("a &lt;b&gt; &amp; c") != std::string::npos);
  // Force chains: only the strong contact passes the threshold (drawn once or with images).
  const auto chains = svg.substr(svg.find("id=\"force_chains\""));
  CHECK(count(chains.substr(0, chains.find("</g>")), "<line") >= 1);
  CHECK(count(chains.substr(0, chains.find("</g>")), "<line") <= 4);  // + images at the corner
  // Width 0.1 d_mean * f_n / mean f_n = 0.1 * 3 / (34/32).
  CHECK(svg.find("stroke-width=\"0.2824\"") != std::string::npos);
  // Deterministic bytes.
  CHECK(svg == picture::assembly_svg(a, cs, &t, st));
  CHECK(svg.find("id=\"legend\"") != std::string::npos);
  // Key: small, large, rattler disks; chain samples only for widths >= the threshold (2 and 4 mean
  // forces), each as wide as a chain of that force: 0.1 d_mean * k.
  const auto key = svg.substr(svg.find("id=\"key\""));
  const auto key_body = key.substr(0, key.find("</g>"));
  CHECK(count(key_body, "<circle") == 3);
  CHECK(key_body.find(">small<") != std::string::npos);
  CHECK(key_body.find(">large<") != std::string::npos);
  CHECK(key_body.find(">rattler<") != std::string::npos);
  CHECK(count(key_body, "<line") == 2);
  const double dmean = 2 * a.radius[0];
  char w2[32], w4[32];
  std::snprintf(w2, sizeof w2, "stroke-width=\"%g\"", 0.2 * dmean);
  std::snprintf(w4, sizeof w4, "stroke-width=\"%g\"", 0.4 * dmean);
  CHECK(key_body.find(w2) != std::string::npos);
  CHECK(key_body.find(w4) != std::string::npos);
  // Without topology: no void layer, no valence legend, no rattlers in the key.
  const std::string bare = picture::assembly_svg(a, cs, nullptr, st);
  CHECK(bare.find("id=\"voids\"") == std::string::npos);
  CHECK(bare.find("id=\"legend\"") == std::string::npos);
  CHECK(bare.find("id=\"key\"") != std::string::npos);
  CHECK(bare.find(">rattler<") == std::string::npos);
  // Nothing drawn that needs a key: no key.
  picture::Style plain = st;
  plain.disks = plain.force_chains = false;
  CHECK(picture::assembly_svg(a, cs, &t, plain).find("id=\"key\"") == std::string::npos);
}

#include "io/provenance.hpp"

#include <unistd.h>

#include <CGAL/version.h>
#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <cstdlib>
#include <ctime>
#include <set>

#include "io/atomic_file.hpp"
#include "io/h5.hpp"

namespace gran::io {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  if (const char* sde = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    long long v = std::strtoll(sde, &end, 10);
    if (end && *end == '\0' && end != sde) t = static_cast<std::time_t>(v);
  }
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json library_versions() {
  return {{"hdf5", hdf5_version()},
          {"cgal", CGAL_VERSION_STR},
          {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                        std::to_string(EIGEN_MINOR_VERSION)},
          {"cli11", CLI11_VERSION},
          {"nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                std::to_string(NLOHMANN_JSON_VERSION_PATCH)},
          {"compiler", std::string("g++ ") + __VERSION__}};
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

nlohmann::json read_chain(const std::string& path) {
  if (is_hdf5(path)) {
    H5Reader r(path);
    if (!r.exists("/provenance")) return nlohmann::json::array();
    auto j = nlohmann::json::parse(r.read_string("/provenance"), nullptr, false);
    return j.is_array() ? j : nlohmann::json::array();
  }
  // Small JSON files only: a text sample of many MB is not parsed just to look for provenance.
  std::string text;
  try { text = read_text(path); } catch (...) { return nlohmann::json::array(); }
  auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] != '{') return nlohmann::json::array();
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object() && j.contains("provenance") && j["provenance"].is_array()) return j["provenance"];
  return nlohmann::json::array();
}

void merge_chain(nlohmann::json& chain, const nlohmann::json& more) {
  if (!chain.is_array()) chain = nlohmann::json::array();
  std::set<std::string> seen;
  for (auto& r : chain) seen.insert(r.dump());
  for (auto& r : more)
    if (seen.insert(r.dump()).second) chain.push_back(r);
}

}  // namespace gran::io

// Provenance chain (data-model.md "Provenance"; like samtools' @PG): one JSON record per tool run,
// appended to the chain copied from the inputs. Records are objects
//   {tool, version, argv, options, seed, inputs:[{path,size,sha256}], libraries, start, finish, host}
#pragma once
#include <nlohmann/json.hpp>

#include <string>

namespace gran::io {

// ISO-8601 UTC time "2026-12-12T09:14:13Z"; SOURCE_DATE_EPOCH (seconds) replaces "now" when set.
std::string utc_now();
// Library versions this binary was built with: hdf5, cgal, eigen, cli11, nlohmann_json, compiler.
nlohmann::json library_versions();
std::string host_name();
// The chain stored in one of our files (HDF5 /provenance dataset or JSON "provenance" key);
// empty array for files without one.
nlohmann::json read_chain(const std::string& path);
// Append the records of `more` that are not already in `chain` (de-duplicated by content).
void merge_chain(nlohmann::json& chain, const nlohmann::json& more);

}  // namespace gran::io

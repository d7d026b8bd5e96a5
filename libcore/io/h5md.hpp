// H5MD 1.1 files with our declared `granular` module (data-model.md): assemblies (one frame) and
// biaxial trajectories (many frames + bulk series) share this one layout.
//
//   /h5md                       version [1,1]; author; creator {name, version};
//   /h5md/modules/granular      version [major, minor] (kGranularVersion), units, sign_convention
//   /particles/all/box          dimension 2, boundary [periodic, periodic];
//                               edges/{step,time,value [T][2]} (rectangular) or value [T][2][2] (H)
//   /particles/all/{position,image,velocity}/{step,time,value [T][N][2]}
//   /particles/all/{angular_velocity,rotation}/value [T][N]
//   /particles/all/{displacement_rate [T][N][2], rotation_rate [T][N]}  (movements; zero rows
//                               where frames/movement_increment == 0)
//   /particles/all/{radius,mass,inertia,species} [N]
//   /frames/{step,time} (links), phase [T], strain [T][2], stress [T][2][2],
//           velocity_gradient [T][2][2], cell_rate [T][2][2], movement_increment [T]
//   /contacts/{step,time} (links), offset [T+1], pair [M][2], image [M][2], normal_force [M],
//           tangential_force [M], overlap [M], tangential_displacement [M], sliding [M]
//   /observables/<name>/{step,time,value}: the bulk series (model.hpp BulkSample)
//   /parameters/<tool>          JSON text of every resolved option of that tool
//   /provenance                 JSON text of the provenance chain
// step/time datasets of every time-dependent element are hard links to those of position.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "model/model.hpp"

namespace gran::io {

inline constexpr int kGranularVersionMajor = 1;
inline constexpr int kGranularVersionMinor = 0;

struct Trajectory {
  std::vector<Snapshot> frames;
  std::vector<BulkSample> series;
  nlohmann::json parameters = nlohmann::json::object();  // {tool: {option: value}}
  nlohmann::json provenance = nlohmann::json::array();
};

// Writes atomically; `creator` is the tool name (recorded in /h5md/creator).
void write_trajectory(const std::string& path, const Trajectory& t, const std::string& creator);
// Reads and validates: H5MD header, granular module major version, consistent shapes, finite
// numbers in positions/radii, contact indices in range. Throws DataError naming the file.
Trajectory read_trajectory(const std::string& path);
// Reads only frame `index` (negative counts from the end) plus parameters and provenance.
Trajectory read_frame(const std::string& path, long index);
// Check header and module version only (for files of other tools: voids, micro).
void check_granular_file(const std::string& path);

// Writes the H5MD header (/h5md with module) into any file being created by our tools, so voids
// and micro files are self-describing too.
class H5Writer;
void write_h5md_header(H5Writer& w, const std::string& creator);

// XDMF sidecar so ParaView opens the frames of `h5path` (positions, radius, velocity, spin).
void write_xdmf(const std::string& xdmf_path, const std::string& h5path, const Trajectory& t);

}  // namespace gran::io

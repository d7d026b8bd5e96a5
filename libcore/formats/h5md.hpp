// H5MD 1.1 files with our declared `granular` module (data-model.md): assemblies (one frame) and
// biaxial trajectories (many frames + bulk series) share this one layout.
//
//   /h5md                       version [1,1]; author {name}; creator {name, version};
//   /h5md/modules/granular      version [major, minor] (kGranularVersion), units, sign_convention
//   /h5md/modules/units         version [1,0], system: every `unit` attribute is an H5MD unit
//                               string over d_s, rho, p0, t0 = d_s sqrt(rho/p0), rad ("d_s t0-1")
//   /particles/all/box          dimension 2 (scalar), boundary [periodic, periodic];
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
//   /xdmf/frame<k>/{position,velocity,angular_velocity}: virtual datasets = frame k of the
//                               particle arrays (no copy), referenced by the XDMF sidecars
// step/time datasets of every time-dependent element are hard links to those of position.
// Time series (every time-dependent value, /frames, /observables, /contacts rows) have an
// unlimited first axis and are chunked by frame: one frame per chunk when it holds >= 4 KiB, so
// reading one frame decompresses that frame only. Layout 1.0 files (one chunk over many frames,
// fixed maximum shape, dimension words as units) are read as well.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "model/model.hpp"

namespace gran::io {
class H5Writer;
}  // namespace gran::io

namespace gran::h5md {

inline constexpr int kGranularVersionMajor = 1;
inline constexpr int kGranularVersionMinor = 1;  // 1.1: unit strings, frame chunks, /xdmf views
inline constexpr const char* kUnknownAuthor = "unknown (set with --author)";

struct Trajectory {
  std::string author;  // /h5md/author@name; empty = kUnknownAuthor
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
void write_header(io::H5Writer& w, const std::string& creator, const std::string& author = "");

// XDMF 3 sidecar of a trajectory written by write_trajectory to `h5path` (it references the
// /xdmf views by the file's base name, so keep both in one folder). Two temporal collections:
// `cell` (the periodic cell outline, a quadrilateral) and `particles` (polyvertex; radius,
// species, velocity, angular_velocity). The time axis is the simulation time, or with
// XdmfTime::strain the loading-path strain in percent: the accumulated |d eps11| from the first
// frame, equal to eps11 while loading and 2 eps_max - eps11 during the reversal, so that it
// increases through both phases as a time axis must. Read by ParaView's XDMF, Xdmf3ReaderS and
// Xdmf3ReaderT and by meshio's TimeSeriesReader (which takes the last collection: particles).
enum class XdmfTime { time, strain };
void write_xdmf(const std::string& xdmf_path, const std::string& h5path, const Trajectory& t,
                XdmfTime axis = XdmfTime::time);
// The loading-path strain of each frame (percent), the time axis of XdmfTime::strain.
std::vector<double> path_strain_percent(const Trajectory& t);

}  // namespace gran::h5md

// voids/1, the voids file of topo-voids: its one writer and one typed reader (read by extract-micro
// and draw-assembly).
// Layout (all frame-local indices 0-based; CSR offsets have T+1 entries, frame k owns rows
// offset[k] .. offset[k+1]):
//   /h5md ...                         header with module granular (formats/h5md.hpp)
//   /voids/step [T], /voids/time [T]  clock of the trajectory frames
//   /voids/particles/{offset, rattler, degree, rotation_start}     one row per particle
//   /voids/links/{offset, contact, pair [.][2], shift [.][2], face [.][2], journal [.][2]}
//   /voids/rotation/{offset, halfedge} counter-clockwise half-edges per node (CSR by
//                                      particles/rotation_start); half-edge 2k = link k i->j,
//                                      2k+1 = j->i
//   /voids/faces/{offset, boundary_start, valence, area, solid_area, void_ratio, flag,
//                 winding [.][2]}      every traced face; flag 0 = void, 1 = winding, 2 = outer
//   /voids/boundary/{offset, halfedge} face walks (CSR by faces/boundary_start)
//   /voids/invariants/<name> [T]       n_nodes, n_links, n_faces, n_voids, n_wrapping, n_winding,
//                                      n_outer, components, tiled, euler, valence_sum, cell_area,
//                                      void_area_sum, outer_area_sum, wrapping_area,
//                                      solid_area_sum, node_solid_area, ok
//   /parameters/<tool>, /provenance
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "topology/topology.hpp"

namespace gran::voids_file {

inline constexpr const char* kSchema = "voids/1";

struct Frames {
  std::vector<long> step;
  std::vector<double> time;
  std::vector<topology::Topology> topo;
  nlohmann::json parameters = nlohmann::json::object();
  nlohmann::json provenance = nlohmann::json::array();
};

void write(const std::string& path, const Frames& f, const std::string& creator);
// Reads every frame back into Topology values (invariants included). Throws DataError.
Frames read(const std::string& path);

}  // namespace gran::voids_file

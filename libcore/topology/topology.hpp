// Topology of a disk assembly on the torus: rattlers, particle graph, rotation system, faces
// (voids), valence, void ratio and the contact journal (study.md section 3).
//
// Inputs : an Assembly (positions wrapped in the cell, radii) and its contact list (model.hpp
//          conventions: pair i < j, image shift of j seen from i, l = x_j + H*shift - x_i).
// Outputs: a Topology value (all indices 0-based; "link" = contact between two non-rattlers).
// Units  : lengths as in the assembly, areas length^2, angles rad.
//
// Algorithm (Kuhn 2014, Granular Matter 16; study.md section 3):
//  1. Rattlers: particles with < 2 contacts removed iteratively (a removal lowers the count of
//     its neighbours). Non-rattlers are the nodes, contacts between nodes the links.
//  2. Rotation system: the half-edges leaving each node sorted counter-clockwise by the angle
//     of their minimum-image branch vector. The comparison is exact (CGAL's filtered
//     orientation predicate, Exact_predicates_inexact_constructions_kernel), so nearly
//     collinear links are never misordered by round-off in atan2.
//  3. Faces: from directed link p->q the next half-edge leaves q towards the neighbour of q
//     immediately CLOCKWISE of p. Faces are then walked counter-clockwise (the face on the
//     left), so a void has positive shoelace area.
//  4. The walk is unwrapped by accumulating the integer image shifts of its half-edges. The
//     branch vectors of a closed walk sum to H * (sum of shifts), so "branch vectors do not
//     sum to zero" is tested exactly on the integer winding. A face with non-zero winding
//     wraps the torus; a face with zero winding but non-positive area is the outer boundary
//     of a cluster that does not percolate (it too covers the periodic boundary). Both are
//     flagged, excluded from the voids and counted.
//  5. Void area A_v: shoelace area of the unwrapped polygon of particle centres.
//     Solid area A_s = 1/2 sum_k alpha_k r_k^2 with alpha_k the interior angle at vertex k;
//     e_v = (A_v - A_s) / A_s (rattlers inside a void count as void).
//  6. Contact journal (our definition, study.md section 3): per link, the unordered pair
//     (m_a <= m_b) of the valences of the two faces it separates; a side on a flagged
//     (wrapping) face is written as 0.
//
// Invariants (checked by check_invariants; a violation throws TopologyError naming the
// snapshot):
//  - sum over ALL faces of the valence = 2 M' (every half-edge lies on exactly one face);
//  - sum of solid areas A_s over all faces = solid area of the non-rattlers (the interior
//    angles around a node add up to 2 pi);
//  - the faces TILE the cell when no face winds and exactly one component percolates (every
//    other component is a finite cluster with exactly one outer face, so
//    main = components - n_outer = 1). Then N' - M' + F = 2 n_outer (torus Euler relation
//    N - M + F = 0 of the cellular main component, plus 2 per finite cluster, a sphere), and
//    sum A_v (voids) + sum A_outer (outer faces, negative: the clusters' hulls, which the
//    enclosing void also covers) = cell area (relative tolerance area_rel_tol). In a jammed
//    packing n_outer = 0 and these are N' - M' + F = 0 and sum A_v = cell area.
//  - otherwise (winding faces, or nothing percolates) the graph is not cellularly embedded on
//    the torus (its rotation system describes a surface of lower genus): N' - M' + F is
//    reported, not enforced, and wrapping_area = cell area - sum A_v - sum A_outer, the area
//    of the winding faces (or of the untraced rest of the torus), must be >= 0.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "model/model.hpp"

namespace gran::topology {

struct TopologyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Face flags (bit mask); 0 = a void.
enum FaceFlag : int { kVoid = 0, kWinding = 1, kOuter = 2 };

struct Options {
  double area_rel_tol = 1e-9;  // relative tolerance on sum A_v = cell area
  int min_contacts = 2;        // rattler threshold: fewer contacts -> rattler (study.md: 2)
};

struct Invariants {
  int n_particles = 0;       // N (all)
  int n_nodes = 0;           // N' (non-rattlers)
  int n_links = 0;           // M' (contacts between non-rattlers)
  int n_faces = 0;           // F (all traced faces)
  int n_voids = 0;           // faces with flag 0
  int n_wrapping = 0;        // faces with a flag (excluded) = n_winding + n_outer
  int n_winding = 0;         // faces with non-zero winding (wrap the torus)
  int n_outer = 0;           // outer faces of finite (non-percolating) clusters
  int components = 0;        // connected components of the particle graph
  bool tiled = false;        // no winding face and one percolating component: faces tile the cell
  int euler = 0;             // N' - M' + F (= 2 n_outer when tiled; 0 in a jammed packing)
  long valence_sum = 0;      // sum over all faces (== 2 M')
  double cell_area = 0;
  double void_area_sum = 0;  // sum of A_v over voids (flag 0)
  double outer_area_sum = 0; // sum of the (negative) areas of outer faces
  double wrapping_area = 0;  // cell_area - void_area_sum - outer_area_sum (0 when tiled)
  double solid_area_sum = 0;           // sum of A_s over all faces
  double node_solid_area = 0;          // sum pi r^2 over non-rattlers
  bool euler_ok = false, valence_ok = false, area_ok = false, solid_ok = false;
  bool ok() const { return euler_ok && valence_ok && area_ok && solid_ok; }
};

struct Topology {
  // Per particle (size N).
  std::vector<char> rattler;         // 1 = rattler (removed), 0 = node
  std::vector<int> degree;           // number of links (0 for rattlers)
  std::vector<int> rotation_start;   // start of its half-edges in `rotation` (size N+1, CSR)
  // Per link (size M'). Half-edge h = 2*k is i->j of link k, h = 2*k+1 is j->i.
  std::vector<int> link_contact;     // index of the link in the input contact list
  std::vector<int> link_i, link_j;   // particle ids (i < j as in the contact)
  std::vector<Image> link_shift;     // image of j seen from i
  std::vector<std::array<int, 2>> link_face;     // face of half-edge 2k and of 2k+1
  std::vector<std::array<int, 2>> journal;       // (m_a <= m_b); 0 on a flagged side
  // Rotation system: half-edges around each node, counter-clockwise (CSR by rotation_start).
  std::vector<int> rotation;
  // Faces (size F). Boundary walk in CSR: face f has half-edges
  // boundary[face_start[f] .. face_start[f+1]) in walk (counter-clockwise) order.
  std::vector<int> face_start;       // size F+1
  std::vector<int> boundary;         // half-edge ids, size 2M'
  std::vector<int> valence;          // m = walk length (links around the face)
  std::vector<double> area;          // shoelace area of the unwrapped centres (signed)
  std::vector<double> solid_area;    // A_s = 1/2 sum alpha_k r_k^2
  std::vector<double> void_ratio;    // (A_v - A_s)/A_s
  std::vector<Image> winding;        // sum of image shifts along the walk
  std::vector<int> flag;             // FaceFlag bits
  Invariants inv;

  int n_faces() const { return static_cast<int>(valence.size()); }
  int origin(int h) const { return (h & 1) ? link_j[h >> 1] : link_i[h >> 1]; }
  int target(int h) const { return (h & 1) ? link_i[h >> 1] : link_j[h >> 1]; }
  // Image shift of target(h) seen from origin(h).
  Image shift(int h) const {
    const Image& s = link_shift[h >> 1];
    return (h & 1) ? Image{-s[0], -s[1]} : s;
  }
};

// Counter-clockwise order of directions by angle in [0, 2 pi), exact for double inputs: the
// half-plane is decided on exact signs, the order within a half-plane by CGAL's filtered
// orientation predicate (exact sign of a.x b.y - a.y b.x). Used to sort the rotation system.
bool angle_less(const Vec2& a, const Vec2& b);

// Iterative rattler removal: returns 1 for rattlers. Contacts must name existing particles.
std::vector<char> find_rattlers(std::size_t n_particles, const std::vector<Contact>& contacts,
                                int min_contacts = 2);

// Full topology of one frame. Throws TopologyError (message starts with `label`) on invalid
// input (contact naming a missing particle, i == j, non-finite positions) or on an invariant
// violation.
Topology build_topology(const Assembly& assembly, const std::vector<Contact>& contacts,
                        const std::string& label = "snapshot", const Options& options = {});

inline Topology build_topology(const Snapshot& s, const std::string& label,
                               const Options& options = {}) {
  return build_topology(s.assembly, s.contacts, label, options);
}

// Fills t.inv from the faces and throws TopologyError naming `label` when an enforced
// invariant fails (see the header comment).
void check_invariants(const Assembly& assembly, Topology& t, const std::string& label,
                      const Options& options = {});

}  // namespace gran::topology

// The twenty micro quantities of study.md section 4, per particle, void and contact, with the
// bulk measures and the identities that tie them together. Definitions, units and
// normalisations: libcore/micro/QUANTITIES.md (dataset names there are the names below).
//
// Inputs : a Snapshot (model.hpp conventions) and its Topology (libcore/topology).
// Outputs: a Micro value; rows are NON-RATTLERS only (particles = nodes, voids = faces with
//          flag 0, contacts = links).
// Normalisation (study.md section 4): stresses by p; contact forces (force per unit thickness)
//          by p * d_mean; movements per unit strain increment, translational ones also by
//          d_mean; rotations in rad per unit strain. p = bulk mean stress from the contacts,
//          d_mean = mean particle diameter (number average over all particles).
//
// Kinematics ("movements"): per particle a displacement rate u (du/d_eps, total = affine +
// fluctuation) and rotation rate w (dtheta/d_eps), plus the cell rate C = dH/d_eps; the image
// of particle q shifted by s moves with u_q + C s. Taken from Snapshot::displacement_rate etc.
// when recorded; otherwise see MovementSource.
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/model.hpp"
#include "topology/topology.hpp"

namespace gran::micro {

struct MicroError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What to do with a snapshot that has no recorded movements (Snapshot::has_movements false):
//  kRequire  -> MicroError naming the snapshot (default);
//  kVelocity -> use velocities divided by the loading rate |d eps11/dt| = |L11 (1 - eps11)|
//               (instantaneous rates instead of increments; error if that rate is 0);
//  kSkip     -> movement quantities are NaN for the frame and Micro::has_movements = false
//               (written as such with a per-frame flag; documented skip, never silent).
enum class MovementSource { kRequire, kVelocity, kSkip };

struct Options {
  MovementSource movements = MovementSource::kRequire;
  double spin_check = 1.0;  // superimposed rigid spin (rad per unit strain) for the objectivity check
};

// Particle-scale kinematics per unit strain (see header comment).
struct Kinematics {
  std::vector<Vec2> u;     // displacement rate, length per unit strain
  std::vector<double> w;   // rotation rate, rad per unit strain
  Mat2 cell_rate = Mat2::Zero();  // dH/d_eps
};

struct ParticleMicro {
  std::vector<int> id;                 // particle index in the snapshot
  std::vector<int> coordination;       // links of the node (contacts with non-rattlers)
  std::vector<double> stress_pressure; // (s11 + s22)/2 / p
  std::vector<double> stress_deviator; // (s11 - s22) / p
  std::vector<double> stress_shear;    // s12 / p
  std::vector<double> velocity_x;      // fluctuating u1 / d_mean (per unit strain)
  std::vector<double> velocity_y;      // fluctuating u2 / d_mean
  std::vector<double> spin;            // w, rad per unit strain
};

struct VoidMicro {
  std::vector<int> face;               // face index in the Topology
  std::vector<int> valence;
  std::vector<double> void_ratio;      // e_v = (A_v - A_s)/A_s
  std::vector<double> area;            // A_v / d_mean^2 (auxiliary, weights)
  std::vector<double> dilation;        // L11 + L22 (per unit strain)
  std::vector<double> compression;     // L11 - L22
  std::vector<double> shear;           // L12 + L21
  std::vector<double> rotation;        // L12 - L21
};

struct ContactMicro {
  std::vector<int> contact;            // index in Snapshot::contacts
  std::vector<std::array<int, 2>> pair;
  std::vector<double> orientation;     // angle of n in [0, pi), rad
  std::vector<double> normal_force;    // fn / (p d_mean)
  std::vector<double> tangential_force;// ft / (p d_mean)
  std::vector<double> slip_rate;       // u_t / d_mean
  std::vector<double> rolling_rate;    // u_r / d_mean
  std::vector<double> rigid_rotation_rate;  // w_rig, rad per unit strain
  std::vector<double> normal_rate;     // u_n / d_mean
  std::vector<std::array<int, 2>> journal;  // (m_a <= m_b), 0 on a wrapping side
  std::vector<int> sliding;            // 1 = sliding
};

struct Bulk {
  Mat2 stress = Mat2::Zero();          // (1/A) sum_c l (x) f over all contacts, force/length
  double p = 0, q = 0, q_over_p = 0;   // p = (s11+s22)/2, q = s11 - s22
  double void_ratio = 0;               // (A - A_solid)/A_solid, all particles
  double coordination = 0;             // 2M/N, all particles and contacts
  double coordination_rattler_free = 0;// 2M'/N'
  Mat2 fabric = Mat2::Zero();          // (1/M') sum n (x) n over links
  double fabric_anisotropy = 0;        // F11 - F22
  double rattler_fraction = 0;         // (N - N')/N
  double sliding_fraction = 0;         // sliding links / M'
  double d_mean = 0;                   // mean diameter, length
  Mat2 velocity_gradient = Mat2::Zero();  // C H^-1 (per unit strain), NaN if no movements
};

struct Identities {
  // ||sum_p A_p sigma_p - A sigma_bulk|| / (A ||sigma_bulk||), over all particles (rattlers too).
  double particle_stress = 0;
  // ||sum_f A_f L_f - A L_bulk|| / (A ||L_bulk||) (absolute / A if L_bulk = 0) over the voids
  // and the outer faces of finite clusters; NaN without movements. Exact when the faces tile
  // the cell (Invariants::tiled); winding faces have no polygon and are left out.
  double void_velocity_gradient = 0;
  // max over links of |change| of slip / rolling (normalised by d_mean) under a superimposed
  // rigid spin Options::spin_check; NaN without movements.
  double spin_slip = 0, spin_rolling = 0;
  // ||sigma_bulk(contacts) - Snapshot::stress|| / ||sigma_bulk|| (recorded stress may include
  // a kinetic part; reported only).
  double recorded_stress = 0;
};

struct Micro {
  bool has_movements = false;
  ParticleMicro particles;
  VoidMicro voids;
  ContactMicro contacts;
  Bulk bulk;
  Identities identities;
};

// ---- building blocks (each testable alone) ----

// Particle stress (Bagi 1996), compression positive: sigma_p = (1/A_p) sum_c a_p n (x) f,
// a_p = r_p - delta/2 (contact point at mid-overlap, delta = r_i + r_j - |l|), A_p = pi r_p^2,
// over every contact of p. Returns one tensor per particle (rattlers included).
std::vector<Mat2> particle_stresses(const Assembly& a, const std::vector<Contact>& contacts);

// Velocity gradient of a polygon by Green's theorem (counter-clockwise vertices X_k with
// velocities V_k, closed: vertex m = vertex 0):
//   L = (1/A) sum_k 1/2 (V_k + V_{k+1}) (x) (dX2, -dX1),  dX = X_{k+1} - X_k.
// Exact for affine fields V = L X + c. Returns L; writes the area if non-null.
Mat2 polygon_velocity_gradient(const std::vector<Vec2>& X, const std::vector<Vec2>& V,
                               double* area = nullptr);

// Contact movements (Kuhn & Bagi 2004), 2D. dv = relative velocity of q's centre w.r.t. p's
// (image-aware), l = branch vector p -> q, a_p, a_q contact radii, w_p, w_q rotation rates.
struct ContactMovement {
  double rigid_rotation = 0;  // w_rig = (dv . t)/|l|
  double slip = 0;            // u_t = dv . t - (a_p w_p + a_q w_q)
  double rolling = 0;         // u_r = 1/2 [(a_p - a_q) w_rig - a_p w_p + a_q w_q]
  double normal = 0;          // u_n = dv . n
};
ContactMovement contact_movement(const Vec2& dv, const Vec2& l, double a_p, double a_q,
                                 double w_p, double w_q);

// Kinematics of a snapshot per MovementSource; returns false (and leaves k empty) for kSkip
// when there are no movements; throws MicroError for kRequire / impossible kVelocity.
bool snapshot_kinematics(const Snapshot& s, MovementSource src, const std::string& label,
                         Kinematics& k);

// Mean diameter (number average).
double mean_diameter(const Assembly& a);

// ---- everything for one snapshot ----
// Throws MicroError naming `label` on bad input: NaN/inf forces or overlaps, an empty contact
// list, non-positive mean stress (no normalisation possible), topology of another snapshot,
// missing movements under kRequire.
Micro extract_micro(const Snapshot& s, const topology::Topology& topo,
                    const std::string& label = "snapshot", const Options& options = {});

}  // namespace gran::micro

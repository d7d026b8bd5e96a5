// Names, units, normalisations and definitions of the stored micro quantities: the one table
// that extract-micro writes as dataset attributes and that QUANTITIES.md documents. Dataset
// names are STABLE (downstream tools select by them); add, never rename.
#pragma once
#include <array>
#include <string_view>

namespace gran::micro {

struct QuantityInfo {
  std::string_view group;          // particles | voids | contacts
  std::string_view name;           // dataset name under /micro/<group>/
  std::string_view kind;           // configuration | force | movement | auxiliary
  std::string_view unit;           // after normalisation ("1" = dimensionless)
  std::string_view normalisation;  // what the raw value was divided by
  std::string_view description;    // formula and conventions
};

inline constexpr std::array<QuantityInfo, 27> kQuantities{{
    // ---- particles (non-rattlers)
    {"particles", "id", "auxiliary", "1", "", "particle index in the trajectory frame"},
    {"particles", "coordination", "configuration", "1", "",
     "number of links of the particle (contacts with other non-rattlers)"},
    {"particles", "stress_pressure", "force", "1", "p",
     "(s11 + s22)/2 of the particle stress sigma_p = (1/A_p) sum_c a_p n (x) f (Bagi 1996), "
     "a_p = r_p - delta/2, A_p = pi r_p^2, compression positive"},
    {"particles", "stress_deviator", "force", "1", "p", "s11 - s22 of the particle stress"},
    {"particles", "stress_shear", "force", "1", "p",
     "(s12 + s21)/2 of the particle stress"},
    {"particles", "velocity_x", "movement", "1", "d_mean (per unit strain)",
     "horizontal fluctuating movement (u1 - (L x)_1 - mean) / d_mean, u = du/d_eps, L = C H^-1"},
    {"particles", "velocity_y", "movement", "1", "d_mean (per unit strain)",
     "vertical fluctuating movement (u2 - (L x)_2 - mean) / d_mean"},
    {"particles", "spin", "movement", "rad", "per unit strain",
     "rotation rate dtheta/d_eps, counter-clockwise positive"},
    // ---- voids (faces with flag 0)
    {"voids", "face", "auxiliary", "1", "", "face index in the voids file frame"},
    {"voids", "valence", "configuration", "1", "", "number of links around the void"},
    {"voids", "void_ratio", "configuration", "1", "",
     "e_v = (A_v - A_s)/A_s, A_v polygon of centres, A_s = 1/2 sum alpha_k r_k^2"},
    {"voids", "area", "auxiliary", "1", "d_mean^2", "A_v / d_mean^2 (weights)"},
    {"voids", "dilation", "movement", "1", "per unit strain",
     "L11 + L22 of the void velocity gradient (Green's theorem over the polygon of centres, "
     "image velocities u + C*shift); extension positive"},
    {"voids", "compression", "movement", "1", "per unit strain", "L11 - L22 of the void velocity gradient"},
    {"voids", "shear", "movement", "1", "per unit strain", "L12 + L21 (transverse shear), L_ij = d v_i / d x_j"},
    {"voids", "rotation", "movement", "1", "per unit strain",
     "L12 - L21 (= -2 x counter-clockwise spin of the void)"},
    // ---- contacts (links between non-rattlers)
    {"contacts", "contact", "auxiliary", "1", "", "contact index in the trajectory frame"},
    {"contacts", "pair", "auxiliary", "1", "", "particles (i < j), shape [M][2]"},
    {"contacts", "orientation", "configuration", "rad", "",
     "angle of the normal n = l/|l| in [0, pi) (mod pi)"},
    {"contacts", "journal", "configuration", "1", "",
     "contact journal: valences (m_a <= m_b) of the two voids the link separates, shape [M][2]; "
     "0 = a flagged (wrapping) face"},
    {"contacts", "normal_force", "force", "1", "p d_mean", "f_n (repulsive positive)"},
    {"contacts", "tangential_force", "force", "1", "p d_mean",
     "f_t along t = (-n2, n1), force by i on j (sign independent of the pair order)"},
    {"contacts", "slip_rate", "movement", "1", "d_mean (per unit strain)",
     "u_t = dv.t - (a_i w_i + a_j w_j) (Kuhn & Bagi 2004), objective"},
    {"contacts", "rolling_rate", "movement", "1", "d_mean (per unit strain)",
     "u_r = 1/2 [(a_i - a_j) w_rig - a_i w_i + a_j w_j] along t of the pair (i < j), objective"},
    {"contacts", "rigid_rotation_rate", "movement", "rad", "per unit strain", "w_rig = dv.t / |l|"},
    {"contacts", "normal_rate", "movement", "1", "d_mean (per unit strain)",
     "u_n = dv.n (approach negative), dv = u_j + C shift - u_i"},
    {"contacts", "sliding", "auxiliary", "1", "", "1 if the contact was sliding (|f_t| = mu f_n)"},
}};

// Joint quantities selectable by name downstream (study.md section 4, "joint distributions").
struct JointInfo {
  std::string_view name;  // "<group>/<joint>"
  std::array<std::string_view, 4> members;  // empty = unused
};

inline constexpr std::array<JointInfo, 5> kJoints{{
    {"particles/stress", {"stress_pressure", "stress_deviator", "stress_shear", ""}},
    {"particles/velocity", {"velocity_x", "velocity_y", "spin", ""}},
    {"voids/rates", {"dilation", "compression", "shear", "rotation"}},
    {"contacts/force", {"normal_force", "tangential_force", "", ""}},
    {"contacts/movement", {"slip_rate", "rolling_rate", "rigid_rotation_rate", ""}},
}};

inline const QuantityInfo* find_quantity(std::string_view group, std::string_view name) {
  for (const auto& q : kQuantities)
    if (q.group == group && q.name == name) return &q;
  return nullptr;
}

}  // namespace gran::micro

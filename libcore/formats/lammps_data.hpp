// LAMMPS data files, atom_style sphere, 2D (interoperability, data-model.md): export an assembly
// so LAMMPS can run the same specimen (../shared/peers/lammps/in.bench), and import one written
// by LAMMPS's write_data command (ours mirror its read_data/write_data). Columns:
// `id type diameter density x y z ix iy iz`; Velocities: `id vx vy vz wx wy wz`.
// 2D density quirk of LAMMPS 29Sep2021 (peers/lammps/README.md): it converts density to mass with
// the SPHERE volume even in 2D, so we write density = m / (4/3 pi r^3) and read m back the same way.
// LAMMPS type = species + 1. Contacts are not carried (LAMMPS rebuilds them; history starts at 0).
#pragma once
#include <string>

#include "model/model.hpp"

namespace gran::lammps {

std::string data_text(const Assembly& a, const std::string& title);
void write_data(const std::string& path, const Assembly& a, const std::string& title);
// Throws DataError(path, "line K: what") on malformed input. Positions are shifted so the cell
// starts at the origin and wrapped into it; image flags are kept.
Assembly read_data(const std::string& path);

}  // namespace gran::lammps

#include "formats/lammps_data.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "base/errors.hpp"
#include "io/atomic_file.hpp"

namespace gran::lammps {
namespace {
double sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }
}  // namespace

std::string data_text(const Assembly& a, const std::string& title) {
  if (a.cell.H(0, 1) != 0.0 || a.cell.H(1, 0) != 0.0)
    throw DataError("LAMMPS export supports rectangular cells only");
  std::ostringstream o;
  o << std::setprecision(17);
  o << "LAMMPS data file (atom_style sphere, 2D): " << title << "\n\n"
    << a.size() << " atoms\n2 atom types\n\n"
    << 0.0 << " " << a.cell.H(0, 0) << " xlo xhi\n"
    << 0.0 << " " << a.cell.H(1, 1) << " ylo yhi\n"
    << -0.8 << " " << 0.8 << " zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < a.size(); ++i) {
    double r = a.radius[i];
    int sp = a.species.empty() ? 0 : a.species[i];
    Image im = a.image.empty() ? Image{0, 0} : a.image[i];
    o << i + 1 << " " << sp + 1 << " " << 2 * r << " " << a.mass[i] / sphere_volume(r) << " "
      << a.position[i].x() << " " << a.position[i].y() << " 0 " << im[0] << " " << im[1] << " 0\n";
  }
  o << "\nVelocities\n\n";
  for (std::size_t i = 0; i < a.size(); ++i) {
    Vec2 v = a.velocity.empty() ? Vec2::Zero() : a.velocity[i];
    double w = a.angular_velocity.empty() ? 0.0 : a.angular_velocity[i];
    o << i + 1 << " " << v.x() << " " << v.y() << " 0 0 0 " << w << "\n";
  }
  return o.str();
}

void write_data(const std::string& path, const Assembly& a, const std::string& title) {
  io::write_text_atomic(path, data_text(a, title));
}

Assembly read_data(const std::string& path) {
  std::istringstream in(io::read_text(path));
  std::string line;
  long natoms = -1, lineno = 0;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  bool hx = false, hy = false;
  struct Row { int type; double d, rho, x, y; int ix, iy; };
  std::map<long, Row> atoms;
  std::map<long, std::array<double, 3>> vels;
  std::string section;
  auto bad = [&](const std::string& what) { throw DataError(path, "line " + std::to_string(lineno) + ": " + what); };
  std::getline(in, line); ++lineno;  // title line
  while (std::getline(in, line)) {
    ++lineno;
    auto hash = line.find('#');
    std::string body = hash == std::string::npos ? line : line.substr(0, hash);
    std::istringstream ls(body);
    std::string first;
    if (!(ls >> first)) continue;
    if (first == "Atoms" || first == "Velocities") { section = first; continue; }
    if (std::isalpha(static_cast<unsigned char>(first[0]))) { section = "skip:" + first; continue; }
    if (section.empty()) {  // header keywords
      std::istringstream hs(body);
      double v1 = 0, v2 = 0;
      std::string k1, k2;
      if (body.find("atoms") != std::string::npos && body.find("types") == std::string::npos) {
        hs >> natoms;
        if (!hs || natoms < 0) bad("bad atom count");
      } else if (body.find("xlo") != std::string::npos) {
        hs >> v1 >> v2; if (!hs) bad("bad xlo xhi"); xlo = v1; xhi = v2; hx = true;
      } else if (body.find("ylo") != std::string::npos) {
        hs >> v1 >> v2; if (!hs) bad("bad ylo yhi"); ylo = v1; yhi = v2; hy = true;
      } else if (body.find("xy xz yz") != std::string::npos) {
        hs >> v1; if (v1 != 0.0) bad("triclinic boxes are not supported");
      }
      continue;
    }
    std::istringstream rs(body);
    if (section == "Atoms") {
      long id; Row r{}; double z;
      rs >> id >> r.type >> r.d >> r.rho >> r.x >> r.y >> z;
      if (!rs) bad("expected 'id type diameter density x y z [ix iy iz]' (atom_style sphere)");
      if (!(rs >> r.ix >> r.iy)) { r.ix = 0; r.iy = 0; }
      if (!(r.d > 0) || !std::isfinite(r.d)) bad("non-positive diameter");
      if (!(r.rho > 0) || !std::isfinite(r.rho)) bad("non-positive density");
      if (!std::isfinite(r.x) || !std::isfinite(r.y)) bad("non-finite position");
      if (!atoms.emplace(id, r).second) bad("duplicate atom id " + std::to_string(id));
    } else if (section == "Velocities") {
      long id; double vx, vy, vz, wx, wy, wz;
      rs >> id >> vx >> vy >> vz >> wx >> wy >> wz;
      if (!rs) bad("expected 'id vx vy vz wx wy wz'");
      if (!std::isfinite(vx) || !std::isfinite(vy) || !std::isfinite(wz)) bad("non-finite velocity");
      vels[id] = {vx, vy, wz};
    }
  }
  if (natoms < 0) throw DataError(path, "no 'N atoms' header: not a LAMMPS data file");
  if (!hx || !hy) throw DataError(path, "missing xlo xhi / ylo yhi");
  if (static_cast<long>(atoms.size()) != natoms)
    throw DataError(path, "header says " + std::to_string(natoms) + " atoms, Atoms section has " + std::to_string(atoms.size()));
  if (natoms < 2) throw DataError(path, "an assembly needs at least 2 particles");
  const double Lx = xhi - xlo, Ly = yhi - ylo;
  if (!(Lx > 0) || !(Ly > 0)) throw DataError(path, "empty box");
  if (!std::isfinite(xlo) || !std::isfinite(ylo) || !std::isfinite(Lx) || !std::isfinite(Ly))
    throw DataError(path, "non-finite box bounds");
  Assembly a;
  a.cell.H << Lx, 0, 0, Ly;
  // Species from diameter rank: the smaller diameter is species 0 (types may be numbered either way).
  double dmin = 1e300;
  for (auto& [id, r] : atoms) dmin = std::min(dmin, r.d);
  for (auto& [id, r] : atoms) {
    double rad = 0.5 * r.d;
    double m = r.rho * sphere_volume(rad);  // LAMMPS 2D quirk: sphere volume
    const double inertia = 0.5 * m * rad * rad;
    if (!(m > 0) || !std::isfinite(m) || !(inertia > 0) || !std::isfinite(inertia))
      throw DataError(path, "atom " + std::to_string(id) + ": diameter and density give a zero or non-finite mass or inertia");
    double sx = (r.x - xlo) / Lx, sy = (r.y - ylo) / Ly;
    // wrapped into the box; an atom millions of box lengths away is a corrupt file, and its
    // image count must fit an int
    if (!(std::abs(sx) < 1e6) || !(std::abs(sy) < 1e6) || std::abs(static_cast<long>(r.ix)) > 1000000000L ||
        std::abs(static_cast<long>(r.iy)) > 1000000000L)
      throw DataError(path, "atom " + std::to_string(id) + " lies implausibly far outside the box");
    int wx = static_cast<int>(std::floor(sx)), wy = static_cast<int>(std::floor(sy));
    sx -= wx; sy -= wy;
    a.radius.push_back(rad);
    a.mass.push_back(m);
    a.inertia.push_back(inertia);
    a.species.push_back(r.d > dmin * (1 + 1e-9) ? kLarge : kSmall);
    a.position.emplace_back(sx * Lx, sy * Ly);
    a.image.push_back({r.ix + wx, r.iy + wy});
    auto v = vels.find(id);
    a.velocity.emplace_back(v == vels.end() ? 0.0 : v->second[0], v == vels.end() ? 0.0 : v->second[1]);
    a.angular_velocity.push_back(v == vels.end() ? 0.0 : v->second[2]);
    a.rotation.push_back(0.0);
  }
  return a;
}

}  // namespace gran::lammps

// Micro quantities, bulk measures and identities (see micro.hpp and QUANTITIES.md).
#include "micro/micro.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "geometry/bulk.hpp"

namespace gran::micro {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(const std::string& label, const std::string& what) {
  throw MicroError(label + ": " + what);
}

inline Vec2 perp_out(const Vec2& dX) { return Vec2(dX.y(), -dX.x()); }  // outward normal * ds (ccw)

inline double fro(const Mat2& m) { return m.norm(); }

}  // namespace

double mean_diameter(const Assembly& a) {
  if (a.size() == 0) return 0;
  double s = 0;
  for (double r : a.radius) s += 2 * r;
  return s / static_cast<double>(a.size());
}

std::vector<Mat2> particle_stresses(const Assembly& a, const std::vector<Contact>& contacts) {
  std::vector<Mat2> s(a.size(), Mat2::Zero());
  for (const Contact& c : contacts) {
    const Vec2 l = geometry::branch(a, c);
    const double len = l.norm();
    const Vec2 n = l / len;
    const Vec2 f = geometry::contact_force(l, c);
    const double delta = a.radius[c.i] + a.radius[c.j] - len;  // geometric overlap
    // Bagi (1996): both particles receive a_p n (x) f (force on p is -f for i, +f for j, and
    // the centre-to-contact vector is +a_i n for i, -a_j n for j); a_i + a_j = |l|.
    const Mat2 nf = n * f.transpose();
    s[c.i] += (a.radius[c.i] - 0.5 * delta) * nf;
    s[c.j] += (a.radius[c.j] - 0.5 * delta) * nf;
  }
  for (std::size_t p = 0; p < a.size(); ++p) s[p] /= M_PI * a.radius[p] * a.radius[p];
  return s;
}

Mat2 polygon_velocity_gradient(const std::vector<Vec2>& X, const std::vector<Vec2>& V,
                               double* area_out) {
  const std::size_t m = X.size();
  Mat2 G = Mat2::Zero();
  double twice_area = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t k1 = (k + 1) % m;
    const Vec2 dX = X[k1] - X[k];
    G += 0.5 * (V[k] + V[k1]) * perp_out(dX).transpose();
    twice_area += X[k].x() * X[k1].y() - X[k].y() * X[k1].x();
  }
  const double area = 0.5 * twice_area;
  if (area_out) *area_out = area;
  return G / area;
}

ContactMovement contact_movement(const Vec2& dv, const Vec2& l, double a_p, double a_q,
                                 double w_p, double w_q) {
  const double len = l.norm();
  const Vec2 n = l / len;
  const Vec2 t(-n.y(), n.x());
  ContactMovement m;
  m.rigid_rotation = dv.dot(t) / len;
  m.slip = dv.dot(t) - (a_p * w_p + a_q * w_q);
  m.rolling = 0.5 * ((a_p - a_q) * m.rigid_rotation - a_p * w_p + a_q * w_q);
  m.normal = dv.dot(n);
  return m;
}

bool snapshot_kinematics(const Snapshot& s, MovementSource src, const std::string& label,
                         Kinematics& k) {
  const std::size_t n = s.assembly.size();
  k = Kinematics{};
  if (s.has_movements()) {
    if (s.displacement_rate.size() != n || s.rotation_rate.size() != n)
      fail(label, "movement arrays do not match the number of particles");
    k.u = s.displacement_rate;
    k.w = s.rotation_rate;
    k.cell_rate = s.cell_rate;
  } else if (src == MovementSource::kRequire) {
    fail(label, "snapshot has no movements (movement_increment = 0); record movements or choose "
                "the velocity fallback or the documented skip");
  } else if (src == MovementSource::kSkip) {
    return false;
  } else {
    // d eps11/dt = -(dL1/dt)/L1_0 = -L11 L1/L1_0 = -L11 (1 - eps11) (study.md section 2).
    const double rate = std::abs(s.velocity_gradient(0, 0) * (1 - s.strain.x()));
    if (!(rate > 0) || !std::isfinite(rate))
      fail(label, "no movements and zero loading rate: velocities cannot be made per unit strain");
    if (s.assembly.velocity.size() != n || s.assembly.angular_velocity.size() != n)
      fail(label, "velocity arrays do not match the number of particles");
    k.u.resize(n);
    k.w.resize(n);
    for (std::size_t p = 0; p < n; ++p) {
      k.u[p] = s.assembly.velocity[p] / rate;
      k.w[p] = s.assembly.angular_velocity[p] / rate;
    }
    k.cell_rate = s.velocity_gradient * s.assembly.cell.H / rate;  // dH/dt = L H
  }
  for (std::size_t p = 0; p < n; ++p)
    if (!k.u[p].allFinite() || !std::isfinite(k.w[p])) {
      std::ostringstream os;
      os << "particle " << p << " has a non-finite movement";
      fail(label, os.str());
    }
  if (!k.cell_rate.allFinite()) fail(label, "non-finite cell rate");
  return true;
}

Micro extract_micro(const Snapshot& s, const topology::Topology& topo, const std::string& label,
                    const Options& opt) {
  const Assembly& a = s.assembly;
  const std::size_t n = a.size();
  if (topo.rattler.size() != n) fail(label, "topology does not belong to this snapshot (particle count)");
  if (s.contacts.empty()) fail(label, "empty contact list (no stress, no normalisation by p)");
  for (std::size_t c = 0; c < s.contacts.size(); ++c) {
    const Contact& k = s.contacts[c];
    if (k.i < 0 || k.j < 0 || static_cast<std::size_t>(k.i) >= n ||
        static_cast<std::size_t>(k.j) >= n || k.i == k.j) {
      std::ostringstream os;
      os << "contact " << c << " names particles (" << k.i << ", " << k.j << ") of " << n;
      fail(label, os.str());
    }
    if (!std::isfinite(k.fn) || !std::isfinite(k.ft) || !std::isfinite(k.overlap)) {
      std::ostringstream os;
      os << "contact " << c << " (" << k.i << ", " << k.j << ") has a non-finite force or overlap";
      fail(label, os.str());
    }
  }
  for (std::size_t l = 0; l < topo.link_contact.size(); ++l) {
    const int c = topo.link_contact[l];
    if (c < 0 || static_cast<std::size_t>(c) >= s.contacts.size() || s.contacts[c].i != topo.link_i[l] ||
        s.contacts[c].j != topo.link_j[l])
      fail(label, "topology does not belong to this snapshot (links)");
  }

  Micro out;
  Bulk& b = out.bulk;
  const double A = a.cell.area();
  b.stress = geometry::bulk_stress(a, s.contacts);
  b.p = geometry::mean_stress(b.stress);
  b.q = geometry::deviator_stress(b.stress);
  if (!(b.p > 0)) {
    std::ostringstream os;
    os << "non-positive mean stress p = " << b.p << " (quantities are normalised by p)";
    fail(label, os.str());
  }
  b.q_over_p = b.q / b.p;
  b.void_ratio = a.void_ratio();
  b.d_mean = mean_diameter(a);
  const int n_nodes = topo.inv.n_nodes, n_links = topo.inv.n_links;
  b.coordination = 2.0 * static_cast<double>(s.contacts.size()) / static_cast<double>(n);
  b.coordination_rattler_free = n_nodes > 0 ? 2.0 * n_links / n_nodes : 0.0;
  b.rattler_fraction = static_cast<double>(n - n_nodes) / static_cast<double>(n);
  const double p = b.p, dm = b.d_mean;

  Kinematics kin;
  out.has_movements = snapshot_kinematics(s, opt.movements, label, kin);
  const Mat2 Hinv = a.cell.H.inverse();
  const Mat2 Lb = out.has_movements ? Mat2(kin.cell_rate * Hinv) : Mat2::Constant(kNaN);
  b.velocity_gradient = Lb;

  // ---- particles ----
  const std::vector<Mat2> sp = particle_stresses(a, s.contacts);
  {
    Mat2 sum = Mat2::Zero();
    for (std::size_t q = 0; q < n; ++q) sum += M_PI * a.radius[q] * a.radius[q] * sp[q];
    out.identities.particle_stress = fro(sum - A * b.stress) / (A * fro(b.stress));
    out.identities.recorded_stress = fro(b.stress - s.stress) / fro(b.stress);
  }
  Vec2 mean_fluct = Vec2::Zero();
  if (out.has_movements && n_nodes > 0) {
    for (std::size_t q = 0; q < n; ++q)
      if (!topo.rattler[q]) mean_fluct += kin.u[q] - Lb * a.position[q];
    mean_fluct /= n_nodes;
  }
  ParticleMicro& P = out.particles;
  for (std::size_t q = 0; q < n; ++q) {
    if (topo.rattler[q]) continue;
    P.id.push_back(static_cast<int>(q));
    P.coordination.push_back(topo.degree[q]);
    P.stress_pressure.push_back(0.5 * (sp[q](0, 0) + sp[q](1, 1)) / p);
    P.stress_deviator.push_back((sp[q](0, 0) - sp[q](1, 1)) / p);
    // Symmetric part (s12 + s21)/2: the two differ only by the particle's moment imbalance.
    P.stress_shear.push_back(0.5 * (sp[q](0, 1) + sp[q](1, 0)) / p);
    if (out.has_movements) {
      // Fluctuation relative to the mean field: u - L_bulk x, mean over the nodes removed.
      const Vec2 fl = kin.u[q] - Lb * a.position[q] - mean_fluct;
      P.velocity_x.push_back(fl.x() / dm);
      P.velocity_y.push_back(fl.y() / dm);
      P.spin.push_back(kin.w[q]);
    } else {
      P.velocity_x.push_back(kNaN);
      P.velocity_y.push_back(kNaN);
      P.spin.push_back(kNaN);
    }
  }

  // ---- voids ----
  VoidMicro& V = out.voids;
  Mat2 sumAL = Mat2::Zero();
  std::vector<Vec2> X, U;
  for (int f = 0; f < topo.n_faces(); ++f) {
    if (topo.flag[f] & topology::kWinding) continue;  // open walk: no polygon
    // Outer faces of finite clusters (negative area) are not voids, but enter the identity:
    // the enclosing void covers the cluster's hull, the outer face subtracts it again.
    const bool is_void = topo.flag[f] == topology::kVoid;
    if (is_void) {
      V.face.push_back(f);
      V.valence.push_back(topo.valence[f]);
      V.void_ratio.push_back(topo.void_ratio[f]);
      V.area.push_back(topo.area[f] / (dm * dm));
    }
    if (!out.has_movements) {
      if (is_void)
        for (auto* v : {&V.dilation, &V.compression, &V.shear, &V.rotation}) v->push_back(kNaN);
      continue;
    }
    // Unwrapped polygon of centres; image velocities include the cell motion C * image.
    X.clear();
    U.clear();
    Vec2 x = a.position[topo.origin(topo.boundary[topo.face_start[f]])];
    Image img{0, 0};
    for (int r = topo.face_start[f]; r < topo.face_start[f + 1]; ++r) {
      const int h = topo.boundary[r];
      const int o = topo.origin(h);
      X.push_back(x);
      U.push_back(kin.u[o] + kin.cell_rate * Vec2(img[0], img[1]));
      const Image sh = topo.shift(h);
      x += a.position[topo.target(h)] + a.cell.image_offset(sh) - a.position[o];
      img[0] += sh[0];
      img[1] += sh[1];
    }
    double area = 0;
    const Mat2 L = polygon_velocity_gradient(X, U, &area);
    sumAL += area * L;
    if (!is_void) continue;
    V.dilation.push_back(L(0, 0) + L(1, 1));
    V.compression.push_back(L(0, 0) - L(1, 1));
    V.shear.push_back(L(0, 1) + L(1, 0));
    V.rotation.push_back(L(0, 1) - L(1, 0));
  }
  if (out.has_movements) {
    const double scale = fro(Lb) > 0 ? A * fro(Lb) : A;
    out.identities.void_velocity_gradient = fro(sumAL - A * Lb) / scale;
  } else {
    out.identities.void_velocity_gradient = kNaN;
  }

  // ---- contacts (links) ----
  ContactMicro& C = out.contacts;
  Mat2 fabric = Mat2::Zero();
  int sliding = 0;
  double dslip = 0, droll = 0;
  const double W = opt.spin_check;
  Mat2 J;
  J << 0, -1, 1, 0;  // rotation generator: spin W adds W J x to a velocity
  for (std::size_t k = 0; k < topo.link_contact.size(); ++k) {
    const int ci = topo.link_contact[k];
    const Contact& c = s.contacts[ci];
    const Vec2 l = geometry::branch(a, c);
    const double len = l.norm();
    const Vec2 nn = l / len;
    fabric += nn * nn.transpose();
    if (c.sliding) ++sliding;
    C.contact.push_back(ci);
    C.pair.push_back({c.i, c.j});
    double th = std::atan2(nn.y(), nn.x());
    if (th < 0) th += M_PI;
    if (th >= M_PI) th -= M_PI;
    C.orientation.push_back(th);
    C.normal_force.push_back(c.fn / (p * dm));
    C.tangential_force.push_back(c.ft / (p * dm));
    C.journal.push_back(topo.journal[k]);
    C.sliding.push_back(c.sliding ? 1 : 0);
    if (!out.has_movements) {
      for (auto* v : {&C.slip_rate, &C.rolling_rate, &C.rigid_rotation_rate, &C.normal_rate})
        v->push_back(kNaN);
      continue;
    }
    const double delta = a.radius[c.i] + a.radius[c.j] - len;
    const double ai = a.radius[c.i] - 0.5 * delta, aj = a.radius[c.j] - 0.5 * delta;
    const Vec2 dv = kin.u[c.j] + kin.cell_rate * Vec2(c.shift[0], c.shift[1]) - kin.u[c.i];
    const ContactMovement mv = contact_movement(dv, l, ai, aj, kin.w[c.i], kin.w[c.j]);
    C.slip_rate.push_back(mv.slip / dm);
    C.rolling_rate.push_back(mv.rolling / dm);
    C.rigid_rotation_rate.push_back(mv.rigid_rotation);
    C.normal_rate.push_back(mv.normal / dm);
    // Objectivity: superimpose a rigid spin W of the whole periodic assembly (cell included):
    // every velocity gains W J x, so dv gains W J l; every rotation rate gains W.
    const ContactMovement ms =
        contact_movement(dv + W * (J * l), l, ai, aj, kin.w[c.i] + W, kin.w[c.j] + W);
    dslip = std::max(dslip, std::abs(ms.slip - mv.slip) / dm);
    droll = std::max(droll, std::abs(ms.rolling - mv.rolling) / dm);
  }
  b.fabric = n_links > 0 ? Mat2(fabric / n_links) : Mat2::Zero();
  b.fabric_anisotropy = b.fabric(0, 0) - b.fabric(1, 1);
  b.sliding_fraction = n_links > 0 ? static_cast<double>(sliding) / n_links : 0.0;
  out.identities.spin_slip = out.has_movements ? dslip : kNaN;
  out.identities.spin_rolling = out.has_movements ? droll : kNaN;
  return out;
}

}  // namespace gran::micro

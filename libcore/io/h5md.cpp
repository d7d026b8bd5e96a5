#include "io/h5md.hpp"

#include <climits>
#include <cmath>
#include <sstream>

#include "cli/errors.hpp"
#include "cli/runner.hpp"
#include "io/atomic_file.hpp"
#include "io/csr.hpp"
#include "io/h5.hpp"

namespace gran::io {
namespace {

using json = nlohmann::json;
using cli::DataError;

const char* kUnitsNote =
    "reduced units: small-disk diameter d_s = 1 (length), 2D density rho = 1 (mass/area), "
    "target mean stress p0 = 1 (force/length); time = d_s sqrt(rho/p0)";
const char* kSignNote =
    "geomechanics: compressive stress and strain positive; x1 horizontal, x2 vertical; "
    "contact force f = fn n + ft t exerted by i on j, n from i to j, t = (-n2, n1)";

bool is_rectangular(const std::vector<Snapshot>& f) {
  for (auto& s : f)
    if (s.assembly.cell.H(0, 1) != 0.0 || s.assembly.cell.H(1, 0) != 0.0) return false;
  return true;
}

void put_mat(std::vector<double>& v, const Mat2& m) {
  v.push_back(m(0, 0)); v.push_back(m(0, 1)); v.push_back(m(1, 0)); v.push_back(m(1, 1));
}
Mat2 get_mat(const std::vector<double>& v, std::size_t k) {
  Mat2 m;
  m << v[4 * k], v[4 * k + 1], v[4 * k + 2], v[4 * k + 3];
  return m;
}

}  // namespace

void write_h5md_header(H5Writer& w, const std::string& creator) {
  w.create_group("/h5md");
  w.attr("/h5md", "version", std::vector<std::int32_t>{1, 1});
  w.attr("/h5md/author", "name", std::string("granular-toolkit user"));
  w.attr("/h5md/creator", "name", creator);
  w.attr("/h5md/creator", "version", std::string(cli::toolkit_version()));
  w.attr("/h5md/modules/granular", "version", std::vector<std::int32_t>{kGranularVersionMajor, kGranularVersionMinor});
  w.attr("/h5md/modules/granular", "units", std::string(kUnitsNote));
  w.attr("/h5md/modules/granular", "sign_convention", std::string(kSignNote));
}

void write_trajectory(const std::string& path, const Trajectory& t, const std::string& creator) {
  if (t.frames.empty()) throw DataError(path, "internal: trajectory without frames");
  const std::size_t T = t.frames.size();
  const std::size_t N = t.frames[0].assembly.size();
  for (auto& f : t.frames)
    if (f.assembly.size() != N) throw DataError(path, "internal: particle count changes between frames");
  const hsize_t hT = T, hN = N;

  H5Writer w(path);
  write_h5md_header(w, creator);

  // ---- frame clock
  std::vector<std::int64_t> step;
  std::vector<double> time;
  for (auto& f : t.frames) { step.push_back(f.step); time.push_back(f.time); }
  const std::string P = "/particles/all";
  w.write(P + "/position/step", step, {hT});
  w.write(P + "/position/time", time, {hT}, {"time", "", "d_s sqrt(rho/p0)"});
  auto link_clock = [&](const std::string& g) {
    w.link(P + "/position/step", g + "/step");
    w.link(P + "/position/time", g + "/time");
  };

  // ---- box
  w.attr(P + "/box", "dimension", std::vector<std::int32_t>{2});
  w.attr(P + "/box", "boundary", std::vector<std::string>{"periodic", "periodic"});
  {
    std::vector<double> edges;
    if (is_rectangular(t.frames)) {
      for (auto& f : t.frames) { edges.push_back(f.assembly.cell.H(0, 0)); edges.push_back(f.assembly.cell.H(1, 1)); }
      w.write(P + "/box/edges/value", edges, {hT, 2}, {"length", "", "cell edge lengths L1, L2"});
    } else {
      for (auto& f : t.frames) put_mat(edges, f.assembly.cell.H);
      w.write(P + "/box/edges/value", edges, {hT, 2, 2}, {"length", "", "cell matrix H, columns = cell vectors"});
    }
    link_clock(P + "/box/edges");
  }

  // ---- per-particle, time dependent
  std::vector<double> pos, vel, spin, rot, drate, rrate;
  std::vector<std::int32_t> img;
  bool any_mov = false;
  for (auto& f : t.frames) any_mov = any_mov || f.has_movements();
  for (auto& f : t.frames) {
    const Assembly& a = f.assembly;
    for (std::size_t i = 0; i < N; ++i) {
      pos.push_back(a.position[i].x()); pos.push_back(a.position[i].y());
      img.push_back(a.image.empty() ? 0 : a.image[i][0]); img.push_back(a.image.empty() ? 0 : a.image[i][1]);
      Vec2 v = a.velocity.empty() ? Vec2::Zero() : a.velocity[i];
      vel.push_back(v.x()); vel.push_back(v.y());
      spin.push_back(a.angular_velocity.empty() ? 0.0 : a.angular_velocity[i]);
      rot.push_back(a.rotation.empty() ? 0.0 : a.rotation[i]);
      if (any_mov) {
        bool m = f.has_movements();
        drate.push_back(m ? f.displacement_rate[i].x() : 0.0);
        drate.push_back(m ? f.displacement_rate[i].y() : 0.0);
        rrate.push_back(m ? f.rotation_rate[i] : 0.0);
      }
    }
  }
  w.write(P + "/position/value", pos, {hT, hN, 2}, {"length", "", "particle centres, wrapped into the cell"});
  w.write(P + "/image/value", img, {hT, hN, 2}, {"1", "", "periodic image: unwrapped = position + H image"});
  link_clock(P + "/image");
  w.write(P + "/velocity/value", vel, {hT, hN, 2}, {"length/time", "", "total velocity (affine L x + fluctuation) at the wrapped position"});
  link_clock(P + "/velocity");
  w.write(P + "/angular_velocity/value", spin, {hT, hN}, {"rad/time", "", "spin, counter-clockwise positive"});
  link_clock(P + "/angular_velocity");
  w.write(P + "/rotation/value", rot, {hT, hN}, {"rad", "", "accumulated rotation"});
  link_clock(P + "/rotation");
  if (any_mov) {
    w.write(P + "/displacement_rate/value", drate, {hT, hN, 2}, {"length", "du / d_eps", "total displacement over the movement increment, per unit strain (frames/movement_increment)"});
    link_clock(P + "/displacement_rate");
    w.write(P + "/rotation_rate/value", rrate, {hT, hN}, {"rad", "dtheta / d_eps", "rotation over the movement increment, per unit strain"});
    link_clock(P + "/rotation_rate");
  }

  // ---- per-particle constants (from frame 0)
  {
    const Assembly& a = t.frames[0].assembly;
    w.write(P + "/radius", a.radius, {hN}, {"length", "", "disk radius"});
    w.write(P + "/mass", a.mass, {hN}, {"mass", "", "rho pi r^2"});
    w.write(P + "/inertia", a.inertia.empty() ? std::vector<double>(N, 0.0) : a.inertia, {hN}, {"mass length^2", "", "moment of inertia m r^2 / 2"});
    std::vector<std::int32_t> sp(a.species.begin(), a.species.end());
    if (sp.empty()) sp.assign(N, 0);
    w.write(P + "/species", sp, {hN}, {"1", "", "0 small, 1 large"});
  }

  // ---- per-frame bulk state
  {
    std::vector<std::int32_t> phase;
    std::vector<double> strain, stress, L, Hd, dEps;
    for (auto& f : t.frames) {
      phase.push_back(f.phase);
      strain.push_back(f.strain.x()); strain.push_back(f.strain.y());
      put_mat(stress, f.stress); put_mat(L, f.velocity_gradient); put_mat(Hd, f.cell_rate);
      dEps.push_back(f.movement_increment);
    }
    w.link(P + "/position/step", "/frames/step");
    w.link(P + "/position/time", "/frames/time");
    w.write("/frames/phase", phase, {hT}, {"1", "", "0 preparation, 1 forward loading, 2 reversal"});
    w.write("/frames/strain", strain, {hT, 2}, {"1", "", "eps11, eps22 engineering, compression positive, from the cell before loading"});
    w.write("/frames/stress", stress, {hT, 2, 2}, {"force/length", "", "bulk contact stress (1/A) sum l (x) f, compression positive"});
    w.write("/frames/velocity_gradient", L, {hT, 2, 2}, {"1/time", "", "L = dH/dt H^-1"});
    w.write("/frames/cell_rate", Hd, {hT, 2, 2}, {"length", "dH / d_eps", "cell change over the movement increment per unit strain"});
    w.write("/frames/movement_increment", dEps, {hT}, {"1", "", "strain increment d_eps of the movements (0 = none recorded)"});
  }

  // ---- contacts, CSR over frames
  {
    std::vector<std::int64_t> offset{0};
    std::vector<std::int32_t> pair, cimg, sliding;
    std::vector<double> fn, ft, ov, ut;
    for (auto& f : t.frames) {
      for (auto& c : f.contacts) {
        pair.push_back(c.i); pair.push_back(c.j);
        cimg.push_back(c.shift[0]); cimg.push_back(c.shift[1]);
        fn.push_back(c.fn); ft.push_back(c.ft); ov.push_back(c.overlap); ut.push_back(c.ut);
        sliding.push_back(c.sliding ? 1 : 0);
      }
      offset.push_back(static_cast<std::int64_t>(fn.size()));
    }
    const hsize_t M = fn.size();
    w.link(P + "/position/step", "/contacts/step");
    w.link(P + "/position/time", "/contacts/time");
    w.write("/contacts/offset", offset, {hT + 1}, {"1", "", "contacts of frame k are rows offset[k] .. offset[k+1]-1"});
    w.write("/contacts/pair", pair, {M, 2}, {"1", "", "particle indices i < j"});
    w.write("/contacts/image", cimg, {M, 2}, {"1", "", "image of j seen from i: l = x_j + H image - x_i"});
    w.write("/contacts/normal_force", fn, {M}, {"force/length", "", "fn > 0 repulsive"});
    w.write("/contacts/tangential_force", ft, {M}, {"force/length", "", "ft along t = (-n2, n1), exerted by i on j"});
    w.write("/contacts/overlap", ov, {M}, {"length", "", "r_i + r_j - |l|"});
    w.write("/contacts/tangential_displacement", ut, {M}, {"length", "", "tangential spring elongation (contact history)"});
    w.write("/contacts/sliding", sliding, {M}, {"1", "", "1 if |ft| = mu fn"});
  }

  // ---- bulk series
  if (!t.series.empty()) {
    const hsize_t S = t.series.size();
    std::vector<std::int64_t> sstep;
    std::vector<std::int32_t> sphase;
    std::vector<double> stime, stress, strain, edges, e, z, fab, ke, ub, se;
    for (auto& b : t.series) {
      sstep.push_back(b.step); stime.push_back(b.time); sphase.push_back(b.phase);
      put_mat(stress, b.stress); put_mat(fab, b.fabric);
      strain.push_back(b.strain.x()); strain.push_back(b.strain.y());
      edges.push_back(b.edges.x()); edges.push_back(b.edges.y());
      e.push_back(b.void_ratio); z.push_back(b.coordination); ke.push_back(b.kinetic_energy);
      ub.push_back(b.unbalanced_force); se.push_back(b.servo_error);
    }
    const std::string O = "/observables";
    w.write(O + "/stress/step", sstep, {S});
    w.write(O + "/stress/time", stime, {S}, {"time", "", ""});
    auto obs = [&](const std::string& name, const std::vector<double>& v, Shape s, Attrs a) {
      w.write(O + "/" + name + "/value", v, s, a);
      w.link(O + "/stress/step", O + "/" + name + "/step");
      w.link(O + "/stress/time", O + "/" + name + "/time");
    };
    w.write(O + "/stress/value", stress, {S, 2, 2}, {"force/length", "", "bulk contact stress, compression positive"});
    w.write(O + "/phase/value", sphase, {S}, {"1", "", "0 preparation, 1 forward, 2 reversal"});
    w.link(O + "/stress/step", O + "/phase/step");
    w.link(O + "/stress/time", O + "/phase/time");
    obs("strain", strain, {S, 2}, {"1", "", "eps11, eps22, compression positive"});
    obs("edges", edges, {S, 2}, {"length", "", "cell edges L1, L2"});
    obs("void_ratio", e, {S}, {"1", "", "(A - A_solid) / A_solid"});
    obs("coordination", z, {S}, {"1", "", "2M/N over all particles"});
    obs("fabric", fab, {S, 2, 2}, {"1", "", "Satake fabric (1/M) sum n (x) n"});
    obs("kinetic_energy", ke, {S}, {"force length", "", "fluctuating translational + rotational kinetic energy"});
    obs("unbalanced_force", ub, {S}, {"1", "", "mean |net force| / mean |contact force|"});
    obs("servo_error", se, {S}, {"1", "", "p / p0 - 1"});
  }

  // ---- parameters and provenance
  if (t.parameters.is_object())
    for (auto& [tool, opts] : t.parameters.items()) w.write_string("/parameters/" + tool, opts.dump());
  w.write_string("/provenance", t.provenance.is_array() ? t.provenance.dump() : "[]",
                 {"", "", "JSON array, one record per tool run (data-model.md Provenance)"});
  w.commit();
}

void check_granular_file(const std::string& path) {
  H5Reader r(path);
  if (!r.exists("/h5md") || !r.has_attr("/h5md", "version"))
    throw DataError(path, "not an H5MD file (no /h5md group)");
  const auto hv = r.attr_ints("/h5md", "version");  // H5MD 1.x only: 2.0 may change the layout
  if (hv.size() != 2 || hv[0] != 1)
    throw DataError(path, "H5MD version " + (hv.empty() ? std::string("?") : std::to_string(hv[0]) +
                                             (hv.size() > 1 ? "." + std::to_string(hv[1]) : std::string())) +
                              " is not supported (this reader understands H5MD 1.x)");
  if (!r.exists("/h5md/modules/granular") || !r.has_attr("/h5md/modules/granular", "version"))
    throw DataError(path, "H5MD file without the granular module (not written by this toolkit?)");
  auto v = r.attr_ints("/h5md/modules/granular", "version");
  if (v.empty() || v[0] != kGranularVersionMajor)
    throw DataError(path, "granular module version " + (v.empty() ? std::string("?") : std::to_string(v[0])) +
                              " is not supported (this reader understands " + std::to_string(kGranularVersionMajor) + ".x)");
}

namespace {

Trajectory read_impl(const std::string& path, long only) {
  check_granular_file(path);
  H5Reader r(path);
  const std::string P = "/particles/all";
  Shape ps;
  r.require(P + "/position/value");
  ps = r.shape(P + "/position/value");
  if (ps.size() != 3 || ps[2] != 2) throw DataError(path, P + "/position/value must be [T][N][2]");
  const std::size_t T = ps[0], N = ps[1];
  if (T == 0) throw DataError(path, "no frames");
  std::size_t k0 = 0, k1 = T;
  if (only != LONG_MIN) {
    long k = only < 0 ? static_cast<long>(T) + only : only;
    if (k < 0 || k >= static_cast<long>(T))
      throw DataError(path, "frame " + std::to_string(only) + " out of range (file has " + std::to_string(T) + ")");
    k0 = static_cast<std::size_t>(k); k1 = k0 + 1;
  }
  auto expect = [&](const std::string& ds, Shape want) {
    Shape s = r.shape(ds);
    if (s != want) throw DataError(path, ds + " has an unexpected shape");
  };
  auto pos = r.read_double(P + "/position/value");
  auto img = r.read_int64(P + "/image/value"); expect(P + "/image/value", {T, N, 2});
  auto vel = r.read_double(P + "/velocity/value"); expect(P + "/velocity/value", {T, N, 2});
  auto spin = r.read_double(P + "/angular_velocity/value"); expect(P + "/angular_velocity/value", {T, N});
  std::vector<double> rot(T * N, 0.0);
  if (r.exists(P + "/rotation/value")) { rot = r.read_double(P + "/rotation/value"); expect(P + "/rotation/value", {T, N}); }
  bool mov = r.exists(P + "/displacement_rate/value");
  std::vector<double> drate, rrate;
  if (mov) {
    drate = r.read_double(P + "/displacement_rate/value"); expect(P + "/displacement_rate/value", {T, N, 2});
    rrate = r.read_double(P + "/rotation_rate/value"); expect(P + "/rotation_rate/value", {T, N});
  }
  auto step = r.read_int64(P + "/position/step"); expect(P + "/position/step", {T});
  auto time = r.read_double(P + "/position/time"); expect(P + "/position/time", {T});
  Shape es;
  auto edges = r.read_double(P + "/box/edges/value", &es);
  bool rect = es == Shape{T, 2};
  if (!rect && es != Shape{T, 2, 2}) throw DataError(path, "box/edges/value must be [T][2] or [T][2][2]");
  auto radius = r.read_double(P + "/radius"); expect(P + "/radius", {N});
  auto mass = r.read_double(P + "/mass"); expect(P + "/mass", {N});
  std::vector<double> inertia(N);
  if (r.exists(P + "/inertia")) { inertia = r.read_double(P + "/inertia"); expect(P + "/inertia", {N}); }
  else for (std::size_t i = 0; i < N; ++i) inertia[i] = 0.5 * mass[i] * radius[i] * radius[i];
  auto species = r.read_int64(P + "/species"); expect(P + "/species", {N});
  for (std::size_t i = 0; i < N; ++i) {
    if (!(radius[i] > 0) || !std::isfinite(radius[i])) throw DataError(path, "particle " + std::to_string(i) + " has a non-positive or non-finite radius");
    if (!(mass[i] > 0) || !std::isfinite(mass[i])) throw DataError(path, "particle " + std::to_string(i) + " has a non-positive or non-finite mass");
  }
  auto phase = r.read_int64("/frames/phase"); expect("/frames/phase", {T});
  auto strain = r.read_double("/frames/strain"); expect("/frames/strain", {T, 2});
  auto stress = r.read_double("/frames/stress"); expect("/frames/stress", {T, 2, 2});
  auto L = r.read_double("/frames/velocity_gradient"); expect("/frames/velocity_gradient", {T, 2, 2});
  auto Hd = r.read_double("/frames/cell_rate"); expect("/frames/cell_rate", {T, 2, 2});
  auto dEps = r.read_double("/frames/movement_increment"); expect("/frames/movement_increment", {T});
  auto off = r.read_int64("/contacts/offset"); expect("/contacts/offset", {T + 1});
  Shape cs = r.shape("/contacts/normal_force");
  if (cs.size() != 1) throw DataError(path, "/contacts/normal_force must be 1-D");
  const std::size_t M = cs[0];
  auto pair = r.read_int64("/contacts/pair"); expect("/contacts/pair", {M, 2});
  auto cimg = r.read_int64("/contacts/image"); expect("/contacts/image", {M, 2});
  auto fn = r.read_double("/contacts/normal_force");
  auto ft = r.read_double("/contacts/tangential_force"); expect("/contacts/tangential_force", {M});
  auto ov = r.read_double("/contacts/overlap"); expect("/contacts/overlap", {M});
  std::vector<double> ut(M, 0.0);
  if (r.exists("/contacts/tangential_displacement")) { ut = r.read_double("/contacts/tangential_displacement"); expect("/contacts/tangential_displacement", {M}); }
  auto sl = r.read_int64("/contacts/sliding"); expect("/contacts/sliding", {M});
  check_offsets(path, "/contacts/offset", off, T, M);

  Trajectory t;
  for (std::size_t k = k0; k < k1; ++k) {
    Snapshot s;
    s.step = step[k]; s.time = time[k]; s.phase = static_cast<int>(phase[k]);
    Assembly& a = s.assembly;
    if (rect) a.cell.H << edges[2 * k], 0.0, 0.0, edges[2 * k + 1];
    else a.cell.H = get_mat(edges, k);
    if (!(a.cell.area() > 0) || !a.cell.H.allFinite()) throw DataError(path, "frame " + std::to_string(k) + ": degenerate cell");
    a.radius = radius; a.mass = mass; a.inertia = inertia;
    a.species.assign(species.begin(), species.end());
    a.position.resize(N); a.image.resize(N); a.velocity.resize(N); a.angular_velocity.resize(N); a.rotation.resize(N);
    for (std::size_t i = 0; i < N; ++i) {
      std::size_t q = k * N + i;
      a.position[i] = Vec2(pos[2 * q], pos[2 * q + 1]);
      if (!a.position[i].allFinite()) throw DataError(path, "frame " + std::to_string(k) + ": particle " + std::to_string(i) + " has a non-finite position");
      a.image[i] = {static_cast<int>(img[2 * q]), static_cast<int>(img[2 * q + 1])};
      a.velocity[i] = Vec2(vel[2 * q], vel[2 * q + 1]);
      a.angular_velocity[i] = spin[q];
      a.rotation[i] = rot[q];
    }
    s.strain = Vec2(strain[2 * k], strain[2 * k + 1]);
    s.stress = get_mat(stress, k);
    s.velocity_gradient = get_mat(L, k);
    s.cell_rate = get_mat(Hd, k);
    s.movement_increment = dEps[k];
    if (mov && dEps[k] > 0) {
      s.displacement_rate.resize(N); s.rotation_rate.resize(N);
      for (std::size_t i = 0; i < N; ++i) {
        std::size_t q = k * N + i;
        s.displacement_rate[i] = Vec2(drate[2 * q], drate[2 * q + 1]);
        s.rotation_rate[i] = rrate[q];
      }
    } else {
      s.movement_increment = 0;
    }
    for (std::int64_t c = off[k]; c < off[k + 1]; ++c) {
      Contact ct;
      const std::int64_t pi = pair[2 * c], pj = pair[2 * c + 1];  // range-checked before the cast to int
      if (pi < 0 || pj < 0 || pi >= static_cast<std::int64_t>(N) || pj >= static_cast<std::int64_t>(N) || pi == pj)
        throw DataError(path, "frame " + std::to_string(k) + ": contact " + std::to_string(c - off[k]) + " names a missing particle (" +
                                  std::to_string(pi) + ", " + std::to_string(pj) + ")");
      ct.i = static_cast<int>(pi); ct.j = static_cast<int>(pj);
      ct.shift = {static_cast<int>(cimg[2 * c]), static_cast<int>(cimg[2 * c + 1])};
      ct.fn = fn[c]; ct.ft = ft[c]; ct.overlap = ov[c]; ct.ut = ut[c]; ct.sliding = sl[c] != 0;
      if (!std::isfinite(ct.fn) || !std::isfinite(ct.ft) || !std::isfinite(ct.overlap))
        throw DataError(path, "frame " + std::to_string(k) + ": contact " + std::to_string(c - off[k]) + " has a non-finite force or overlap");
      s.contacts.push_back(ct);
    }
    t.frames.push_back(std::move(s));
  }

  // bulk series (optional)
  const std::string O = "/observables";
  if (only == LONG_MIN && r.exists(O + "/stress/value")) {
    Shape ss = r.shape(O + "/stress/value");
    if (ss.size() != 3 || ss[1] != 2 || ss[2] != 2) throw DataError(path, O + "/stress/value must be [S][2][2]");
    const std::size_t S = ss[0];
    auto st = r.read_int64(O + "/stress/step");
    auto tm = r.read_double(O + "/stress/time");
    auto sv = r.read_double(O + "/stress/value");
    auto get = [&](const std::string& n, std::size_t width) {
      auto v = r.read_double(O + "/" + n + "/value");
      if (v.size() != S * width) throw DataError(path, O + "/" + n + " has an unexpected shape");
      return v;
    };
    auto ph = r.read_int64(O + "/phase/value");
    auto sn = get("strain", 2), ed = get("edges", 2), e = get("void_ratio", 1), z = get("coordination", 1),
         fb = get("fabric", 4), ke = get("kinetic_energy", 1), ub = get("unbalanced_force", 1), se = get("servo_error", 1);
    if (st.size() != S || tm.size() != S || ph.size() != S) throw DataError(path, "observables have inconsistent lengths");
    for (std::size_t k = 0; k < S; ++k) {
      BulkSample b;
      b.step = st[k]; b.time = tm[k]; b.phase = static_cast<int>(ph[k]);
      b.stress = get_mat(sv, k); b.strain = Vec2(sn[2 * k], sn[2 * k + 1]); b.edges = Vec2(ed[2 * k], ed[2 * k + 1]);
      b.void_ratio = e[k]; b.coordination = z[k]; b.fabric = get_mat(fb, k); b.kinetic_energy = ke[k];
      b.unbalanced_force = ub[k]; b.servo_error = se[k];
      t.series.push_back(b);
    }
  }
  if (r.exists("/parameters"))
    for (auto& name : r.list("/parameters")) {
      auto j = nlohmann::json::parse(r.read_string("/parameters/" + name), nullptr, false);
      if (j.is_discarded()) throw DataError(path, "/parameters/" + name + " is not valid JSON");
      t.parameters[name] = j;
    }
  if (r.exists("/provenance")) {
    auto j = nlohmann::json::parse(r.read_string("/provenance"), nullptr, false);
    if (!j.is_array()) throw DataError(path, "/provenance is not a JSON array");
    t.provenance = j;
  }
  return t;
}

}  // namespace

Trajectory read_trajectory(const std::string& path) { return read_impl(path, LONG_MIN); }
Trajectory read_frame(const std::string& path, long index) { return read_impl(path, index); }

void write_xdmf(const std::string& xdmf_path, const std::string& h5path, const Trajectory& t) {
  // ParaView reads the HDF5 arrays through hyperslabs: frame k of value[T][N][d].
  const std::size_t T = t.frames.size(), N = T ? t.frames[0].assembly.size() : 0;
  std::string h5 = h5path.substr(h5path.rfind('/') == std::string::npos ? 0 : h5path.rfind('/') + 1);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"trajectory\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  auto slab = [&](const std::string& ds, std::size_t k, std::size_t d) {
    std::ostringstream s;
    std::string dims = d > 1 ? std::to_string(N) + " " + std::to_string(d) : std::to_string(N);
    std::string full = d > 1 ? std::to_string(T) + " " + std::to_string(N) + " " + std::to_string(d)
                             : std::to_string(T) + " " + std::to_string(N);
    std::string start = d > 1 ? std::to_string(k) + " 0 0" : std::to_string(k) + " 0";
    std::string stride = d > 1 ? "1 1 1" : "1 1";
    std::string count = d > 1 ? "1 " + dims : "1 " + dims;
    s << "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << dims << "\">\n"
      << "      <DataItem Dimensions=\"3 " << (d > 1 ? 3 : 2) << "\" Format=\"XML\">" << start << " " << stride << " " << count << "</DataItem>\n"
      << "      <DataItem Dimensions=\"" << full << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << ds << "</DataItem>\n"
      << "     </DataItem>\n";
    return s.str();
  };
  for (std::size_t k = 0; k < T; ++k) {
    x << "   <Grid Name=\"frame" << k << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << t.frames[k].time << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\"/>\n"
      << "    <Geometry GeometryType=\"XY\">\n" << slab("/particles/all/position/value", k, 2) << "    </Geometry>\n"
      << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << N << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":/particles/all/radius</DataItem>\n"
      << "    </Attribute>\n"
      << "    <Attribute Name=\"angular_velocity\" AttributeType=\"Scalar\" Center=\"Node\">\n" << slab("/particles/all/angular_velocity/value", k, 1) << "    </Attribute>\n"
      << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomic(xdmf_path, x.str());
}

}  // namespace gran::io

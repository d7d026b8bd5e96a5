#include "formats/h5md.hpp"

#include <climits>
#include <cmath>
#include <sstream>

#include "base/errors.hpp"
#include "base/version.hpp"
#include "io/atomic_file.hpp"
#include "io/csr.hpp"
#include "io/h5.hpp"

namespace gran::h5md {
namespace {

using json = nlohmann::json;
using gran::DataError;
using io::Attrs;
using io::H5Reader;
using io::H5Writer;
using io::Shape;

const char* kUnitsNote =
    "reduced units: small-disk diameter d_s = 1 (length), 2D density rho = 1 (mass/area), "
    "target mean stress p0 = 1 (force/length); time t0 = d_s sqrt(rho/p0)";
// H5MD units module (modules/units): the `unit` attribute of a dataset is a unit string, symbols
// with integer powers separated by spaces ("d_s t0-1"); our symbols are the reduced units above.
const char* kUnitSystem = "granular reduced units: d_s (length), rho (mass/area), p0 (force/length), t0 = d_s sqrt(rho/p0) (time), rad";
const char* kSignNote =
    "geomechanics: compressive stress and strain positive; x1 horizontal, x2 vertical; "
    "contact force f = fn n + ft t exerted by i on j, n from i to j, t = (-n2, n1)";

// Chunk of a time series: one frame when a frame holds at least 4 KiB (positions of 256 disks),
// else as many frames as make 4 KiB, so that small per-frame rows do not make tiny chunks.
hsize_t frames_per_chunk(std::size_t values_per_frame) {
  const std::size_t bytes = 8 * std::max<std::size_t>(values_per_frame, 1);
  return static_cast<hsize_t>(std::max<std::size_t>(1, 4096 / bytes));
}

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

void write_header(H5Writer& w, const std::string& creator, const std::string& author) {
  w.create_group("/h5md");
  w.attr("/h5md", "version", std::vector<std::int32_t>{1, 1});
  w.attr("/h5md/author", "name", author.empty() ? std::string(kUnknownAuthor) : author);
  w.attr("/h5md/creator", "name", creator);
  w.attr("/h5md/creator", "version", std::string(toolkit_version()));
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
  write_header(w, creator, t.author);
  w.attr("/h5md/modules/units", "version", std::vector<std::int32_t>{1, 0});
  w.attr_vlen("/h5md/modules/units", "system", kUnitSystem);

  // time series: unlimited time axis, chunked by frame (frames_per_chunk)
  auto series = [&](const std::string& ds, const auto& v, Shape shape, const Attrs& a) {
    std::size_t per = 1;
    for (std::size_t k = 1; k < shape.size(); ++k) per *= shape[k];
    w.write_rows(ds, v, shape, frames_per_chunk(per), a);
  };

  // ---- frame clock
  std::vector<std::int64_t> step;
  std::vector<double> time;
  for (auto& f : t.frames) { step.push_back(f.step); time.push_back(f.time); }
  const std::string P = "/particles/all";
  series(P + "/position/step", step, {hT}, {});
  series(P + "/position/time", time, {hT}, {"t0", "", "time of the frame"});
  auto link_clock = [&](const std::string& g) {
    w.link(P + "/position/step", g + "/step");
    w.link(P + "/position/time", g + "/time");
  };

  // ---- box
  w.attr(P + "/box", "dimension", std::int32_t{2});
  w.attr(P + "/box", "boundary", std::vector<std::string>{"periodic", "periodic"});
  {
    std::vector<double> edges;
    if (is_rectangular(t.frames)) {
      for (auto& f : t.frames) { edges.push_back(f.assembly.cell.H(0, 0)); edges.push_back(f.assembly.cell.H(1, 1)); }
      series(P + "/box/edges/value", edges, {hT, 2}, {"d_s", "", "cell edge lengths L1, L2"});
    } else {
      for (auto& f : t.frames) put_mat(edges, f.assembly.cell.H);
      series(P + "/box/edges/value", edges, {hT, 2, 2}, {"d_s", "", "cell matrix H, columns = cell vectors"});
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
  series(P + "/position/value", pos, {hT, hN, 2}, {"d_s", "", "particle centres, wrapped into the cell"});
  series(P + "/image/value", img, {hT, hN, 2}, {"1", "", "periodic image: unwrapped = position + H image"});
  link_clock(P + "/image");
  series(P + "/velocity/value", vel, {hT, hN, 2}, {"d_s t0-1", "", "total velocity (affine L x + fluctuation) at the wrapped position"});
  link_clock(P + "/velocity");
  series(P + "/angular_velocity/value", spin, {hT, hN}, {"rad t0-1", "", "spin, counter-clockwise positive"});
  link_clock(P + "/angular_velocity");
  series(P + "/rotation/value", rot, {hT, hN}, {"rad", "", "accumulated rotation"});
  link_clock(P + "/rotation");
  if (any_mov) {
    series(P + "/displacement_rate/value", drate, {hT, hN, 2}, {"d_s", "du / d_eps", "total displacement over the movement increment, per unit strain (frames/movement_increment)"});
    link_clock(P + "/displacement_rate");
    series(P + "/rotation_rate/value", rrate, {hT, hN}, {"rad", "dtheta / d_eps", "rotation over the movement increment, per unit strain"});
    link_clock(P + "/rotation_rate");
  }

  // ---- per-particle constants (from frame 0)
  {
    const Assembly& a = t.frames[0].assembly;
    w.write(P + "/radius", a.radius, {hN}, {"d_s", "", "disk radius"});
    w.write(P + "/mass", a.mass, {hN}, {"rho d_s+2", "", "rho pi r^2"});
    w.write(P + "/inertia", a.inertia.empty() ? std::vector<double>(N, 0.0) : a.inertia, {hN}, {"rho d_s+4", "", "moment of inertia m r^2 / 2"});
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
    series("/frames/phase", phase, {hT}, {"1", "", "0 preparation, 1 forward loading, 2 reversal"});
    series("/frames/strain", strain, {hT, 2}, {"1", "", "eps11, eps22 engineering, compression positive, from the cell before loading"});
    series("/frames/stress", stress, {hT, 2, 2}, {"p0", "", "bulk contact stress (1/A) sum l (x) f, compression positive"});
    series("/frames/velocity_gradient", L, {hT, 2, 2}, {"t0-1", "", "L = dH/dt H^-1"});
    series("/frames/cell_rate", Hd, {hT, 2, 2}, {"d_s", "dH / d_eps", "cell change over the movement increment per unit strain"});
    series("/frames/movement_increment", dEps, {hT}, {"1", "", "strain increment d_eps of the movements (0 = none recorded)"});
  }

  // ---- contacts, CSR over frames; chunks of about one frame's contacts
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
    const hsize_t rows = std::max<hsize_t>(512, (M + hT - 1) / hT);
    w.link(P + "/position/step", "/contacts/step");
    w.link(P + "/position/time", "/contacts/time");
    series("/contacts/offset", offset, {hT + 1}, {"1", "", "contacts of frame k are rows offset[k] .. offset[k+1]-1"});
    w.write_rows("/contacts/pair", pair, {M, 2}, rows, {"1", "", "particle indices i < j"});
    w.write_rows("/contacts/image", cimg, {M, 2}, rows, {"1", "", "image of j seen from i: l = x_j + H image - x_i"});
    w.write_rows("/contacts/normal_force", fn, {M}, rows, {"p0 d_s", "", "fn > 0 repulsive"});
    w.write_rows("/contacts/tangential_force", ft, {M}, rows, {"p0 d_s", "", "ft along t = (-n2, n1), exerted by i on j"});
    w.write_rows("/contacts/overlap", ov, {M}, rows, {"d_s", "", "r_i + r_j - |l|"});
    w.write_rows("/contacts/tangential_displacement", ut, {M}, rows, {"d_s", "", "tangential spring elongation (contact history)"});
    w.write_rows("/contacts/sliding", sliding, {M}, rows, {"1", "", "1 if |ft| = mu fn"});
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
    series(O + "/stress/step", sstep, {S}, {});
    series(O + "/stress/time", stime, {S}, {"t0", "", ""});
    auto obs = [&](const std::string& name, const std::vector<double>& v, Shape s, Attrs a) {
      series(O + "/" + name + "/value", v, s, a);
      w.link(O + "/stress/step", O + "/" + name + "/step");
      w.link(O + "/stress/time", O + "/" + name + "/time");
    };
    series(O + "/stress/value", stress, {S, 2, 2}, {"p0", "", "bulk contact stress, compression positive"});
    series(O + "/phase/value", sphase, {S}, {"1", "", "0 preparation, 1 forward, 2 reversal"});
    w.link(O + "/stress/step", O + "/phase/step");
    w.link(O + "/stress/time", O + "/phase/time");
    obs("strain", strain, {S, 2}, {"1", "", "eps11, eps22, compression positive"});
    obs("edges", edges, {S, 2}, {"d_s", "", "cell edges L1, L2"});
    obs("void_ratio", e, {S}, {"1", "", "(A - A_solid) / A_solid"});
    obs("coordination", z, {S}, {"1", "", "2M/N over all particles"});
    obs("fabric", fab, {S, 2, 2}, {"1", "", "Satake fabric (1/M) sum n (x) n"});
    obs("kinetic_energy", ke, {S}, {"p0 d_s+2", "", "fluctuating translational + rotational kinetic energy"});
    obs("unbalanced_force", ub, {S}, {"1", "", "mean |net force| / mean |contact force|"});
    obs("servo_error", se, {S}, {"1", "", "p / p0 - 1"});
  }

  // ---- XDMF views: frame k of each particle array as a dataset of its own (no copy), because
  // ParaView's XDMF 3 readers crash on HyperSlab items and meshio reads whole datasets only
  {
    std::vector<std::int32_t> vertices(N);
    for (std::size_t i = 0; i < N; ++i) vertices[i] = static_cast<std::int32_t>(i);
    w.write("/xdmf/vertices", vertices, {hN, 1}, {"1", "", "polyvertex connectivity of the XDMF sidecars"});
  }
  for (std::size_t k = 0; k < T; ++k) {
    const std::string V = "/xdmf/frame" + std::to_string(k);
    w.write_row_view(P + "/position/value", k, V + "/position");
    w.write_row_view(P + "/velocity/value", k, V + "/velocity");
    w.write_row_view(P + "/angular_velocity/value", k, V + "/angular_velocity");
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
  // frames k0 .. k1-1 of a time series [T][...] (only their chunks are read); `want` is the
  // whole dataset's shape. Arrays below are indexed from k0.
  const hsize_t nk = k1 - k0;
  auto rows_d = [&](const std::string& ds, Shape want) {
    Shape s;
    auto v = r.read_double_rows(ds, k0, nk, &s);
    if (s != want) throw DataError(path, ds + " has an unexpected shape");
    return v;
  };
  auto rows_i = [&](const std::string& ds, Shape want) {
    Shape s;
    auto v = r.read_int64_rows(ds, k0, nk, &s);
    if (s != want) throw DataError(path, ds + " has an unexpected shape");
    return v;
  };
  auto pos = rows_d(P + "/position/value", {T, N, 2});
  auto img = rows_i(P + "/image/value", {T, N, 2});
  auto vel = rows_d(P + "/velocity/value", {T, N, 2});
  auto spin = rows_d(P + "/angular_velocity/value", {T, N});
  std::vector<double> rot(nk * N, 0.0);
  if (r.exists(P + "/rotation/value")) rot = rows_d(P + "/rotation/value", {T, N});
  bool mov = r.exists(P + "/displacement_rate/value");
  std::vector<double> drate, rrate;
  if (mov) {
    drate = rows_d(P + "/displacement_rate/value", {T, N, 2});
    rrate = rows_d(P + "/rotation_rate/value", {T, N});
  }
  auto step = rows_i(P + "/position/step", {T});
  auto time = rows_d(P + "/position/time", {T});
  Shape es = r.shape(P + "/box/edges/value");
  bool rect = es == Shape{T, 2};
  if (!rect && es != Shape{T, 2, 2}) throw DataError(path, "box/edges/value must be [T][2] or [T][2][2]");
  auto edges = r.read_double_rows(P + "/box/edges/value", k0, nk);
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
  auto phase = rows_i("/frames/phase", {T});
  auto strain = rows_d("/frames/strain", {T, 2});
  auto stress = rows_d("/frames/stress", {T, 2, 2});
  auto L = rows_d("/frames/velocity_gradient", {T, 2, 2});
  auto Hd = rows_d("/frames/cell_rate", {T, 2, 2});
  auto dEps = rows_d("/frames/movement_increment", {T});
  auto off = r.read_int64("/contacts/offset"); expect("/contacts/offset", {T + 1});
  Shape cs = r.shape("/contacts/normal_force");
  if (cs.size() != 1) throw DataError(path, "/contacts/normal_force must be 1-D");
  const std::size_t M = cs[0];
  io::check_offsets(path, "/contacts/offset", off, T, M);
  // contact rows of frames k0 .. k1-1 only; indices below are relative to c0
  const hsize_t c0 = static_cast<hsize_t>(off[k0]), nc = static_cast<hsize_t>(off[k1] - off[k0]);
  auto crows_d = [&](const std::string& ds, Shape want) {
    Shape s;
    auto v = r.read_double_rows(ds, c0, nc, &s);
    if (s != want) throw DataError(path, ds + " has an unexpected shape");
    return v;
  };
  auto crows_i = [&](const std::string& ds, Shape want) {
    Shape s;
    auto v = r.read_int64_rows(ds, c0, nc, &s);
    if (s != want) throw DataError(path, ds + " has an unexpected shape");
    return v;
  };
  auto pair = crows_i("/contacts/pair", {M, 2});
  auto cimg = crows_i("/contacts/image", {M, 2});
  auto fn = crows_d("/contacts/normal_force", {M});
  auto ft = crows_d("/contacts/tangential_force", {M});
  auto ov = crows_d("/contacts/overlap", {M});
  std::vector<double> ut(nc, 0.0);
  if (r.exists("/contacts/tangential_displacement")) ut = crows_d("/contacts/tangential_displacement", {M});
  auto sl = crows_i("/contacts/sliding", {M});

  Trajectory t;
  for (std::size_t k = k0; k < k1; ++k) {
    const std::size_t j = k - k0;  // index into the rows read
    Snapshot s;
    s.step = step[j]; s.time = time[j]; s.phase = static_cast<int>(phase[j]);
    Assembly& a = s.assembly;
    if (rect) a.cell.H << edges[2 * j], 0.0, 0.0, edges[2 * j + 1];
    else a.cell.H = get_mat(edges, j);
    if (!(a.cell.area() > 0) || !a.cell.H.allFinite()) throw DataError(path, "frame " + std::to_string(k) + ": degenerate cell");
    a.radius = radius; a.mass = mass; a.inertia = inertia;
    a.species.assign(species.begin(), species.end());
    a.position.resize(N); a.image.resize(N); a.velocity.resize(N); a.angular_velocity.resize(N); a.rotation.resize(N);
    for (std::size_t i = 0; i < N; ++i) {
      std::size_t q = j * N + i;
      a.position[i] = Vec2(pos[2 * q], pos[2 * q + 1]);
      if (!a.position[i].allFinite()) throw DataError(path, "frame " + std::to_string(k) + ": particle " + std::to_string(i) + " has a non-finite position");
      a.image[i] = {static_cast<int>(img[2 * q]), static_cast<int>(img[2 * q + 1])};
      a.velocity[i] = Vec2(vel[2 * q], vel[2 * q + 1]);
      a.angular_velocity[i] = spin[q];
      a.rotation[i] = rot[q];
    }
    s.strain = Vec2(strain[2 * j], strain[2 * j + 1]);
    s.stress = get_mat(stress, j);
    s.velocity_gradient = get_mat(L, j);
    s.cell_rate = get_mat(Hd, j);
    s.movement_increment = dEps[j];
    if (mov && dEps[j] > 0) {
      s.displacement_rate.resize(N); s.rotation_rate.resize(N);
      for (std::size_t i = 0; i < N; ++i) {
        std::size_t q = j * N + i;
        s.displacement_rate[i] = Vec2(drate[2 * q], drate[2 * q + 1]);
        s.rotation_rate[i] = rrate[q];
      }
    } else {
      s.movement_increment = 0;
    }
    for (std::int64_t cf = off[k]; cf < off[k + 1]; ++cf) {
      const std::int64_t c = cf - static_cast<std::int64_t>(c0);
      Contact ct;
      const std::int64_t pi = pair[2 * c], pj = pair[2 * c + 1];  // range-checked before the cast to int
      if (pi < 0 || pj < 0 || pi >= static_cast<std::int64_t>(N) || pj >= static_cast<std::int64_t>(N) || pi == pj)
        throw DataError(path, "frame " + std::to_string(k) + ": contact " + std::to_string(cf - off[k]) + " names a missing particle (" +
                                  std::to_string(pi) + ", " + std::to_string(pj) + ")");
      ct.i = static_cast<int>(pi); ct.j = static_cast<int>(pj);
      ct.shift = {static_cast<int>(cimg[2 * c]), static_cast<int>(cimg[2 * c + 1])};
      ct.fn = fn[c]; ct.ft = ft[c]; ct.overlap = ov[c]; ct.ut = ut[c]; ct.sliding = sl[c] != 0;
      if (!std::isfinite(ct.fn) || !std::isfinite(ct.ft) || !std::isfinite(ct.overlap))
        throw DataError(path, "frame " + std::to_string(k) + ": contact " + std::to_string(cf - off[k]) + " has a non-finite force or overlap");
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
  if (r.has_attr("/h5md/author", "name")) t.author = r.attr_string("/h5md/author", "name");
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

std::vector<double> path_strain_percent(const Trajectory& t) {
  std::vector<double> s;
  double acc = t.frames.empty() ? 0.0 : 100.0 * t.frames[0].strain.x();
  for (std::size_t k = 0; k < t.frames.size(); ++k) {
    if (k > 0) acc += 100.0 * std::abs(t.frames[k].strain.x() - t.frames[k - 1].strain.x());
    s.push_back(acc);
  }
  return s;
}

void write_xdmf(const std::string& xdmf_path, const std::string& h5path, const Trajectory& t, XdmfTime axis) {
  // Whole-dataset references only (the /xdmf views of write_trajectory): ParaView's Xdmf3 readers
  // crash on HyperSlab items and meshio does not read them.
  const std::size_t T = t.frames.size(), N = T ? t.frames[0].assembly.size() : 0;
  const std::string h5 = h5path.substr(h5path.rfind('/') == std::string::npos ? 0 : h5path.rfind('/') + 1);
  const std::vector<double> clock = axis == XdmfTime::strain ? path_strain_percent(t) : std::vector<double>{};
  std::ostringstream x;
  x.precision(17);
  auto hdf = [&](const std::string& dims, const std::string& type, int precision, const std::string& ds) {
    std::ostringstream d;
    d << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << precision
      << "\" Format=\"HDF\">" << h5 << ":" << ds << "</DataItem>";
    return d.str();
  };
  auto frame_name = [&](std::size_t k) {
    std::ostringstream n;
    n.precision(6);
    const int ph = t.frames[k].phase;
    n << "frame " << k << ": eps11 " << 100.0 * t.frames[k].strain.x() << " % ("
      << (ph == kForward ? "forward" : ph == kReverse ? "reverse" : "preparation") << ")";
    return n.str();
  };
  auto time_of = [&](std::size_t k) { return axis == XdmfTime::strain ? clock[k] : t.frames[k].time; };
  const std::string n = std::to_string(N);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  // the cell outline first: meshio's TimeSeriesReader reads the last temporal collection
  x << "  <Grid Name=\"cell\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < T; ++k) {
    const Mat2& H = t.frames[k].assembly.cell.H;
    x << "   <Grid Name=\"cell " << frame_name(k) << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << time_of(k) << "\"/>\n"
      << "    <Topology TopologyType=\"Quadrilateral\" NumberOfElements=\"1\">\n"
      << "     <DataItem Dimensions=\"1 4\" NumberType=\"Int\" Precision=\"4\" Format=\"XML\">0 1 2 3</DataItem>\n"
      << "    </Topology>\n"
      << "    <Geometry GeometryType=\"XY\">\n"
      << "     <DataItem Dimensions=\"4 2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 0 " << H(0, 0) << " " << H(1, 0)
      << " " << H(0, 0) + H(0, 1) << " " << H(1, 0) + H(1, 1) << " " << H(0, 1) << " " << H(1, 1) << "</DataItem>\n"
      << "    </Geometry>\n"
      << "   </Grid>\n";
  }
  x << "  </Grid>\n";
  x << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < T; ++k) {
    const std::string V = "/xdmf/frame" + std::to_string(k);
    x << "   <Grid Name=\"" << frame_name(k) << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << time_of(k) << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">\n"
      << "     " << hdf(n + " 1", "Int", 4, "/xdmf/vertices") << "\n"
      << "    </Topology>\n"
      << "    <Geometry GeometryType=\"XY\">\n     " << hdf(n + " 2", "Float", 8, V + "/position") << "\n    </Geometry>\n"
      << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
      << hdf(n, "Float", 8, "/particles/all/radius") << "\n    </Attribute>\n"
      << "    <Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
      << hdf(n, "Int", 4, "/particles/all/species") << "\n    </Attribute>\n"
      << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n     "
      << hdf(n + " 2", "Float", 8, V + "/velocity") << "\n    </Attribute>\n"
      << "    <Attribute Name=\"angular_velocity\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
      << hdf(n, "Float", 8, V + "/angular_velocity") << "\n    </Attribute>\n"
      << "    <Attribute Name=\"position\" AttributeType=\"Vector\" Center=\"Node\">\n     "
      << hdf(n + " 2", "Float", 8, V + "/position") << "\n    </Attribute>\n"
      << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  io::write_text_atomic(xdmf_path, x.str());
}

}  // namespace gran::h5md

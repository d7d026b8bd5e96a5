// voids/1 I/O (layout in voids_file.hpp).
#include "formats/voids_file.hpp"

#include <cmath>
#include <cstdint>

#include "base/errors.hpp"
#include "formats/h5md.hpp"
#include "io/csr.hpp"
#include "io/h5.hpp"

namespace gran::voids_file {
namespace {

using io::Attrs;
using io::H5Reader;
using io::H5Writer;
using I32 = std::vector<std::int32_t>;
using I64 = std::vector<std::int64_t>;
using F64 = std::vector<double>;

const char* kInvNames[] = {"n_nodes",   "n_links",        "n_faces",       "n_voids",        "n_wrapping",
                           "n_winding", "n_outer",        "components",    "tiled",          "euler",
                           "valence_sum", "cell_area",    "void_area_sum", "outer_area_sum", "wrapping_area",
                           "solid_area_sum", "node_solid_area", "ok"};

std::vector<double> inv_values(const topology::Invariants& v) {
  return {double(v.n_nodes),   double(v.n_links),  double(v.n_faces),   double(v.n_voids),
          double(v.n_wrapping), double(v.n_winding), double(v.n_outer), double(v.components),
          v.tiled ? 1.0 : 0.0, double(v.euler),    double(v.valence_sum), v.cell_area,
          v.void_area_sum,     v.outer_area_sum,   v.wrapping_area,     v.solid_area_sum,
          v.node_solid_area,   v.ok() ? 1.0 : 0.0};
}

}  // namespace

void write(const std::string& path, const Frames& f, const std::string& creator) {
  const std::size_t T = f.topo.size();
  H5Writer w(path);
  h5md::write_header(w, creator);
  const std::string G = "/voids";
  w.create_group(G);
  w.attr(G, "schema", std::string(kSchema));
  w.attr(G, "description",
         std::string("Voids (faces of the non-rattler contact graph on the torus) per frame; "
                     "study.md section 3. CSR: offset[T+1], frame k owns rows offset[k]..offset[k+1]; "
                     "indices inside a frame are frame-local and 0-based."));
  I64 step(f.step.begin(), f.step.end());
  w.write(G + "/step", step, {T}, {"1", "", "DEM step of the trajectory frame"});
  w.write(G + "/time", f.time, {T}, {"time", "", "time of the trajectory frame"});

  I64 po{0}, lo{0}, ro{0}, fo{0}, bo{0};
  I32 rattler, degree, rstart, lcontact, lpair, lshift, lface, ljournal, rot, fstart, val, flag,
      wind, bnd;
  F64 area, solid, ev;
  std::vector<F64> inv(std::size(kInvNames));
  for (const auto& t : f.topo) {
    const std::size_t n = t.rattler.size(), m = t.link_i.size();
    for (std::size_t p = 0; p < n; ++p) {
      rattler.push_back(t.rattler[p]);
      degree.push_back(t.degree[p]);
      rstart.push_back(t.rotation_start[p]);
    }
    for (std::size_t k = 0; k < m; ++k) {
      lcontact.push_back(t.link_contact[k]);
      lpair.insert(lpair.end(), {t.link_i[k], t.link_j[k]});
      lshift.insert(lshift.end(), {t.link_shift[k][0], t.link_shift[k][1]});
      lface.insert(lface.end(), {t.link_face[k][0], t.link_face[k][1]});
      ljournal.insert(ljournal.end(), {t.journal[k][0], t.journal[k][1]});
    }
    rot.insert(rot.end(), t.rotation.begin(), t.rotation.end());
    for (int fc = 0; fc < t.n_faces(); ++fc) {
      fstart.push_back(t.face_start[fc]);
      val.push_back(t.valence[fc]);
      flag.push_back(t.flag[fc]);
      wind.insert(wind.end(), {t.winding[fc][0], t.winding[fc][1]});
      area.push_back(t.area[fc]);
      solid.push_back(t.solid_area[fc]);
      ev.push_back(t.void_ratio[fc]);
    }
    bnd.insert(bnd.end(), t.boundary.begin(), t.boundary.end());
    po.push_back(po.back() + static_cast<std::int64_t>(n));
    lo.push_back(lo.back() + static_cast<std::int64_t>(m));
    ro.push_back(ro.back() + static_cast<std::int64_t>(t.rotation.size()));
    fo.push_back(fo.back() + t.n_faces());
    bo.push_back(bo.back() + static_cast<std::int64_t>(t.boundary.size()));
    const auto iv = inv_values(t.inv);
    for (std::size_t i = 0; i < iv.size(); ++i) inv[i].push_back(iv[i]);
  }
  const hsize_t N = rattler.size(), M = lcontact.size(), R = rot.size(), F = val.size(), B = bnd.size();
  const hsize_t T1 = T + 1;
  const std::string csr = "CSR offsets into the rows of this group, [T+1]";
  w.write(G + "/particles/offset", po, {T1}, {"1", "", csr});
  w.write(G + "/particles/rattler", rattler, {N}, {"1", "", "1 = rattler (fewer than 2 contacts, removed iteratively)"});
  w.write(G + "/particles/degree", degree, {N}, {"1", "", "links of the node (0 for rattlers)"});
  w.write(G + "/particles/rotation_start", rstart, {N},
          {"1", "", "start of the node's half-edges in /voids/rotation/halfedge (frame-local); count = degree"});
  w.write(G + "/links/offset", lo, {T1}, {"1", "", csr});
  w.write(G + "/links/contact", lcontact, {M}, {"1", "", "index of the link in the frame's contact list"});
  w.write(G + "/links/pair", lpair, {M, 2}, {"1", "", "particles (i < j)"});
  w.write(G + "/links/shift", lshift, {M, 2}, {"1", "", "image of j seen from i (l = x_j + H shift - x_i)"});
  w.write(G + "/links/face", lface, {M, 2}, {"1", "", "face of half-edge i->j and of j->i (frame-local face index)"});
  w.write(G + "/links/journal", ljournal, {M, 2},
          {"1", "", "contact journal: valences (m_a <= m_b) of the two faces the link separates; 0 = flagged (wrapping) face"});
  w.write(G + "/rotation/offset", ro, {T1}, {"1", "", csr});
  w.write(G + "/rotation/halfedge", rot, {R},
          {"1", "", "rotation system: half-edges around each node counter-clockwise; h = 2k (link k, i->j) or 2k+1 (j->i)"});
  w.write(G + "/faces/offset", fo, {T1}, {"1", "", csr});
  w.write(G + "/faces/boundary_start", fstart, {F}, {"1", "", "start of the face walk in /voids/boundary/halfedge (frame-local)"});
  w.write(G + "/faces/valence", val, {F}, {"1", "", "number of links around the face (walk length)"});
  w.write(G + "/faces/flag", flag, {F}, {"1", "", "0 = void, 1 = winding != 0 (wraps the torus), 2 = outer face of a non-percolating cluster"});
  w.write(G + "/faces/winding", wind, {F, 2}, {"1", "", "sum of image shifts along the walk"});
  w.write(G + "/faces/area", area, {F}, {"length^2", "", "signed shoelace area of the unwrapped polygon of centres"});
  w.write(G + "/faces/solid_area", solid, {F}, {"length^2", "", "A_s = 1/2 sum alpha_k r_k^2 (interior angles)"});
  w.write(G + "/faces/void_ratio", ev, {F}, {"1", "", "e_v = (A_v - A_s) / A_s"});
  w.write(G + "/boundary/offset", bo, {T1}, {"1", "", csr});
  w.write(G + "/boundary/halfedge", bnd, {B}, {"1", "", "face walks, counter-clockwise (face on the left)"});
  for (std::size_t i = 0; i < std::size(kInvNames); ++i) {
    const std::string name = kInvNames[i];
    const bool area_like = name.find("area") != std::string::npos;
    const Attrs at{area_like ? "length^2" : "1", "",
                   "topology invariant per frame (topology.hpp): valence_sum = 2 n_links; solid_area_sum = node_solid_area; "
                   "when tiled (no winding face, one percolating component): euler = N'-M'+F = 2 n_outer and "
                   "void_area_sum + outer_area_sum = cell_area; otherwise reported, with wrapping_area = cell_area - "
                   "void_area_sum - outer_area_sum >= 0; ok = all hold"};
    if (area_like) {
      w.write(G + "/invariants/" + name, inv[i], {T}, at);
    } else {
      I64 iv(inv[i].begin(), inv[i].end());
      w.write(G + "/invariants/" + name, iv, {T}, at);
    }
  }
  if (f.parameters.is_object())
    for (auto& [tool, opts] : f.parameters.items()) w.write_string("/parameters/" + tool, opts.dump());
  w.write_string("/provenance", f.provenance.dump(),
                 {"", "", "JSON array, one record per tool run (data-model.md Provenance)"});
  w.commit();
}

Frames read(const std::string& path) {
  h5md::check_granular_file(path);
  H5Reader r(path);
  const std::string G = "/voids";
  if (!r.exists(G) || !r.has_attr(G, "schema"))
    throw DataError(path, "not a voids file (no /voids group; written by topo-voids?)");
  const std::string schema = r.attr_string(G, "schema");
  if (schema.rfind("voids/1", 0) != 0)
    throw DataError(path, "unsupported voids schema '" + schema + "' (this build reads voids/1)");
  Frames f;
  const I64 step = r.read_int64(G + "/step");
  f.step.assign(step.begin(), step.end());
  f.time = r.read_double(G + "/time");
  const std::size_t T = step.size();
  auto ints = [&](const std::string& p) { return r.read_int64(G + p); };
  const I64 po = ints("/particles/offset"), lo = ints("/links/offset"), ro = ints("/rotation/offset"),
            fo = ints("/faces/offset"), bo = ints("/boundary/offset");
  if (f.time.size() != T) throw DataError(path, "/voids/time and /voids/step differ in length");
  const I64 rattler = ints("/particles/rattler"), degree = ints("/particles/degree"),
            rstart = ints("/particles/rotation_start"), lcontact = ints("/links/contact"),
            lpair = ints("/links/pair"), lshift = ints("/links/shift"), lface = ints("/links/face"),
            ljournal = ints("/links/journal"), rot = ints("/rotation/halfedge"),
            fstart = ints("/faces/boundary_start"), val = ints("/faces/valence"), flag = ints("/faces/flag"),
            wind = ints("/faces/winding"), bnd = ints("/boundary/halfedge");
  const F64 area = r.read_double(G + "/faces/area"), solid = r.read_double(G + "/faces/solid_area"),
            ev = r.read_double(G + "/faces/void_ratio");
  auto bad = [&](const std::string& what) { throw DataError(path, "corrupt voids file: " + what); };
  // Every offset table spans its arrays (starts at 0, never decreases, ends at their length) and
  // every array has one row (or one [2] row) per entry: checked before any is used as an index.
  io::check_offsets(path, G + "/particles/offset", po, T, rattler.size());
  io::check_offsets(path, G + "/links/offset", lo, T, lcontact.size());
  io::check_offsets(path, G + "/rotation/offset", ro, T, rot.size());
  io::check_offsets(path, G + "/faces/offset", fo, T, val.size());
  io::check_offsets(path, G + "/boundary/offset", bo, T, bnd.size());
  const std::size_t np = rattler.size(), nl = lcontact.size(), nf = val.size();
  if (degree.size() != np || rstart.size() != np || lpair.size() != 2 * nl || lshift.size() != 2 * nl ||
      lface.size() != 2 * nl || ljournal.size() != 2 * nl || fstart.size() != nf || flag.size() != nf ||
      wind.size() != 2 * nf || area.size() != nf || solid.size() != nf || ev.size() != nf)
    bad("array lengths disagree with the offsets");
  std::vector<F64> inv;
  for (const char* name : kInvNames) {
    inv.push_back(r.read_double(G + "/invariants/" + name));
    if (inv.back().size() != T) bad(G + "/invariants/" + name + " has not one value per frame");
  }
  auto to_int = [&](std::int64_t v, const char* what) { return io::to_int(path, G + "/" + what, v); };
  // image shifts and windings are negated and summed along walks: small integers only (a shift
  // of -2^31 has no negative in int; found by fuzz_voids)
  auto image = [&](std::int64_t v, const char* what) {
    if (v < -(1 << 20) || v > (1 << 20)) bad(std::string(what) + " holds an implausible image shift");
    return static_cast<int>(v);
  };
  for (std::size_t k = 0; k < T; ++k) {
    topology::Topology t;
    for (auto p = po[k]; p < po[k + 1]; ++p) {
      t.rattler.push_back(static_cast<char>(rattler[p]));
      t.degree.push_back(to_int(degree[p], "particles/degree"));
      t.rotation_start.push_back(to_int(rstart[p], "particles/rotation_start"));
    }
    t.rotation_start.push_back(static_cast<int>(ro[k + 1] - ro[k]));
    const int m = static_cast<int>(lo[k + 1] - lo[k]);
    for (auto l = lo[k]; l < lo[k + 1]; ++l) {
      t.link_contact.push_back(to_int(lcontact[l], "links/contact"));
      t.link_i.push_back(to_int(lpair[2 * l], "links/pair"));
      t.link_j.push_back(to_int(lpair[2 * l + 1], "links/pair"));
      t.link_shift.push_back({image(lshift[2 * l], "links/shift"), image(lshift[2 * l + 1], "links/shift")});
      t.link_face.push_back({to_int(lface[2 * l], "links/face"), to_int(lface[2 * l + 1], "links/face")});
      t.journal.push_back({to_int(ljournal[2 * l], "links/journal"), to_int(ljournal[2 * l + 1], "links/journal")});
    }
    for (auto h = ro[k]; h < ro[k + 1]; ++h) t.rotation.push_back(to_int(rot[h], "rotation/halfedge"));
    for (auto fc = fo[k]; fc < fo[k + 1]; ++fc) {
      t.face_start.push_back(to_int(fstart[fc], "faces/boundary_start"));
      t.valence.push_back(to_int(val[fc], "faces/valence"));
      t.flag.push_back(to_int(flag[fc], "faces/flag"));
      t.winding.push_back({image(wind[2 * fc], "faces/winding"), image(wind[2 * fc + 1], "faces/winding")});
      t.area.push_back(area[fc]);
      t.solid_area.push_back(solid[fc]);
      t.void_ratio.push_back(ev[fc]);
    }
    t.face_start.push_back(static_cast<int>(bo[k + 1] - bo[k]));
    for (auto b = bo[k]; b < bo[k + 1]; ++b) t.boundary.push_back(to_int(bnd[b], "boundary/halfedge"));
    // Index sanity, so a corrupt file fails here and not as an out-of-range access later.
    const int n = static_cast<int>(po[k + 1] - po[k]);
    for (int l = 0; l < m; ++l)
      if (t.link_i[l] < 0 || t.link_i[l] >= n || t.link_j[l] < 0 || t.link_j[l] >= n ||
          t.link_face[l][0] < 0 || t.link_face[l][0] >= t.n_faces() || t.link_face[l][1] < 0 ||
          t.link_face[l][1] >= t.n_faces())
        bad("link index out of range in frame " + std::to_string(k));
    for (int h : t.rotation)
      if (h < 0 || h >= 2 * m) bad("rotation half-edge out of range in frame " + std::to_string(k));
    for (int h : t.boundary)
      if (h < 0 || h >= 2 * m) bad("boundary half-edge out of range in frame " + std::to_string(k));
    // a face walk is boundary[face_start[f] .. face_start[f+1]): starts non-decreasing, inside the
    // frame's walks, the last one closing them; the same for each node's half-edges
    const int nb = static_cast<int>(t.boundary.size()), nr = static_cast<int>(t.rotation.size());
    for (std::size_t q = 0; q < t.face_start.size(); ++q)
      if (t.face_start[q] < 0 || t.face_start[q] > nb || (q > 0 && t.face_start[q] < t.face_start[q - 1]))
        bad("face start out of range in frame " + std::to_string(k));
    for (std::size_t q = 0; q < t.rotation_start.size(); ++q)
      if (t.rotation_start[q] < 0 || t.rotation_start[q] > nr || (q > 0 && t.rotation_start[q] < t.rotation_start[q - 1]))
        bad("rotation start out of range in frame " + std::to_string(k));
    for (int d : t.degree)
      if (d < 0 || d > 2 * m) bad("node degree out of range in frame " + std::to_string(k));
    topology::Invariants& v = t.inv;
    std::size_t i = 0;
    auto count = [&](double x) {  // an invariant that is a count (a NaN or 1e300 cast to int is UB)
      if (!(std::abs(x) < 2147483647.0) || x != std::floor(x)) bad("invariant not an integer in frame " + std::to_string(k));
      return static_cast<int>(x);
    };
    v.n_particles = n;
    v.n_nodes = count(inv[i++][k]);
    v.n_links = count(inv[i++][k]);
    v.n_faces = count(inv[i++][k]);
    v.n_voids = count(inv[i++][k]);
    v.n_wrapping = count(inv[i++][k]);
    v.n_winding = count(inv[i++][k]);
    v.n_outer = count(inv[i++][k]);
    v.components = count(inv[i++][k]);
    v.tiled = inv[i++][k] != 0;
    v.euler = count(inv[i++][k]);
    v.valence_sum = count(inv[i++][k]);
    v.cell_area = inv[i++][k];
    v.void_area_sum = inv[i++][k];
    v.outer_area_sum = inv[i++][k];
    v.wrapping_area = inv[i++][k];
    v.solid_area_sum = inv[i++][k];
    v.node_solid_area = inv[i++][k];
    const bool ok = inv[i++][k] != 0;
    v.euler_ok = v.valence_ok = v.area_ok = v.solid_ok = ok;
    // the counts extract-micro normalises by must be those of the arrays just read
    int nodes = 0;
    for (char rt : t.rattler) nodes += !rt;
    if (v.n_nodes != nodes || v.n_links != m || v.n_faces != t.n_faces())
      bad("invariants disagree with the node, link and face arrays in frame " + std::to_string(k));
    f.topo.push_back(std::move(t));
  }
  if (r.exists("/provenance")) {
    auto j = nlohmann::json::parse(r.read_string("/provenance"), nullptr, false);
    if (j.is_array()) f.provenance = j;
  }
  return f;
}

}  // namespace gran::voids_file

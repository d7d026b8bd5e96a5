// Topology of the particle graph on the torus (see topology.hpp for the definitions).
#include "topology/topology.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace gran::topology {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

[[noreturn]] void fail(const std::string& label, const std::string& what) {
  throw TopologyError(label + ": " + what);
}

// Upper half-plane [0, pi) -> 0, lower [pi, 2 pi) -> 1, exact on the signs of the components.
inline int half_plane(const Vec2& v) { return (v.y() < 0 || (v.y() == 0 && v.x() < 0)) ? 1 : 0; }

// Strict weak ordering of directions by angle in [0, 2 pi): the half-plane test is exact and,
// within a half plane, a precedes b iff (0, a, b) is a left turn. CGAL's filtered predicate
// evaluates that sign exactly for double inputs, so nearly collinear links sort correctly.
}  // namespace

bool angle_less(const Vec2& a, const Vec2& b) {
  const int ha = half_plane(a), hb = half_plane(b);
  if (ha != hb) return ha < hb;
  return CGAL::orientation(K::Point_2(0, 0), K::Point_2(a.x(), a.y()), K::Point_2(b.x(), b.y())) ==
         CGAL::LEFT_TURN;
}

namespace {

inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

}  // namespace

std::vector<char> find_rattlers(std::size_t n, const std::vector<Contact>& contacts,
                                int min_contacts) {
  std::vector<int> count(n, 0);
  std::vector<std::vector<int>> nbr(n);
  for (const Contact& c : contacts) {
    ++count[c.i];
    ++count[c.j];
    nbr[c.i].push_back(c.j);
    nbr[c.j].push_back(c.i);
  }
  std::vector<char> rattler(n, 0);
  std::vector<int> queue;
  for (std::size_t p = 0; p < n; ++p)
    if (count[p] < min_contacts) {
      rattler[p] = 1;
      queue.push_back(static_cast<int>(p));
    }
  // Removing a rattler lowers its neighbours' counts; repeat until none falls below the threshold.
  while (!queue.empty()) {
    const int p = queue.back();
    queue.pop_back();
    for (int q : nbr[p]) {
      if (rattler[q]) continue;
      if (--count[q] < min_contacts) {
        rattler[q] = 1;
        queue.push_back(q);
      }
    }
  }
  return rattler;
}

Topology build_topology(const Assembly& a, const std::vector<Contact>& contacts,
                        const std::string& label, const Options& opt) {
  const std::size_t n = a.size();
  if (a.position.size() != n) fail(label, "position and radius arrays differ in length");
  for (std::size_t p = 0; p < n; ++p)
    if (!std::isfinite(a.position[p].x()) || !std::isfinite(a.position[p].y()) ||
        !std::isfinite(a.radius[p]) || a.radius[p] <= 0) {
      std::ostringstream os;
      os << "particle " << p << " has a non-finite position or non-positive radius";
      fail(label, os.str());
    }
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const Contact& k = contacts[c];
    if (k.i < 0 || k.j < 0 || static_cast<std::size_t>(k.i) >= n ||
        static_cast<std::size_t>(k.j) >= n || k.i == k.j) {
      std::ostringstream os;
      os << "contact " << c << " names particles (" << k.i << ", " << k.j
         << ") but the assembly has " << n << " particles";
      fail(label, os.str());
    }
  }

  Topology t;
  t.rattler = find_rattlers(n, contacts, opt.min_contacts);
  const Mat2& H = a.cell.H;

  // Links and their branch vectors.
  std::vector<Vec2> branch;  // per link, i -> j
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const Contact& k = contacts[c];
    if (t.rattler[k.i] || t.rattler[k.j]) continue;
    const Vec2 l = a.position[k.j] + a.cell.image_offset(k.shift) - a.position[k.i];
    const double len = l.norm();
    if (!(len > 0) || len > 2 * (a.radius[k.i] + a.radius[k.j])) {
      std::ostringstream os;
      os << "contact " << c << " (" << k.i << ", " << k.j << ") has branch length " << len
         << " inconsistent with radii " << a.radius[k.i] << " + " << a.radius[k.j]
         << " (wrong image shift?)";
      fail(label, os.str());
    }
    t.link_contact.push_back(static_cast<int>(c));
    t.link_i.push_back(k.i);
    t.link_j.push_back(k.j);
    t.link_shift.push_back(k.shift);
    branch.push_back(l);
  }
  const int m = static_cast<int>(t.link_contact.size());
  auto hvec = [&](int h) -> Vec2 { return (h & 1) ? Vec2(-branch[h >> 1]) : branch[h >> 1]; };

  // Rotation system (CSR): half-edges by origin, then counter-clockwise by exact angle order.
  t.degree.assign(n, 0);
  for (int k = 0; k < m; ++k) {
    ++t.degree[t.link_i[k]];
    ++t.degree[t.link_j[k]];
  }
  t.rotation_start.assign(n + 1, 0);
  for (std::size_t p = 0; p < n; ++p) t.rotation_start[p + 1] = t.rotation_start[p] + t.degree[p];
  t.rotation.assign(2 * m, -1);
  {
    std::vector<int> fill(t.rotation_start.begin(), t.rotation_start.end() - 1);
    for (int h = 0; h < 2 * m; ++h) t.rotation[fill[t.origin(h)]++] = h;
  }
  std::vector<int> pos(2 * m);  // position of each half-edge within its origin's rotation
  for (std::size_t p = 0; p < n; ++p) {
    auto b = t.rotation.begin() + t.rotation_start[p], e = t.rotation.begin() + t.rotation_start[p + 1];
    std::stable_sort(b, e, [&](int h1, int h2) { return angle_less(hvec(h1), hvec(h2)); });
    for (int r = t.rotation_start[p]; r < t.rotation_start[p + 1]; ++r) pos[t.rotation[r]] = r;
  }
  // next(p->q) = half-edge from q to the neighbour immediately clockwise of p around q.
  auto next = [&](int h) {
    const int rev = h ^ 1;
    const int q = t.origin(rev);
    const int s = t.rotation_start[q], d = t.degree[q];
    return t.rotation[s + (pos[rev] - s - 1 + d) % d];
  };

  // Face tracing.
  std::vector<int> face_of(2 * m, -1);
  t.face_start.push_back(0);
  for (int h0 = 0; h0 < 2 * m; ++h0) {
    if (face_of[h0] >= 0) continue;
    const int f = static_cast<int>(t.face_start.size()) - 1;
    int h = h0;
    do {
      face_of[h] = f;
      t.boundary.push_back(h);
      h = next(h);
    } while (h != h0);
    t.face_start.push_back(static_cast<int>(t.boundary.size()));
  }
  const int nf = static_cast<int>(t.face_start.size()) - 1;
  t.valence.resize(nf);
  t.area.resize(nf);
  t.solid_area.resize(nf);
  t.void_ratio.resize(nf);
  t.winding.resize(nf);
  t.flag.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const int b = t.face_start[f], e = t.face_start[f + 1];
    t.valence[f] = e - b;
    // Unwrap: X_0 = 0 (relative to the first centre), X_{k+1} = X_k + l(h_k).
    Vec2 X = Vec2::Zero();
    Image w{0, 0};
    double twice_area = 0, twice_solid = 0;
    for (int r = b; r < e; ++r) {
      const int h = t.boundary[r];
      const Vec2 l = hvec(h);
      const Image s = t.shift(h);
      w[0] += s[0];
      w[1] += s[1];
      twice_area += cross(X, X + l);  // shoelace, relative to X_0
      X += l;
      // Interior angle at origin(h): from the outgoing direction l(h) counter-clockwise to the
      // direction back along the incoming half-edge.
      const int hin = t.boundary[r == b ? e - 1 : r - 1];
      const Vec2 back = -hvec(hin);
      double alpha = std::atan2(cross(l, back), l.dot(back));
      if (alpha <= 0) alpha += 2 * M_PI;
      const double rad = a.radius[t.origin(h)];
      twice_solid += alpha * rad * rad;
    }
    t.winding[f] = w;
    t.area[f] = 0.5 * twice_area;
    t.solid_area[f] = 0.5 * twice_solid;
    int flag = kVoid;
    if (w[0] != 0 || w[1] != 0) flag |= kWinding;
    else if (!(t.area[f] > 0)) flag |= kOuter;
    t.flag[f] = flag;
    t.void_ratio[f] = (t.area[f] - t.solid_area[f]) / t.solid_area[f];
  }
  (void)H;

  t.link_face.resize(m);
  t.journal.resize(m);
  for (int k = 0; k < m; ++k) {
    const int fa = face_of[2 * k], fb = face_of[2 * k + 1];
    t.link_face[k] = {fa, fb};
    int ma = t.flag[fa] ? 0 : t.valence[fa], mb = t.flag[fb] ? 0 : t.valence[fb];
    if (ma > mb) std::swap(ma, mb);
    t.journal[k] = {ma, mb};
  }

  check_invariants(a, t, label, opt);
  return t;
}

void check_invariants(const Assembly& a, Topology& t, const std::string& label,
                      const Options& opt) {
  Invariants& v = t.inv;
  const std::size_t n = a.size();
  v = Invariants{};
  v.n_particles = static_cast<int>(n);
  v.n_links = static_cast<int>(t.link_i.size());
  v.n_faces = t.n_faces();
  UnionFind uf(n);
  for (int k = 0; k < v.n_links; ++k) uf.unite(t.link_i[k], t.link_j[k]);
  for (std::size_t p = 0; p < n; ++p) {
    if (t.rattler[p]) continue;
    ++v.n_nodes;
    v.node_solid_area += M_PI * a.radius[p] * a.radius[p];
    if (uf.find(static_cast<int>(p)) == static_cast<int>(p)) ++v.components;
  }
  v.euler = v.n_nodes - v.n_links + v.n_faces;
  v.cell_area = a.cell.area();
  for (int f = 0; f < v.n_faces; ++f) {
    v.valence_sum += t.valence[f];
    v.solid_area_sum += t.solid_area[f];
    if (t.flag[f] == kVoid) {
      ++v.n_voids;
      v.void_area_sum += t.area[f];
    } else {
      ++v.n_wrapping;
      if (t.flag[f] & kWinding) {
        ++v.n_winding;
      } else {
        ++v.n_outer;
        v.outer_area_sum += t.area[f];
      }
    }
  }
  v.wrapping_area = v.cell_area - v.void_area_sum - v.outer_area_sum;
  v.tiled = v.n_winding == 0 && v.components - v.n_outer == 1;
  const double tol = opt.area_rel_tol * v.cell_area;
  v.valence_ok = v.valence_sum == 2L * v.n_links;
  v.solid_ok = std::abs(v.solid_area_sum - v.node_solid_area) <= opt.area_rel_tol * std::max(1.0, v.node_solid_area) * 10;
  if (v.tiled) {
    v.euler_ok = v.euler == 2 * v.n_outer;
    v.area_ok = std::abs(v.wrapping_area) <= tol;
  } else {
    v.euler_ok = true;  // not a cellular embedding: reported, not enforced (topology.hpp)
    v.area_ok = v.wrapping_area >= -tol;
  }
  if (!v.ok()) {
    std::ostringstream os;
    os.precision(17);
    os << "topology invariant violated:";
    if (!v.valence_ok) os << " sum of valences " << v.valence_sum << " != 2M' = " << 2L * v.n_links << ";";
    if (!v.euler_ok)
      os << " N'-M'+F = " << v.n_nodes << "-" << v.n_links << "+" << v.n_faces << " = " << v.euler
         << " != " << 2 * v.n_outer << " (torus Euler, " << v.n_outer << " finite clusters);";
    if (!v.area_ok)
      os << " sum of void areas " << v.void_area_sum << " + outer faces " << v.outer_area_sum
         << " vs cell area " << v.cell_area << " (" << v.n_winding << " winding faces);";
    if (!v.solid_ok)
      os << " sum of void solid areas " << v.solid_area_sum << " != node solid area "
         << v.node_solid_area << ";";
    fail(label, os.str());
  }
}

}  // namespace gran::topology

// micro/1 writer and reader (layout in micro_file.hpp and QUANTITIES.md).
#include "formats/micro_file.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>

#include "base/errors.hpp"
#include "formats/h5md.hpp"
#include "io/csr.hpp"
#include "io/h5.hpp"
#include "micro/quantities.hpp"

namespace gran::micro_file {
namespace {

using io::Attrs;
using io::H5Writer;
using I32 = std::vector<std::int32_t>;
using I64 = std::vector<std::int64_t>;
using F64 = std::vector<double>;

Attrs attrs_of(const char* group, const char* name) {
  const micro::QuantityInfo* q = micro::find_quantity(group, name);
  if (!q) throw std::logic_error(std::string("micro quantity not in quantities.hpp: ") + group + "/" + name);
  return {std::string(q->unit), std::string(q->normalisation),
          std::string(q->kind) + ": " + std::string(q->description)};
}

void put_mat(F64& v, const Mat2& m) { v.insert(v.end(), {m(0, 0), m(0, 1), m(1, 0), m(1, 1)}); }

// Concatenates one per-frame column over all frames.
template <class T, class Get>
std::vector<T> concat(const Frames& f, Get get) {
  std::vector<T> out;
  for (const auto& m : f.micro) {
    const auto& col = get(m);
    out.insert(out.end(), col.begin(), col.end());
  }
  return out;
}

template <class Get>
I32 concat_pairs(const Frames& f, Get get) {
  I32 out;
  for (const auto& m : f.micro)
    for (const auto& p : get(m)) out.insert(out.end(), {p[0], p[1]});
  return out;
}

}  // namespace

void write(const std::string& path, const Frames& f, const std::string& creator) {
  const std::size_t T = f.micro.size();
  const hsize_t hT = T, hT1 = T + 1;
  H5Writer w(path);
  h5md::write_header(w, creator);
  const std::string G = "/micro";
  w.create_group(G);
  w.attr(G, "schema", std::string(kSchema));
  w.attr(G, "description",
         std::string("Micro quantities per frame (study.md section 4), non-rattlers only; one dataset per "
                     "quantity; rows of frame k are offset[k]..offset[k+1] of the group's offset. "
                     "Definitions: libcore/micro/QUANTITIES.md. Normalisation by the frame's bulk p and "
                     "d_mean (micro/bulk/p, micro/bulk/d_mean); movements per unit strain."));
  nlohmann::json joints = nlohmann::json::object();
  for (const auto& j : micro::kJoints) {
    nlohmann::json mem = nlohmann::json::array();
    for (auto m : j.members)
      if (!m.empty()) mem.push_back(std::string(m));
    joints[std::string(j.name)] = mem;
  }
  w.attr(G, "joints", joints.dump());

  I64 step(f.step.begin(), f.step.end());
  I32 phase(f.phase.begin(), f.phase.end()), hasmv;
  F64 strain;
  for (const auto& e : f.strain) strain.insert(strain.end(), {e.x(), e.y()});
  for (const auto& m : f.micro) hasmv.push_back(m.has_movements ? 1 : 0);
  w.write(G + "/step", step, {hT}, {"1", "", "DEM step of the frame"});
  w.write(G + "/time", f.time, {hT}, {"time", "", "time of the frame"});
  w.write(G + "/phase", phase, {hT}, {"1", "", "0 preparation, 1 forward, 2 reverse"});
  w.write(G + "/strain", strain, {hT, 2}, {"1", "", "(eps11, eps22) engineering, compression positive"});
  w.write(G + "/has_movements", hasmv, {hT},
          {"1", "", "1 = movement quantities computed; 0 = frame had no movements (--movements skip): NaN"});

  // ---- per-object groups
  auto offsets = [&](auto count) {
    I64 o{0};
    for (const auto& m : f.micro) o.push_back(o.back() + static_cast<std::int64_t>(count(m)));
    return o;
  };
  auto write_f = [&](const char* grp, const char* name, const F64& v) {
    w.write(G + "/" + grp + "/" + name, v, {v.size()}, attrs_of(grp, name));
  };
  auto write_i = [&](const char* grp, const char* name, const I32& v) {
    w.write(G + "/" + grp + "/" + name, v, {v.size()}, attrs_of(grp, name));
  };
  const std::string csr = "CSR offsets [T+1]: rows of frame k are offset[k]..offset[k+1]";
  using M = micro::Micro;

  w.write(G + "/particles/offset", offsets([](const M& m) { return m.particles.id.size(); }), {hT1}, {"1", "", csr});
  write_i("particles", "id", concat<std::int32_t>(f, [](const M& m) -> const auto& { return m.particles.id; }));
  write_i("particles", "coordination", concat<std::int32_t>(f, [](const M& m) -> const auto& { return m.particles.coordination; }));
#define GRAN_PF(field) write_f("particles", #field, concat<double>(f, [](const M& m) -> const auto& { return m.particles.field; }))
  GRAN_PF(stress_pressure);
  GRAN_PF(stress_deviator);
  GRAN_PF(stress_shear);
  GRAN_PF(velocity_x);
  GRAN_PF(velocity_y);
  GRAN_PF(spin);
#undef GRAN_PF

  w.write(G + "/voids/offset", offsets([](const M& m) { return m.voids.face.size(); }), {hT1}, {"1", "", csr});
  write_i("voids", "face", concat<std::int32_t>(f, [](const M& m) -> const auto& { return m.voids.face; }));
  write_i("voids", "valence", concat<std::int32_t>(f, [](const M& m) -> const auto& { return m.voids.valence; }));
#define GRAN_VF(field) write_f("voids", #field, concat<double>(f, [](const M& m) -> const auto& { return m.voids.field; }))
  GRAN_VF(void_ratio);
  GRAN_VF(area);
  GRAN_VF(dilation);
  GRAN_VF(compression);
  GRAN_VF(shear);
  GRAN_VF(rotation);
#undef GRAN_VF

  w.write(G + "/contacts/offset", offsets([](const M& m) { return m.contacts.contact.size(); }), {hT1}, {"1", "", csr});
  write_i("contacts", "contact", concat<std::int32_t>(f, [](const M& m) -> const auto& { return m.contacts.contact; }));
  {
    const I32 pair = concat_pairs(f, [](const M& m) -> const auto& { return m.contacts.pair; });
    w.write(G + "/contacts/pair", pair, {pair.size() / 2, 2}, attrs_of("contacts", "pair"));
    const I32 jr = concat_pairs(f, [](const M& m) -> const auto& { return m.contacts.journal; });
    w.write(G + "/contacts/journal", jr, {jr.size() / 2, 2}, attrs_of("contacts", "journal"));
  }
  write_i("contacts", "sliding", concat<std::int32_t>(f, [](const M& m) -> const auto& { return m.contacts.sliding; }));
#define GRAN_CF(field) write_f("contacts", #field, concat<double>(f, [](const M& m) -> const auto& { return m.contacts.field; }))
  GRAN_CF(orientation);
  GRAN_CF(normal_force);
  GRAN_CF(tangential_force);
  GRAN_CF(slip_rate);
  GRAN_CF(rolling_rate);
  GRAN_CF(rigid_rotation_rate);
  GRAN_CF(normal_rate);
#undef GRAN_CF

  // ---- bulk measures
  {
    F64 stress, fabric, L;
    for (const auto& m : f.micro) {
      put_mat(stress, m.bulk.stress);
      put_mat(fabric, m.bulk.fabric);
      put_mat(L, m.bulk.velocity_gradient);
    }
    const std::string B = G + "/bulk/";
    w.write(B + "stress", stress, {hT, 2, 2},
            {"force/length", "", "sigma = (1/A) sum_c l (x) f over all contacts, compression positive (no kinetic part)"});
    w.write(B + "fabric", fabric, {hT, 2, 2}, {"1", "", "Satake fabric (1/M') sum n (x) n over links"});
    w.write(B + "velocity_gradient", L, {hT, 2, 2},
            {"1", "per unit strain", "L = C H^-1, C = dH/d_eps (movements); NaN without movements"});
    auto col = [&](const char* name, auto get, const Attrs& a) {
      F64 v;
      for (const auto& m : f.micro) v.push_back(get(m));
      w.write(B + name, v, {hT}, a);
    };
    col("p", [](const M& m) { return m.bulk.p; }, {"force/length", "", "(s11 + s22)/2"});
    col("q", [](const M& m) { return m.bulk.q; }, {"force/length", "", "s11 - s22"});
    col("q_over_p", [](const M& m) { return m.bulk.q_over_p; }, {"1", "", "q / p"});
    col("void_ratio", [](const M& m) { return m.bulk.void_ratio; }, {"1", "", "(A - A_solid)/A_solid, all particles"});
    col("coordination", [](const M& m) { return m.bulk.coordination; }, {"1", "", "2M/N, all particles and contacts"});
    col("coordination_rattler_free", [](const M& m) { return m.bulk.coordination_rattler_free; },
        {"1", "", "2M'/N', non-rattlers and links"});
    col("fabric_anisotropy", [](const M& m) { return m.bulk.fabric_anisotropy; }, {"1", "", "F11 - F22"});
    col("rattler_fraction", [](const M& m) { return m.bulk.rattler_fraction; }, {"1", "", "(N - N')/N"});
    col("sliding_fraction", [](const M& m) { return m.bulk.sliding_fraction; }, {"1", "", "sliding links / M'"});
    col("d_mean", [](const M& m) { return m.bulk.d_mean; }, {"length", "", "mean diameter (number average, all particles)"});
    const std::string I = G + "/identities/";
    auto idc = [&](const char* name, auto get, const char* desc) {
      F64 v;
      for (const auto& m : f.micro) v.push_back(get(m));
      w.write(I + name, v, {hT}, {"1", "", desc});
    };
    idc("particle_stress", [](const M& m) { return m.identities.particle_stress; },
        "||sum_p A_p sigma_p - A sigma|| / (A ||sigma||), all particles (exact identity)");
    idc("void_velocity_gradient", [](const M& m) { return m.identities.void_velocity_gradient; },
        "||sum_v A_v L_v - A L|| / (A ||L||) (exact when no face is flagged; NaN without movements)");
    idc("spin_slip", [](const M& m) { return m.identities.spin_slip; },
        "max |change of slip_rate| under a superimposed rigid spin of 1 rad per unit strain (0 = objective)");
    idc("spin_rolling", [](const M& m) { return m.identities.spin_rolling; },
        "max |change of rolling_rate| under a superimposed rigid spin of 1 rad per unit strain");
    idc("recorded_stress", [](const M& m) { return m.identities.recorded_stress; },
        "||sigma(contacts) - recorded stress|| / ||sigma|| (recorded may include a kinetic part; report only)");
  }
  if (f.parameters.is_object())
    for (auto& [tool, opts] : f.parameters.items()) w.write_string("/parameters/" + tool, opts.dump());
  w.write_string("/provenance", f.provenance.dump(),
                 {"", "", "JSON array, one record per tool run (data-model.md Provenance)"});
  w.commit();
}

// ---------------------------------------------------------------------------- reader

MicroFile open(const std::string& path) {
  io::H5Reader r(path);
  if (!r.exists("/micro")) throw DataError(path, "no /micro group: not an extract-micro file");
  // a file without the attribute is read as micro/1 (hand-made files of the tests carry none)
  if (r.has_attr("/micro", "schema") && r.attr_string("/micro", "schema") != kSchema)
    throw DataError(path, "/micro@schema is '" + r.attr_string("/micro", "schema") + "', this reader reads " + kSchema);
  MicroFile f;
  f.path = path;
  // phase and has_movements are small integers; a NaN or 1e300 cast to int is undefined
  auto small_int = [&](double x, const char* what) {
    if (!(std::abs(x) <= 1e6) || x != std::floor(x)) throw DataError(path, std::string(what) + " holds a non-integer value");
    return static_cast<int>(x);
  };
  for (double p : r.read_double("/micro/phase")) f.phase.push_back(small_int(p, "/micro/phase"));
  const std::size_t T = f.phase.size();
  const std::vector<double> e = r.read_double("/micro/strain");
  if (e.size() != 2 * T) throw DataError(path, "/micro/strain: expected one [2] row per frame");
  for (std::size_t k = 0; k < T; ++k) { f.eps11.push_back(e[2 * k]); f.eps22.push_back(e[2 * k + 1]); }
  if (r.exists("/micro/has_movements")) {
    for (double h : r.read_double("/micro/has_movements")) f.has_movements.push_back(small_int(h, "/micro/has_movements"));
    if (f.has_movements.size() != T) throw DataError(path, "/micro/has_movements: expected one value per frame");
  } else {
    f.has_movements.assign(T, 1);
  }
  for (const char* g : {"particles", "voids", "contacts"}) {
    const std::string p = std::string("/micro/") + g + "/offset";
    if (!r.exists(p)) continue;
    auto& o = f.offsets[g];
    for (auto x : r.read_int64(p)) o.push_back(x);
    if (o.size() != T + 1) throw DataError(path, p + ": expected T+1 offsets");
  }
  if (r.has_attr("/micro", "joints")) {
    const auto j = nlohmann::json::parse(r.attr_string("/micro", "joints"), nullptr, false);
    if (j.is_object())
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.value().is_array())
          for (auto& m : it.value()) {
            if (!m.is_string()) throw DataError(path, "/micro@joints: members must be dataset names");
            f.joints[it.key()].push_back(m.get<std::string>());
          }
  }
  return f;
}

bool has_quantity(const MicroFile& f, const std::string& quantity) {
  return f.cache.count(quantity) > 0 || io::H5Reader(f.path).exists("/micro/" + quantity);
}

Eigen::MatrixXd frame(const MicroFile& f, const std::string& quantity, std::size_t k) {
  const auto slash = quantity.find('/');
  if (slash == std::string::npos) throw DataError(f.path, "quantity '" + quantity + "' is not group/name");
  const std::string group = quantity.substr(0, slash);
  auto it = f.offsets.find(group);
  if (it == f.offsets.end()) throw DataError(f.path, "no /micro/" + group + "/offset");
  if (k + 1 >= it->second.size()) throw DataError(f.path, "frame " + std::to_string(k) + " out of range");
  auto c = f.cache.find(quantity);
  if (c == f.cache.end()) {
    io::H5Reader r(f.path);
    r.require("/micro/" + quantity);
    io::Shape sh;
    std::vector<double> data = r.read_double("/micro/" + quantity, &sh);
    c = f.cache.emplace(quantity, std::make_pair(std::move(data), sh.size() == 2 ? long(sh[1]) : 1L)).first;
  }
  const std::vector<double>& v = c->second.first;
  const Eigen::Index d = c->second.second;
  if (d <= 0 || v.size() % std::size_t(d) != 0) throw DataError(f.path, quantity + ": rows do not match the offsets");
  io::check_offsets(f.path, "/micro/" + group + "/offset", it->second, it->second.size() - 1, v.size() / std::size_t(d));
  const long long a = it->second[k], b = it->second[k + 1];
  Eigen::MatrixXd X(Eigen::Index(b - a), d);
  for (long long i = a; i < b; ++i)
    for (Eigen::Index j = 0; j < d; ++j) X(Eigen::Index(i - a), j) = v[std::size_t(i * d + j)];
  return X;
}

QuantityFrames read_quantity(const std::string& path, const std::string& quantity) {
  const MicroFile f = open(path);
  QuantityFrames m;
  for (std::size_t k = 0; k < f.frames(); ++k) {
    const Eigen::MatrixXd X = frame(f, quantity, k);
    m.strain.push_back(f.eps11[k]);
    m.phase.push_back(f.phase[k]);
    m.values.emplace_back(X.col(0).data(), X.col(0).data() + X.rows());
  }
  return m;
}

QuantityFrames read_bulk_measure(const MicroFile& f, const std::string& name) {
  const std::string d = "/micro/bulk/" + name;
  io::H5Reader r(f.path);
  r.require(d);
  const std::vector<double> v = r.read_double(d);
  if (v.size() != f.frames())
    throw DataError(f.path, d + ": " + std::to_string(v.size()) + " values for " + std::to_string(f.frames()) + " frames");
  QuantityFrames m;
  m.strain = f.eps11;
  m.phase = f.phase;
  for (double x : v) m.values.push_back({x});
  return m;
}

}  // namespace gran::micro_file

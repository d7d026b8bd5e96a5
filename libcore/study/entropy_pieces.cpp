// Pieces of a fanned-out entropy study and their merge (entropy_pieces.hpp).
#include "study/entropy_pieces.hpp"

#include <map>
#include <set>

#include "base/errors.hpp"

namespace gran::study {

using json = nlohmann::json;

namespace {

std::string shown(const json& v) {  // a value in a message, cut to one line
  std::string s = v.dump();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

// The per-quantity boxes a piece records (only its own quantities'): parameters.boxes.omega
// and parameters.resolved.boxes.omega (the resolved value also replaces the --boxes option).
const char* const kOmegaPaths[] = {"/boxes/omega", "/resolved/boxes/omega"};

// The piece's own provenance record (the last of its chain): the one entropy-estimate wrote.
const json& own_record(const PieceFile& p) {
  const json& chain = p.doc.provenance;
  if (!chain.is_array() || chain.empty() || !chain.back().is_object() || chain.back().value("tool", "") != "entropy-estimate" ||
      !chain.back().contains("version") || !chain.back()["version"].is_string() || !chain.back().contains("inputs") ||
      !chain.back()["inputs"].is_array())
    throw DataError(p.path, "no entropy-estimate provenance record (version, inputs): not a piece written by entropy-estimate --piece");
  return chain.back();
}

struct PieceKey {
  std::size_t index = 0, count = 0;
  std::vector<std::string> quantities, selection;
  std::size_t snap_index = 0, snap_count = 0;  // block of the run's snapshots
  std::vector<long> frames, all_frames;
  std::string name() const {  // "piece 3/26" or "piece 3/26, snapshots 2/4"
    return "piece " + std::to_string(index) + "/" + std::to_string(count) +
           (snap_count > 1 ? ", snapshots " + std::to_string(snap_index) + "/" + std::to_string(snap_count) : "");
  }
};

PieceKey piece_key(const PieceFile& p) {
  const json& k = p.doc.piece;
  if (k.is_null()) throw DataError(p.path, "not a piece (no \"piece\" key): a complete output, written without --piece");
  auto names = [&](const char* key) {
    if (!k.is_object() || !k.contains(key) || !k[key].is_array())
      throw DataError(p.path, std::string("piece.") + key + ": expected a list of quantity names");
    std::vector<std::string> v;
    for (const auto& x : k[key]) {
      if (!x.is_string()) throw DataError(p.path, std::string("piece.") + key + ": expected a list of quantity names");
      v.push_back(x.get<std::string>());
    }
    return v;
  };
  PieceKey out;
  for (const char* key : {"index", "count"})
    if (!k.is_object() || !k.contains(key) || !k[key].is_number_unsigned())
      throw DataError(p.path, std::string("piece.") + key + ": expected a count (integer >= 1)");
  out.index = k["index"].get<std::size_t>();
  out.count = k["count"].get<std::size_t>();
  if (out.index < 1 || out.index > out.count)
    throw DataError(p.path, "piece " + std::to_string(out.index) + "/" + std::to_string(out.count) + ": expected 1 <= K <= N");
  out.quantities = names("quantities");
  out.selection = names("selection");
  if (out.quantities != piece_quantities(out.selection, Piece{out.index, out.count}))
    throw DataError(p.path, "piece.quantities are not piece " + std::to_string(out.index) + "/" + std::to_string(out.count) +
                                " of piece.selection");
  const json* s = k.contains("snapshots") ? &k["snapshots"] : nullptr;
  if (!s) throw DataError(p.path, "no piece.snapshots: a piece of an older entropy-estimate (remake the pieces)");
  auto frames = [&](const char* key) {
    std::vector<long> v;
    if (s && s->is_object() && s->contains(key) && (*s)[key].is_array())
      for (const auto& x : (*s)[key]) {
        if (!x.is_number_unsigned()) throw DataError(p.path, std::string("piece.snapshots.") + key + ": expected frame indices");
        v.push_back(x.get<long>());
      }
    else throw DataError(p.path, std::string("piece.snapshots.") + key + ": expected a list of frame indices");
    return v;
  };
  for (const char* key : {"index", "count"})
    if (!s || !s->is_object() || !s->contains(key) || !(*s)[key].is_number_unsigned())
      throw DataError(p.path, std::string("piece.snapshots.") + key + ": expected a count (integer >= 1)");
  out.snap_index = (*s)["index"].get<std::size_t>();
  out.snap_count = (*s)["count"].get<std::size_t>();
  if (out.snap_index < 1 || out.snap_index > out.snap_count)
    throw DataError(p.path, "piece.snapshots " + std::to_string(out.snap_index) + "/" + std::to_string(out.snap_count) +
                                ": expected 1 <= J <= M");
  out.frames = frames("frames");
  out.all_frames = frames("all");
  std::vector<std::size_t> all(out.all_frames.begin(), out.all_frames.end());
  const auto block = snapshot_block(all, Piece{out.snap_index, out.snap_count});
  if (std::vector<long>(block.begin(), block.end()) != out.frames)
    throw DataError(p.path, "piece.snapshots.frames are not block " + std::to_string(out.snap_index) + "/" +
                                std::to_string(out.snap_count) + " of piece.snapshots.all");
  return out;
}

// The parameters without the boxes of the piece's own quantities (which differ by design);
// `omega` gets those boxes, one object per kOmegaPaths entry.
json common_parameters(const PieceFile& p, std::vector<json>& omega) {
  json rest = p.doc.parameters;
  omega.clear();
  for (const char* path : kOmegaPaths) {
    const json::json_pointer ptr(path);
    if (rest.contains(ptr)) {
      if (!rest[ptr].is_object()) throw DataError(p.path, std::string("parameters") + path + ": expected an object");
      omega.push_back(rest[ptr]);
      const json::json_pointer parent = ptr.parent_pointer();
      rest[parent].erase("omega");
    } else {
      omega.push_back(json());  // absent in this part: must be absent in all
    }
  }
  return rest;
}

void same_inputs(const PieceFile& p, const json& inputs, const PieceFile& first, const json& first_inputs) {
  if (inputs.size() != first_inputs.size())
    throw DataError(p.path, "read " + std::to_string(inputs.size()) + " input files, " + first.path + " read " +
                                std::to_string(first_inputs.size()) + ": pieces of different runs");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const json& a = inputs[i];
    const json& b = first_inputs[i];
    const std::string pa = a.value("path", ""), pb = b.value("path", "");
    if (pa != pb)
      throw DataError(p.path, "input " + std::to_string(i + 1) + " is " + pa + ", in " + first.path + " " + pb +
                                  ": pieces of different runs");
    if (a.value("sha256", "") != b.value("sha256", "") || a.value("size", json()) != b.value("size", json()))
      throw DataError(p.path, "input " + pa + " has SHA-256 " + a.value("sha256", "?") + ", in " + first.path + " " +
                                  b.value("sha256", "?") + ": the file changed between the pieces (remake them)");
  }
}

void same_parameters(const PieceFile& p, const json& params, const PieceFile& first, const json& first_params) {
  if (params == first_params) return;
  std::set<std::string> keys;
  for (auto it = params.begin(); it != params.end(); ++it) keys.insert(it.key());
  for (auto it = first_params.begin(); it != first_params.end(); ++it) keys.insert(it.key());
  for (const auto& k : keys) {
    const json a = params.value(k, json()), b = first_params.value(k, json());
    if (a != b)
      throw DataError(p.path, "parameter '" + k + "' is " + shown(a) + ", in " + first.path + " " + shown(b) +
                                  ": pieces of different runs");
  }
  throw DataError(p.path, "parameters differ from " + first.path + "'s: pieces of different runs");
}

}  // namespace

Piece parse_piece(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  auto number = [&](const std::string& t) -> std::size_t {
    if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos)
      throw UsageError(option + ": expected K/N with 1 <= K <= N, got '" + text + "'");
    return std::stoul(t);
  };
  if (slash == std::string::npos) throw UsageError(option + ": expected K/N with 1 <= K <= N, got '" + text + "'");
  Piece p{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (p.index < 1 || p.index > p.count) throw UsageError(option + ": expected K/N with 1 <= K <= N, got '" + text + "'");
  return p;
}

std::vector<std::size_t> snapshot_block(const std::vector<std::size_t>& frames, const Piece& p) {
  const std::size_t T = frames.size();
  return {frames.begin() + long((p.index - 1) * T / p.count), frames.begin() + long(p.index * T / p.count)};
}

std::vector<std::string> piece_quantities(const std::vector<std::string>& selection, const Piece& p) {
  std::vector<std::string> out;
  for (std::size_t i = p.index - 1; i < selection.size(); i += p.count) out.push_back(selection[i]);
  return out;
}

json piece_record(const std::vector<Selected>& selection, const Piece& p) {
  std::vector<std::string> names;
  for (const auto& s : selection) names.push_back(s.name);
  return {{"index", p.index}, {"count", p.count}, {"quantities", piece_quantities(names, p)}, {"selection", names}};
}

entropy_file::Document merge_pieces(const std::vector<PieceFile>& parts, const std::string& version) {
  if (parts.empty()) throw UsageError("--merge: no pieces given");
  const PieceFile& first = parts[0];
  const PieceKey first_key = piece_key(first);
  const json& first_record = own_record(first);
  std::vector<json> omega_first;
  const json first_params = common_parameters(first, omega_first);
  std::vector<json> omega(omega_first.size(), json::object());
  std::map<std::pair<std::size_t, std::size_t>, std::string> given;  // (piece, snapshot block) -> its file
  std::map<std::pair<std::string, std::size_t>, const PieceFile*> owner;  // (quantity, block) -> its part
  for (const auto& p : parts) {
    const PieceKey key = piece_key(p);
    const json& record = own_record(p);
    const std::string v = record["version"].get<std::string>();
    if (v != first_record["version"].get<std::string>())
      throw DataError(p.path, "made by toolkit version " + v + ", " + first.path + " by " +
                                  first_record["version"].get<std::string>() + ": remake the pieces with one build");
    if (v != version)
      throw DataError(p.path, "made by toolkit version " + v + ", this entropy-estimate is " + version +
                                  ": remake the pieces with this build");
    same_inputs(p, record["inputs"], first, first_record["inputs"]);
    std::vector<json> om;
    same_parameters(p, common_parameters(p, om), first, first_params);
    if (key.count != first_key.count)
      throw DataError(p.path, "is piece " + std::to_string(key.index) + "/" + std::to_string(key.count) + ", " + first.path +
                                  " is one of " + std::to_string(first_key.count) + ": pieces of different splits");
    if (key.snap_count != first_key.snap_count)
      throw DataError(p.path, "is " + key.name() + ", " + first.path + " has " + std::to_string(first_key.snap_count) +
                                  " snapshot block(s): pieces of different splits");
    if (key.selection != first_key.selection)
      throw DataError(p.path, "selects other quantities than " + first.path + ": pieces of different runs");
    if (key.all_frames != first_key.all_frames)
      throw DataError(p.path, "selects other snapshots than " + first.path + ": pieces of different runs");
    auto [it, fresh] = given.emplace(std::make_pair(key.index, key.snap_index), p.path);
    if (!fresh) throw DataError(p.path, key.name() + " is given twice (also " + it->second + ")");
    for (const auto& q : key.quantities) owner[{q, key.snap_index}] = &p;
    for (std::size_t i = 0; i < om.size(); ++i) {
      if (om[i].is_null() != omega_first[i].is_null())
        throw DataError(p.path, std::string("parameters") + kOmegaPaths[i] + " is " + (om[i].is_null() ? "absent" : "present") +
                                    ", in " + first.path + " not: pieces of different runs");
      if (om[i].is_null()) continue;
      for (auto b = om[i].begin(); b != om[i].end(); ++b) {
        if (omega[i].contains(b.key()) && omega[i][b.key()] != b.value())
          throw DataError(p.path, "box of " + b.key() + " differs from another piece's");
        omega[i][b.key()] = b.value();
      }
    }
    std::set<std::string> mine(key.quantities.begin(), key.quantities.end());
    std::set<long> my_frames(key.frames.begin(), key.frames.end());
    for (std::size_t r = 0; r < p.doc.results.size(); ++r) {
      const auto& rec = p.doc.results[r];
      if (!mine.count(rec.quantity.value_or("")))
        throw DataError(p.path, "results[" + std::to_string(r) + "]: quantity '" + rec.quantity.value_or("") +
                                    "' is not one of this piece's");
      if (!rec.snapshot || !my_frames.count(*rec.snapshot))
        throw DataError(p.path, "results[" + std::to_string(r) + "]: snapshot " +
                                    (rec.snapshot ? std::to_string(*rec.snapshot) : std::string("null")) +
                                    " is not one of this piece's");
    }
  }
  std::string missing;
  std::size_t n_missing = 0;
  const std::size_t M = first_key.snap_count;
  for (std::size_t k = 1; k <= first_key.count; ++k)
    for (std::size_t j = 1; j <= M; ++j)
      if (!given.count({k, j})) {
        if (n_missing < 8)
          missing += (missing.empty() ? "" : ", ") + std::to_string(k) + (M > 1 ? "." + std::to_string(j) : "");
        ++n_missing;
      }
  if (n_missing)
    throw DataError(first.path, std::string(n_missing == 1 ? "piece " : "pieces ") + missing + (n_missing > 8 ? ", ..." : "") +
                                    " of " + std::to_string(first_key.count) + (M > 1 ? "x" + std::to_string(M) : "") +
                                    " missing (a merge takes all " + std::to_string(first_key.count * M) + ")");
  // the one-process order: quantity by quantity in selection order, then snapshot block by block,
  // each piece's records of a quantity in the order it wrote them (snapshot, then family)
  entropy_file::Document out;
  out.parameters = first_params;
  for (std::size_t i = 0; i < omega.size(); ++i)
    if (!omega_first[i].is_null()) out.parameters[json::json_pointer(kOmegaPaths[i])] = omega[i];
  for (const auto& q : first_key.selection)
    for (std::size_t j = 1; j <= M; ++j)  // blocks are contiguous and in frame order
      for (const auto& r : owner.at({q, j})->doc.results)
        if (r.quantity && *r.quantity == q) out.results.push_back(r);
  return out;
}

}  // namespace gran::study

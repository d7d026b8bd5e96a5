#include "formats/checkpoint.hpp"

#include <cstdint>
#include <cstring>
#include <exception>

#include "base/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/sha256.hpp"

namespace gran::biaxial_checkpoint {
namespace {

constexpr char kMagic[8] = {'G', 'R', 'B', 'X', 'C', 'K', 'P', '2'};
constexpr std::size_t kHead = 16, kSum = 32;  // magic + length, raw SHA-256

void put_u64(std::string& b, std::uint64_t n) { b.append(reinterpret_cast<const char*>(&n), 8); }

std::string raw_sha256(const std::string& bytes) {
  const std::string hex = io::sha256_hex(bytes);
  std::string raw(kSum, '\0');
  for (std::size_t k = 0; k < kSum; ++k) raw[k] = static_cast<char>(std::stoi(hex.substr(2 * k, 2), nullptr, 16));
  return raw;
}

std::string short_sum(const std::string& s) { return s.size() > 12 ? s.substr(0, 12) + "..." : s; }

}  // namespace

std::string encode(const Binding& binding, const nlohmann::json& provenance, const std::vector<char>& state) {
  const nlohmann::json bind = {{"version", binding.version}, {"input_sha256", binding.input_sha256}, {"options", binding.options}};
  std::string body;
  for (const std::string& s : {bind.dump(), provenance.dump()}) {
    put_u64(body, s.size());
    body += s;
  }
  body.append(state.begin(), state.end());
  std::string out(kMagic, 8);
  put_u64(out, body.size());
  out += body;
  out += raw_sha256(out);
  return out;
}

Contents decode(const std::string& b, const std::string& path) {
  using gran::DataError;
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 7) != 0)
    throw DataError(path, "not a biaxial-load checkpoint");
  if (b[7] != kMagic[7])
    throw DataError(path, "checkpoint of another format version (not '2'): written by another version of biaxial-load");
  if (b.size() < kHead + kSum) throw DataError(path, "checkpoint truncated (" + std::to_string(b.size()) + " bytes)");
  std::uint64_t n = 0;
  std::memcpy(&n, b.data() + 8, 8);
  if (n != b.size() - kHead - kSum)
    throw DataError(path, "checkpoint corrupt or truncated: it declares " + std::to_string(n) + " bytes of state, holds " +
                              std::to_string(b.size() - kHead - kSum));
  if (raw_sha256(b.substr(0, kHead + n)) != b.substr(kHead + n))
    throw DataError(path, "checkpoint corrupt: its SHA-256 checksum does not match its contents");
  std::size_t off = kHead;
  const std::size_t end = kHead + n;
  auto get_str = [&]() {
    std::uint64_t len = 0;
    if (end - off < 8) throw DataError(path, "checkpoint malformed (short section)");
    std::memcpy(&len, b.data() + off, 8);
    off += 8;
    if (len > end - off) throw DataError(path, "checkpoint malformed (section beyond its end)");
    std::string s = b.substr(off, len);
    off += len;
    return s;
  };
  Contents c;
  try {
    const nlohmann::json bind = nlohmann::json::parse(get_str());
    c.binding.version = bind.at("version").get<std::string>();
    c.binding.input_sha256 = bind.at("input_sha256").get<std::string>();
    c.binding.options = bind.at("options");
    c.provenance = nlohmann::json::parse(get_str());
  } catch (const nlohmann::json::exception& e) {
    throw DataError(path, std::string("checkpoint malformed: ") + e.what());
  }
  c.state.assign(b.begin() + static_cast<std::ptrdiff_t>(off), b.begin() + static_cast<std::ptrdiff_t>(end));
  return c;
}

std::vector<std::string> differences(const Binding& saved, const Binding& now, const std::string& input) {
  std::vector<std::string> d;
  if (saved.version != now.version)
    d.push_back("it was written by biaxial-load " + saved.version + ", this is " + now.version);
  if (saved.input_sha256 != now.input_sha256)
    d.push_back("the input " + input + " is not the one it was started from (SHA-256 " + short_sum(saved.input_sha256) +
                " then, " + short_sum(now.input_sha256) + " now)");
  auto shown = [](const nlohmann::json& o, const std::string& k) {
    return o.contains(k) ? o[k].dump() : std::string("(none)");
  };
  nlohmann::json keys = nlohmann::json::object();
  for (auto& [k, v] : saved.options.items()) keys[k] = true;
  for (auto& [k, v] : now.options.items()) keys[k] = true;
  for (auto& [k, v] : keys.items())  // json == compares numbers by value: 3 equals 3.0
    if (!saved.options.contains(k) || !now.options.contains(k) || saved.options[k] != now.options[k])
      d.push_back("--" + k + " is " + shown(now.options, k) + ", the checkpoint's " + shown(saved.options, k));
  return d;
}

void write(const std::string& path, const Binding& binding, const nlohmann::json& provenance,
           const dem::BiaxialRun& run) {
  std::vector<char> state;
  run.serialize(state);
  io::write_text_atomic(path, encode(binding, provenance, state));
}

Resumed read(const std::string& path, const Binding& now, const std::string& input) {
  const Contents c = decode(io::read_text(path), path);
  const std::vector<std::string> diff = differences(c.binding, now, input);
  if (!diff.empty()) {
    std::string m = "checkpoint belongs to another run, not resumed: ";
    for (std::size_t k = 0; k < diff.size(); ++k) m += (k ? "; " : "") + diff[k];
    throw UsageError(path + ": " + m + " (--restart discards it and starts afresh)");
  }
  Resumed r;
  std::size_t off = 0;
  try {
    r.run.deserialize(c.state, off);
  } catch (const std::exception& e) {
    throw DataError(path, std::string("corrupt checkpoint: ") + e.what());
  }
  if (off != c.state.size()) throw DataError(path, "corrupt checkpoint: trailing bytes after the state");
  r.provenance = c.provenance;
  return r;
}

}  // namespace gran::biaxial_checkpoint

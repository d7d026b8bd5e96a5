// biaxial-load checkpoints (<output>.ckpt): the exact state of a run, bound to what it belongs to.
//
// A checkpoint resumes only the run that wrote it: its binding records the toolkit version, the
// SHA-256 of the input file and the resolved options (input and output paths left out: the
// input is bound by its content, the output by the checkpoint's own path). A resume compares
// the binding with the current run's and refuses on any difference, naming it.
//
// Layout (native byte order, like the DEM state it carries):
//   "GRBXCKP2" (8 bytes) | u64 n | body (n bytes) | SHA-256 of the 16 + n bytes before (32 bytes)
//   body = u64 len | binding JSON | u64 len | provenance JSON | BiaxialRun::serialize bytes
// The checksum covers every byte before it, so any change (a flipped bit, a truncation, an
// appended byte) is refused before a single number is used.
//
// write() and read() are the one writer and the typed reader biaxial-load uses; encode(), decode()
// and differences() are the byte-level pieces they are built of (tested on their own).
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "dem/biaxial.hpp"

namespace gran::biaxial_checkpoint {

struct Binding {
  std::string version;       // toolkit version that wrote it
  std::string input_sha256;  // of the input file
  nlohmann::json options = nlohmann::json::object();  // resolved options, paths excluded
};

struct Contents {
  Binding binding;
  nlohmann::json provenance;  // the run's provenance chain, as of its first start
  std::vector<char> state;    // BiaxialRun::serialize bytes
};

std::string encode(const Binding& binding, const nlohmann::json& provenance, const std::vector<char>& state);

// Checks magic, length and checksum, then parses. Throws DataError(path, ...) on any defect.
Contents decode(const std::string& bytes, const std::string& path);

// How `now` differs from `saved`, one phrase per difference (empty: the checkpoint belongs to
// this run). `input` names the input file in the phrases.
std::vector<std::string> differences(const Binding& saved, const Binding& now, const std::string& input);

// Writes the checkpoint of `run` atomically (a kill during the write leaves the previous one).
void write(const std::string& path, const Binding& binding, const nlohmann::json& provenance,
           const dem::BiaxialRun& run);

struct Resumed {
  nlohmann::json provenance;  // as of the run's first start
  dem::BiaxialRun run;        // exactly where the checkpoint left it
};

// Reads the checkpoint at `path` for the run bound by `now` (`input` names its input file in the
// messages). The binding is compared before the state is decoded: one of another run (input,
// options, version) is refused with a UsageError naming every difference; a corrupt one (defect
// of the envelope, a state the DEM refuses, trailing bytes) with a DataError naming the file.
Resumed read(const std::string& path, const Binding& now, const std::string& input);

}  // namespace gran::biaxial_checkpoint

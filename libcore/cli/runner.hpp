// One runner for every tool (style.md "GROMACS / PDAL"): it owns --help, --version, -v/-q,
// --config FILE, the top-level catch, the final stdout flush check and the exit codes
// 0 ok / 1 data or runtime error / 2 usage error. Tools declare options, then do their work in
// `body`, which gets a Context.
//
//   int main(int argc, char** argv) {
//     std::string in, out;
//     return gran::cli::run(argc, argv, "topo-voids", "Voids and topology of each snapshot",
//       [&](CLI::App& app) { app.add_option("input", in, "trajectory (H5MD)")->required(); ... },
//       [&](gran::cli::Context& ctx) { ctx.add_input(in); ...; return 0; });
//   }
#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "base/errors.hpp"
#include "base/version.hpp"
#include "cli/progress.hpp"
#include "io/atomic_file.hpp"

namespace gran::cli {

// Set by SIGINT/SIGTERM when a tool asked for graceful interruption (see Context::
// enable_graceful_interrupt); long loops poll it, write a checkpoint and exit non-zero.
bool interrupt_requested();
int interrupt_signal();  // the signal number received (0 if none)

// Help group of the options naming output files: `app.add_option("-o,--output", out,
// "...")->group(gran::cli::kOutputGroup)`. They are left out of options() (the recorded
// parameters): outputs belong in provenance only.
inline const char* const kOutputGroup = "Outputs";
// Help group of the options that say how one computation is split over processes (which piece
// of it this run computes, which pieces to merge), never what is computed: also left out of
// options(), so a piece records the parameters of the whole run and a merge rebuilds them.
inline const char* const kFanOutGroup = "Fan-out";

class Context {
 public:
  Context(std::string tool, std::vector<std::string> argv, const CLI::App* app, int verbosity);

  const std::string& tool() const { return tool_; }
  int verbosity() const { return verbosity_; }  // 0 = -q, 1 = default, 2+ = -v
  bool quiet() const { return verbosity_ <= 0; }

  // Info lines on stderr, prefixed "tool: "; silenced by -q. `debug` needs -v.
  void progress(const std::string& line) const;
  void debug(const std::string& line) const;
  // The progress meter of long steps (stages with done/total, percent, elapsed, ETA; one
  // updating line on a terminal, a line per stage and per minute otherwise; progress.hpp).
  // Silenced by -q; info lines above go through it so they never garble its terminal line.
  Progress& meter() const { return *meter_; }

  // Register an input file: size and SHA-256 go into provenance; if it is one of our HDF5/JSON
  // files its provenance chain is merged (de-duplicated) into this run's chain. An input that is
  // the same file as a registered output is a usage error.
  void add_input(const std::string& path);
  // Register an output, before anything is computed or written. Usage error (exit 2) when it is
  // the same file as an input or another output (same device + inode, or same resolved path),
  // or `-` for an HDF5 output; data error when another process is writing it (lock
  // `<file>.lock`, held until the run ends) or its directory does not exist. Its leftover
  // temporaries of killed runs are removed. The outputs of a run are committed together when
  // the body returns (all or none; see io/atomic_file.hpp), or at commit_outputs(). Output paths
  // are recorded in provenance ("outputs"); their options belong in group kOutputGroup.
  enum class Format { kAny, kHdf5 };
  void add_output(const std::string& path, Format format = Format::kAny);
  // add_output's usage checks alone (same file as an input or output, `-` for HDF5), for an
  // output whose folder is only made once every input has been read.
  void check_output(const std::string& path, Format format = Format::kAny) const;
  // Put every output in place now (all or none); exit 1 instead when a SIGINT/SIGTERM arrived.
  // The runner calls it after the body; call it earlier only to act after the commit (e.g.
  // remove a checkpoint once the final output is safe).
  void commit_outputs();
  // Record the seed (also present among the options) explicitly in the provenance record.
  void set_seed(unsigned long long seed) { seed_ = seed; has_seed_ = true; }
  // Extra resolved parameters to record beyond the command-line options (e.g. derived dt).
  nlohmann::json& extra_parameters() { return extra_; }

  // All options as resolved (given or default), as JSON: {"name": value, ...}.
  nlohmann::json options() const;
  // Provenance chain for an output written now: inputs' chains + this run's record
  // (finish time = now, or SOURCE_DATE_EPOCH when set).
  nlohmann::json provenance() const;

  // Make SIGINT/SIGTERM set interrupt_requested() instead of ending the process.
  void enable_graceful_interrupt() const;

 private:
  std::string tool_;
  std::vector<std::string> argv_;
  const CLI::App* app_;
  int verbosity_;
  std::unique_ptr<Progress> meter_;
  std::string start_time_;
  nlohmann::json inputs_ = nlohmann::json::array();
  nlohmann::json outputs_ = nlohmann::json::array();
  std::vector<std::pair<std::string, io::FileId>> input_ids_, output_ids_;
  std::vector<std::unique_ptr<io::OutputLock>> locks_;
  nlohmann::json upstream_ = nlohmann::json::array();
  nlohmann::json extra_ = nlohmann::json::object();
  unsigned long long seed_ = 0;
  bool has_seed_ = false;
};

int run(int argc, char** argv, const std::string& name, const std::string& summary,
        const std::function<void(CLI::App&)>& declare,
        const std::function<int(Context&)>& body);

}  // namespace gran::cli

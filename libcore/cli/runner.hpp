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
#include <string>
#include <vector>

#include "cli/errors.hpp"

namespace gran::cli {

// Set by SIGINT/SIGTERM when a tool asked for graceful interruption (see Context::
// enable_graceful_interrupt); long loops poll it, write a checkpoint and exit non-zero.
bool interrupt_requested();
int interrupt_signal();  // the signal number received (0 if none)

class Context {
 public:
  Context(std::string tool, std::vector<std::string> argv, const CLI::App* app, int verbosity);

  const std::string& tool() const { return tool_; }
  int verbosity() const { return verbosity_; }  // 0 = -q, 1 = default, 2+ = -v
  bool quiet() const { return verbosity_ <= 0; }

  // Progress / info lines on stderr, prefixed "tool: "; silenced by -q. `debug` needs -v.
  void progress(const std::string& line) const;
  void debug(const std::string& line) const;
  // Progress that rewrites one stderr line when stderr is a terminal (a plain line otherwise).
  void status(const std::string& line) const;
  void end_status() const;

  // Register an input file: size and SHA-256 go into provenance; if it is one of our HDF5/JSON
  // files its provenance chain is merged (de-duplicated) into this run's chain.
  void add_input(const std::string& path);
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
  std::string start_time_;
  nlohmann::json inputs_ = nlohmann::json::array();
  nlohmann::json upstream_ = nlohmann::json::array();
  nlohmann::json extra_ = nlohmann::json::object();
  unsigned long long seed_ = 0;
  bool has_seed_ = false;
};

int run(int argc, char** argv, const std::string& name, const std::string& summary,
        const std::function<void(CLI::App&)>& declare,
        const std::function<int(Context&)>& body);

// Version string of the toolkit (git describe at configure time).
const char* toolkit_version();

}  // namespace gran::cli

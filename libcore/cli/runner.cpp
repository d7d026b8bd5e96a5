#include "cli/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <new>

#include "io/atomic_file.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"

namespace gran::cli {
namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_graceful = 0;
char g_signal_msg[160];  // "tool: interrupted by signal ", made before any signal can arrive
std::size_t g_signal_msg_len = 0;

// A signal is reported as an error (exit 1), never as death by signal: with the graceful mode
// the first one only asks the run loop to stop (checkpoint, then exit 1); otherwise, and on a
// second signal, every temporary and lock is removed (no half file survives) and the process
// exits 1 at once. Async-signal-safe: unlink, write and _exit only.
extern "C" void on_signal(int sig) {
  if (g_graceful && g_signal == 0) {
    g_signal = sig;
    return;
  }
  io::remove_registered_temporaries();
  char buf[sizeof g_signal_msg + 8];
  std::memcpy(buf, g_signal_msg, g_signal_msg_len);
  std::size_t n = g_signal_msg_len;
  if (sig >= 10) buf[n++] = static_cast<char>('0' + sig / 10 % 10);
  buf[n++] = static_cast<char>('0' + sig % 10);
  buf[n++] = '\n';
  (void)!::write(2, buf, n);
  ::_exit(1);
}

void set_signal_message(const std::string& tool) {
  std::string m = tool.substr(0, 100) + ": interrupted by signal ";
  std::memcpy(g_signal_msg, m.data(), m.size());
  g_signal_msg_len = m.size();
}

// The toolkit's tools: a --config section named after one of them applies to that tool only.
const char* const kTools[] = {"gen-assembly",     "biaxial-load",      "topo-voids",   "extract-micro",
                              "entropy-estimate", "stationarity-test", "draw-assembly", "study-report"};

// --config FILE (TOML/INI): keys at the top apply to this tool, keys under [this-tool] too (and
// win over the top ones), sections of the other tools are skipped; an unknown key or section
// is a usage error naming it (CLI11 alone ignores both silently).
class ToolConfig : public CLI::ConfigTOML {
 public:
  ToolConfig(std::string tool, const CLI::App* app) : tool_(std::move(tool)), app_(app) {}
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    std::vector<CLI::ConfigItem> out;
    std::vector<bool> from_section;
    for (CLI::ConfigItem& it : CLI::ConfigTOML::from_config(input)) {
      if (it.name == "++" || it.name == "--") continue;  // section open/close markers
      bool mine = it.parents.empty();
      if (!it.parents.empty()) {
        const std::string sec = CLI::detail::join(it.parents, ".");
        if (sec == tool_) {
          mine = true;
        } else if (std::find(std::begin(kTools), std::end(kTools), sec) == std::end(kTools)) {
          throw CLI::ConfigError(where() + ": unknown section [" + sec + "] (sections name tools, e.g. [" + tool_ + "])");
        }
      }
      if (!mine) continue;  // another tool's options
      if (!known(it.name))
        throw CLI::ConfigError(where() + ": unknown key '" + it.name + "'" +
                               (it.parents.empty() ? std::string() : " in [" + tool_ + "]") + " (not an option of " +
                               tool_ + ")");
      const bool sec = !it.parents.empty();
      it.parents.clear();
      bool replaced = false;
      for (std::size_t k = 0; k < out.size(); ++k)
        if (out[k].name == it.name && sec && !from_section[k]) {
          out[k] = it;
          from_section[k] = true;
          replaced = true;
        }
      if (!replaced) {
        out.push_back(it);
        from_section.push_back(sec);
      }
    }
    return out;
  }

 private:
  bool known(const std::string& name) const {
    if (name == "config" || name == "help") return false;
    for (const std::string& n : {"--" + name, "-" + name, name})
      if (app_->get_option_no_throw(n)) return true;
    return false;
  }
  std::string where() const {
    const CLI::Option* c = app_->get_option_no_throw("--config");
    return (c && c->count() > 0) ? "--config " + c->results().front() : std::string("--config");
  }
  std::string tool_;
  const CLI::App* app_;
};

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
}

nlohmann::json scalar_json(const std::string& s) {
  if (s.empty()) return nullptr;
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (end && *end == '\0') {
    long long iv = std::strtoll(s.c_str(), &end, 10);
    if (end && *end == '\0') return iv;
    return v;
  }
  if (s == "true") return true;
  if (s == "false") return false;
  return s;
}

}  // namespace

bool interrupt_requested() { return g_signal != 0; }
int interrupt_signal() { return static_cast<int>(g_signal); }

Context::Context(std::string tool, std::vector<std::string> argv, const CLI::App* app, int verbosity)
    : tool_(std::move(tool)),
      argv_(std::move(argv)),
      app_(app),
      verbosity_(verbosity),
      meter_(std::make_unique<Progress>(tool_, std::cerr, progress_options_from_environment(verbosity >= 1))),
      start_time_(io::utc_now()) {}

void Context::progress(const std::string& line) const {
  if (verbosity_ >= 1) meter_->message(line);
}
void Context::debug(const std::string& line) const {
  if (verbosity_ >= 2) meter_->message(line);
}

void Context::add_input(const std::string& path) {
  if (path == "-") {
    inputs_.push_back({{"path", "-"}, {"size", nullptr}, {"sha256", nullptr}});
    return;
  }
  const io::FileId id = io::file_id(path);
  for (const auto& [o, oid] : output_ids_)
    if (oid == id)
      throw UsageError(o + ": is also the input " + path + "; refusing to overwrite an input (give another output name)");
  input_ids_.emplace_back(path, id);
  std::uint64_t size = 0;
  std::string sum = io::sha256_file(path, &size);
  inputs_.push_back({{"path", path}, {"size", size}, {"sha256", sum}});
  try {
    io::merge_chain(upstream_, io::read_chain(path));
  } catch (const std::exception&) {
    // an unreadable chain is reported when the file itself is read
  }
}

void Context::check_output(const std::string& path, Format format) const {
  if (path == "-") {
    if (format == Format::kHdf5)
      throw UsageError("-o -: an HDF5 file cannot be written to standard output (give a file name)");
    for (const auto& o : outputs_)
      if (o == "-") throw UsageError("two outputs given as '-' (standard output)");
    return;
  }
  const io::FileId id = io::file_id(path);
  for (const auto& [in, iid] : input_ids_)
    if (iid == id)
      throw UsageError(path + ": is also the input " + in + "; refusing to overwrite an input (give another output name)");
  for (const auto& [o, oid] : output_ids_)
    if (oid == id) throw UsageError(path + ": given for two outputs (" + o + ")");
}

void Context::add_output(const std::string& path, Format format) {
  check_output(path, format);
  if (path != "-") {
    output_ids_.emplace_back(path, io::file_id(path));
    locks_.push_back(std::make_unique<io::OutputLock>(path));
    const io::OutputTarget t = io::resolve_output(path);
    if (t.kind == io::OutputTarget::kFile) io::remove_stale_temporaries(t.target);
  }
  if (outputs_.empty() && path != "-") meter_->set_subject(path);
  outputs_.push_back(path);
  io::defer_commit(path);
}

void Context::commit_outputs() {
  if (interrupt_requested()) {
    io::abandon_deferred();
    throw DataError("interrupted by signal " + std::to_string(interrupt_signal()) + " before the outputs were written (none written)");
  }
  io::commit_deferred();
  if (interrupt_requested())  // arrived while the outputs were put in place (signals blocked)
    throw DataError("interrupted by signal " + std::to_string(interrupt_signal()) + " (outputs complete)");
}

nlohmann::json Context::options() const {
  nlohmann::json o = nlohmann::json::object();
  if (!app_) return o;
  for (const CLI::Option* opt : app_->get_options()) {
    std::string name = !opt->get_lnames().empty() ? opt->get_lnames()[0]
                       : !opt->get_name(true, false).empty() ? opt->get_name(true, false)
                       : (!opt->get_snames().empty() ? opt->get_snames()[0] : "");
    // output paths are not parameters (provenance records them): tools declare them in group
    // kOutputGroup, so the same run under another output name gives the same data; the fan-out
    // options (kFanOutGroup) split a run without changing it
    if (opt->get_group() == kOutputGroup || opt->get_group() == kFanOutGroup) continue;
    if (name.empty() || name == "help" || name == "version" || name == "config" || name == "verbose" || name == "quiet") continue;
    if (opt->get_type_size() == 0) {  // flag
      o[name] = opt->count() > 0;
      continue;
    }
    std::vector<std::string> vals = opt->count() > 0 ? opt->results() : std::vector<std::string>{};
    if (vals.empty() && opt->get_expected_max() > 1) {  // a list's default: CLI11 gives "[a,b]"
      std::string d = opt->get_default_str();
      if (d.size() >= 2 && d.front() == '[' && d.back() == ']') d = d.substr(1, d.size() - 2);
      nlohmann::json a = nlohmann::json::array();
      for (std::size_t i = 0; !d.empty() && i <= d.size();) {
        std::size_t j = std::min(d.find(',', i), d.size());
        a.push_back(scalar_json(d.substr(i, j - i)));
        i = j + 1;
      }
      o[name] = a;
    } else if (vals.empty()) {
      o[name] = scalar_json(opt->get_default_str());
    } else if (vals.size() == 1 && opt->get_expected_max() <= 1) {
      o[name] = scalar_json(vals[0]);
    } else {
      nlohmann::json a = nlohmann::json::array();
      for (auto& v : vals) a.push_back(scalar_json(v));
      o[name] = a;
    }
  }
  // a resolved value replaces its option's entry (count_large 208 for --count-large -1 = "auto"):
  // each parameter once, under the command-line spelling when it has one
  for (auto& [k, v] : extra_.items()) {
    std::string dashed = k;
    std::replace(dashed.begin(), dashed.end(), '_', '-');
    o[o.contains(dashed) ? dashed : k] = v;
  }
  return o;
}

nlohmann::json Context::provenance() const {
  nlohmann::json chain = upstream_;
  nlohmann::json rec = {{"tool", tool_},
                        {"version", toolkit_version()},
                        {"argv", argv_},
                        {"options", options()},
                        {"seed", has_seed_ ? nlohmann::json(seed_) : nlohmann::json(nullptr)},
                        {"inputs", inputs_},
                        {"outputs", outputs_},
                        {"libraries", io::library_versions()},
                        {"start", start_time_},
                        {"finish", io::utc_now()},
                        {"host", io::host_name()}};
  chain.push_back(rec);
  return chain;
}

void Context::enable_graceful_interrupt() const { g_graceful = 1; }

int run(int argc, char** argv, const std::string& name, const std::string& summary,
        const std::function<void(CLI::App&)>& declare, const std::function<int(Context&)>& body) {
  set_signal_message(name);
  install_handlers();
  CLI::App app{summary, name};
  app.option_defaults()->always_capture_default();
  app.set_help_flag("-h,--help", "Print this help and exit");
  int verbose = 0;
  bool quiet = false;
  bool version = false;
  app.add_flag("-v,--verbose", verbose, "More progress detail on stderr (repeatable)");
  app.add_flag("-q,--quiet", quiet, "No progress on stderr (errors only)");
  app.add_flag("--version", version, "Print the toolkit version and exit");
  app.set_config("--config", "", "Read options from a TOML/INI file: top-level keys and a [" + name +
                                   "] section (which wins); other tools' sections skipped, unknown keys an error; the command line wins");
  app.config_formatter(std::make_shared<ToolConfig>(name, &app));
  app.footer("Exit status: 0 ok, 1 data or runtime error, 2 usage error.\n"
             "Units: reduced (d_s = 1, rho = 1, p0 = 1); stress and strain compression positive.");
  std::vector<std::string> args(argv, argv + argc);
  try {
    declare(app);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    if (version) {
      std::cout << name << " (granular toolkit) " << toolkit_version() << "\n";
      return 0;
    }
    std::cerr << name << ": " << e.what() << "\n" << name << ": run '" << name << " --help' for usage\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  }
  if (version) {
    std::cout << name << " (granular toolkit) " << toolkit_version() << "\n";
    return 0;
  }
  int rc = 0;
  try {
    Context ctx(name, args, &app, quiet ? 0 : 1 + verbose);
    struct AbandonOutputs {  // a failed run commits no output (destroyed before ctx's locks)
      ~AbandonOutputs() { io::abandon_deferred(); }
    } abandon;
    rc = body(ctx);
    ctx.commit_outputs();
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  } catch (const DataError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << name << ": unknown error\n";
    return 1;
  }
  std::cout.flush();
  if (!std::cout) {
    std::cerr << name << ": stdout: write error\n";
    return 1;
  }
  return rc;
}

}  // namespace gran::cli
